"""Contact-cell tables from loaded tooth contact analysis (TCA), and the gear pair they belong to.

A contact-cell table (CSV or Parquet, one file per load case) has one row per (roll angle, cell):

==============  =====  ==============================================================
column          unit   meaning
==============  =====  ==============================================================
roll_angle      rad    pinion roll angle; one mesh cycle (2π/N_p), evenly spaced, end
                       excluded
cell            -      cell number within the roll angle
rx, ry, rz      m      cell position in the TCA frame
nx, ny, nz      -      unit normal of the cell, pointing along the force the pinion
                       exerts on the gear
f               N      normal load of the cell (≥ 0; 0 for a cell out of contact)
e_loaded        m      loaded transmission error along the LOA (same on every row of a
                       roll angle)
e_unloaded      m      unloaded (kinematic) transmission error along the LOA; e_loaded >
                       e_unloaded
pinion_torque   N m    pinion torque of the load case (same on every row)
==============  =====  ==============================================================

:func:`read_contact_table` checks all of this and reports the first problem naming the file,
roll angle, cell and column.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd

from .errors import GearpipeError

CONTACT_COLUMNS = {
    "roll_angle": "rad", "cell": "", "rx": "m", "ry": "m", "rz": "m", "nx": "-", "ny": "-", "nz": "-",
    "f": "N", "e_loaded": "m", "e_unloaded": "m", "pinion_torque": "N m",
}  # fmt: skip
PER_ROLL_ANGLE = ("e_loaded", "e_unloaded", "pinion_torque")


@dataclass(frozen=True)
class Axis:
    """A rotation axis: a point on it and its unit direction, in the TCA frame [m]."""

    point: tuple[float, float, float]
    direction: tuple[float, float, float]

    def __post_init__(self):
        d = np.asarray(self.direction, dtype=float)
        if d.shape != (3,) or np.asarray(self.point).shape != (3,):
            raise GearpipeError("an axis needs a point and a direction of three numbers each")
        if not math.isclose(float(np.linalg.norm(d)), 1.0, abs_tol=1e-9):
            raise GearpipeError(f"axis direction {list(self.direction)} is not a unit vector")


@dataclass(frozen=True)
class GearPair:
    """Physical data of a gear pair that the contact tables do not carry.

    Attributes
    ----------
    pinion_teeth, gear_teeth : int
        N_p, N_g.
    pinion_inertia, gear_inertia : float
        I_p, I_g [kg m²].
    backlash : float
        Total backlash 2b [m].
    damping_ratio : float
        Mesh damping ratio ζ = c_m / (2 sqrt(k_mm m_em)) [-].
    pinion_axis, gear_axis : Axis
        In the frame of the contact tables.
    """

    pinion_teeth: int
    gear_teeth: int
    pinion_inertia: float
    gear_inertia: float
    backlash: float
    damping_ratio: float
    pinion_axis: Axis
    gear_axis: Axis

    @property
    def mesh_cycle(self) -> float:
        """One mesh cycle of pinion roll, 2π/N_p [rad]."""
        return 2 * math.pi / self.pinion_teeth

    @property
    def b(self) -> float:
        """Backlash half-width b [m]: the length unit of p~."""
        return self.backlash / 2

    @classmethod
    def from_config(cls, c: Mapping) -> "GearPair":
        return cls(
            int(c["pinion_teeth"]), int(c["gear_teeth"]), float(c["pinion_inertia"]), float(c["gear_inertia"]),
            float(c["backlash"]), float(c["damping_ratio"]),
            Axis(tuple(c["pinion_axis"]["point"]), tuple(c["pinion_axis"]["direction"])),
            Axis(tuple(c["gear_axis"]["point"]), tuple(c["gear_axis"]["direction"])),
        )  # fmt: skip


def _where(path, row=None, columns=()) -> str:
    parts = [str(path)]
    if row is not None:
        parts.append(f"roll angle {row['roll_angle']:.9g}")
        if "cell" in row:
            cell = row["cell"]
            parts.append(f"cell {int(cell) if isinstance(cell, (int, float)) and float(cell).is_integer() else cell}")
    if columns:
        parts.append(f"column {', '.join(columns)}")
    return ": ".join(parts)


def read_contact_table(path: str | Path, pair: GearPair, normal_tol: float = 1e-6) -> pd.DataFrame:
    """Read and check a contact-cell table; rows sorted by roll angle and cell.

    Raises
    ------
    GearpipeError
        On the first problem, naming the file, roll angle, cell and column.
    """
    path = Path(path)
    if not path.is_file():
        raise GearpipeError(f"{path}: no such contact table")
    try:
        df = pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)
    except Exception as exc:  # noqa: BLE001 - any reader failure is the user's file
        raise GearpipeError(f"{path}: cannot read as {'Parquet' if path.suffix == '.parquet' else 'CSV'} ({exc})") from None
    missing = [c for c in CONTACT_COLUMNS if c not in df.columns]
    if missing:
        raise GearpipeError(f"{path}: missing column(s) {', '.join(missing)}")
    if df.empty:
        raise GearpipeError(f"{path}: no rows")
    for c in CONTACT_COLUMNS:
        values = pd.to_numeric(df[c], errors="coerce").to_numpy(dtype=float)
        bad = ~np.isfinite(values)
        if bad.any():
            i = int(np.argmax(bad))
            raise GearpipeError(f"{_where(path, df.iloc[i], [c])}: not a finite number ({df[c].iloc[i]})")
        df[c] = values
    fractional = df["cell"] != np.round(df["cell"])
    if fractional.any():  # astype would truncate 1.5 to 1 and merge it with cell 1
        i = int(np.argmax(fractional.to_numpy()))
        raise GearpipeError(f"{_where(path, df.iloc[i], ['cell'])}: not a whole cell number ({df['cell'].iloc[i]:g})")
    df["cell"] = df["cell"].astype(np.int64)
    df = df.sort_values(["roll_angle", "cell"], kind="stable").reset_index(drop=True)

    dup = df.duplicated(["roll_angle", "cell"])
    if dup.any():
        raise GearpipeError(f"{_where(path, df[dup].iloc[0])}: appears twice")
    neg = df["f"] < 0
    if neg.any():
        r = df[neg].iloc[0]
        raise GearpipeError(f"{_where(path, r, ['f'])}: negative load {r['f']:g} N")
    length = np.sqrt(df["nx"] ** 2 + df["ny"] ** 2 + df["nz"] ** 2)
    off = (length - 1).abs() > normal_tol
    if off.any():
        i = int(np.argmax(off.to_numpy()))
        raise GearpipeError(f"{_where(path, df.iloc[i], ['nx', 'ny', 'nz'])}: normal has length {length[i]:.9g}, "
                            f"not 1 (tolerance {normal_tol:g})")  # fmt: skip
    per_angle = df.groupby("roll_angle", sort=True)
    for c in PER_ROLL_ANGLE:
        varies = per_angle[c].nunique() > 1
        if varies.any():
            angle = varies.index[varies.to_numpy()][0]
            raise GearpipeError(f"{path}: roll angle {angle:.9g}: column {c}: differs between the cells of one roll angle")
    if df["pinion_torque"].nunique() > 1:
        raise GearpipeError(f"{path}: column pinion_torque: differs between roll angles (one load case per file)")
    first = per_angle.first()
    bad = first["e_loaded"] <= first["e_unloaded"]
    if bad.any():
        angle = bad.index[bad.to_numpy()][0]
        raise GearpipeError(f"{path}: roll angle {angle:.9g}: column e_loaded: e_loaded ≤ e_unloaded "
                            "(the loaded TE must exceed the unloaded one along the LOA)")  # fmt: skip
    load = per_angle["f"].sum()
    if (load <= 0).any():
        angle = load.index[(load <= 0).to_numpy()][0]
        raise GearpipeError(f"{path}: roll angle {angle:.9g}: column f: zero total load")

    angles = first.index.to_numpy()
    if len(angles) < 8:
        raise GearpipeError(f"{path}: column roll_angle: {len(angles)} roll angles; at least 8 per mesh cycle are needed")
    steps = np.diff(angles)
    step = pair.mesh_cycle / len(angles)
    uneven = np.abs(steps - step) > 1e-6 * step
    if np.abs(steps - steps.mean()).max() > 1e-6 * steps.mean():
        i = int(np.argmax(np.abs(steps - steps.mean())))
        raise GearpipeError(f"{path}: roll angle {angles[i + 1]:.9g}: column roll_angle: uneven spacing "
                            f"({steps[i]:.9g} rad after {steps.mean():.9g} rad elsewhere)")  # fmt: skip
    if uneven.any():
        span = angles[-1] - angles[0] + steps.mean()
        raise GearpipeError(f"{path}: column roll_angle: {len(angles)} roll angles span {span:.9g} rad, not one mesh "
                            f"cycle 2π/{pair.pinion_teeth} = {pair.mesh_cycle:.9g} rad (end excluded)")  # fmt: skip
    return df
