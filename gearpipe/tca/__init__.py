"""Contact tables: loaded tooth contact analysis (LTCA), the contact-cell table format, and
its condensation into the mesh parameters of the dynamics.

``geometry`` (involute gear data, contact lines, flank modifications), ``hypoid`` (the
crossed-axis pair), ``compliance`` (tooth, foundation, face coupling and Hertz),
``load_distribution`` (the contact problem per roll angle and the table), ``run.tca`` (one
load case and flank from plain mappings to a file); ``contact`` reads and checks contact-cell
tables (ours or a user's own TCA program's), ``condense`` turns them into λp, λg, k, e per roll
angle (Eqs. 20–28), ``sample_data`` writes the shipped tables. The formulas and their sources
are in docs/tca.md.

The names below are imported on first use, so that reading a contact table does not load the
contact solver.
"""

from importlib import import_module

_NAMES = {
    "ComplianceOptions": "compliance",
    "Material": "compliance",
    "FlankModifications": "geometry",
    "GearPairGeometry": "geometry",
    "Misalignment": "geometry",
    "LoadCase": "load_distribution",
    "LoadedContact": "load_distribution",
    "SolverOptions": "load_distribution",
    "contact_pair": "load_distribution",
    "loaded_contact": "load_distribution",
    "tca": "run",
}

__all__ = sorted(_NAMES)


def __getattr__(name):
    if name in _NAMES:
        return getattr(import_module(f".{_NAMES[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
