"""Loaded tooth contact analysis (LTCA): contact-cell tables from gear geometry and physics.

``geometry`` (involute gear data, contact lines, flank modifications), ``compliance`` (tooth,
foundation, face coupling and Hertz), ``load_distribution`` (the contact problem per roll
angle and the table), ``run.tca`` (one load case and flank from plain mappings to a file).
The formulas and their sources are in docs/tca.md.
"""

from .compliance import ComplianceOptions, Material
from .geometry import FlankModifications, GearPairGeometry, Misalignment
from .load_distribution import LoadCase, LoadedContact, SolverOptions, contact_pair, loaded_contact
from .run import tca

__all__ = ["ComplianceOptions", "FlankModifications", "GearPairGeometry", "LoadCase", "LoadedContact", "Material",
           "Misalignment", "SolverOptions", "contact_pair", "loaded_contact", "tca"]
