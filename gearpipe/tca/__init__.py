"""Loaded tooth contact analysis (LTCA): contact-cell tables from gear geometry and physics."""
