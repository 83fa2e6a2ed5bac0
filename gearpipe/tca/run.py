"""One load case and flank from plain mappings (as a config or a command line gives them) to a
contact-cell table on disk: the entry point the ``tca`` rule and subcommand call."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from pathlib import Path

from ..errors import GearpipeError
from ..tables import write_table
from .compliance import ComplianceOptions, Material
from .contact import Axis
from .geometry import FlankModifications, GearPairGeometry, Misalignment
from .hypoid import HypoidGeometry, hypoid_contact
from .load_distribution import LoadCase, LoadedContact, SolverOptions, loaded_contact
from .sample_data import write_csv


def _build(cls, data: Mapping | None, what: str):
    """``cls(**data)`` with unknown keys reported by name."""
    data = dict(data or {})
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise GearpipeError(f"{what}.{unknown[0]}: unknown parameter (known: {', '.join(sorted(known))})")
    return cls(**data)


def gear_geometry(data: Mapping) -> GearPairGeometry | HypoidGeometry:
    """An involute pair, or a bevel/hypoid pair when the mapping has axes (``pinion_axis``,
    ``gear_axis`` as ``{point, direction}`` like the config's gear pair) and a ``mean_point``."""
    data = dict(data)
    if "pinion_axis" not in data and "gear_axis" not in data and "mean_point" not in data:
        return _build(GearPairGeometry, data, "geometry")
    for name in ("pinion_axis", "gear_axis"):
        axis = data.get(name)
        if not isinstance(axis, Mapping) or set(axis) != {"point", "direction"}:
            raise GearpipeError(f"geometry.{name}: expected a mapping with point and direction")
        data[name] = Axis(tuple(float(v) for v in axis["point"]), tuple(float(v) for v in axis["direction"]))
    if "mean_point" in data:
        data["mean_point"] = tuple(float(v) for v in data["mean_point"])
    return _build(HypoidGeometry, data, "geometry")


def compliance_options(data: Mapping | None) -> ComplianceOptions:
    """ComplianceOptions from a mapping; ``pinion_material`` / ``gear_material`` (or ``material``
    for both) are mappings of ``youngs_modulus`` and ``poisson_ratio``."""
    data = dict(data or {})
    both = data.pop("material", None)
    for member in ("pinion_material", "gear_material"):
        given = data.get(member, both)
        data[member] = _build(Material, given, f"compliance.{member}") if given is not None else Material()
    return _build(ComplianceOptions, data, "compliance")


def tca(
    geometry: Mapping,
    pinion_torque: float,
    flank: str = "drive",
    *,
    modifications: Mapping | None = None,
    misalignment: Mapping | None = None,
    compliance: Mapping | None = None,
    solver: Mapping | None = None,
    out: str | Path | None = None,
) -> LoadedContact:
    """Loaded tooth contact analysis of one load case and flank; writes the table to ``out``.

    Parameters
    ----------
    geometry : mapping
        Fields of :class:`GearPairGeometry` (teeth, module, angles in degrees, lengths in m),
        or of :class:`~gearpipe.tca.hypoid.HypoidGeometry` (see :func:`gear_geometry`).
    pinion_torque : float
        [N m] on the loaded flank.
    flank : {"drive", "coast"}
    modifications, misalignment, compliance, solver : mapping, optional
        Fields of :class:`FlankModifications`, :class:`Misalignment`, :class:`ComplianceOptions`
        (with materials as mappings), :class:`SolverOptions`.
    out : path, optional
        CSV (``.csv``) or Parquet (``.parquet``) file for the contact-cell table.

    Returns
    -------
    LoadedContact
    """
    if out is not None and Path(out).suffix not in (".csv", ".parquet"):
        raise GearpipeError(f"out: {out}: expected a .csv or .parquet file name")
    geom = gear_geometry(geometry)
    case = LoadCase(
        float(pinion_torque),
        flank,
        _build(FlankModifications, modifications, "modifications"),
        _build(Misalignment, misalignment, "misalignment"),
    )
    run = hypoid_contact if isinstance(geom, HypoidGeometry) else loaded_contact
    result = run(geom, case, compliance_options(compliance), _build(SolverOptions, solver, "solver"))
    if out is not None:
        parameters = {
            "geometry": dict(geometry),
            "pinion_torque": float(pinion_torque),
            "flank": flank,
            "modifications": dict(modifications or {}),
            "misalignment": dict(misalignment or {}),
            "compliance": dict(compliance or {}),
            "solver": dict(solver or {}),
        }
        write_contact_table(result, out, parameters)
    return result


def write_contact_table(result: LoadedContact, out: str | Path, parameters: Mapping | None = None) -> Path:
    """Write the contact-cell table of ``result``: Parquet with gearpipe's metadata (table kind
    ``contact``, the ``parameters`` that produced it) for a ``.parquet`` name, else CSV.

    Both are written atomically and give the same bytes on a rerun on one machine.
    """
    out = Path(out)
    if out.suffix == ".parquet":
        return write_table(result.to_pandas(), out, "contact", parameters)
    return write_csv(result.to_pandas(), out)
