"""gearpipe's own simplified contact models, to make sample contact-cell tables.

**These are not a substitute for a tooth contact analysis program.** No public TCA output of a
hypoid pair exists, so gearpipe ships tables from two simplified models, to exercise the
pipeline and to show the trends of docs/model.md §4:

* :func:`involute_table`: spur and helical pairs from involute geometry. Contact lines lie in
  the plane of action (inclined at the base helix angle for a helical pair); cells along them
  carry load by a thin-slice model (linear stiffness per unit length of contact line, no tooth
  modifications), so the kinematic TE is zero and k_m is the slice stiffness times the total
  length of contact lines.
* :func:`hypoid_table`: the baseline hypoid pair of docs/model.md §6 with crossed, offset axes.
  Tooth pair k is in contact while its mesh progress s = roll/mesh cycle + k is below the
  contact ratio; its contact line moves along a straight path across the tooth through a
  mean point, cells spread along the line. Each cell's normal is made conjugate (normal to
  the relative velocity of the two members, at a fixed pressure angle), so λg/λp = N_g/N_p at
  every cell. Ease-off (a parabola along the path and crowning along the line) gives each
  cell an initial gap, hence an unloaded TE that does not depend on load; a cell carries
  K_c (approach − gap)^1.1, so the contact spreads and stiffens with load, and the loaded TE
  is found from torque equilibrium about the pinion axis at every roll angle. K_c is set once
  so that Tp~ at 125 N m is the source's 0.65; the other loads follow from the model.

TEs are written along the LOA as pinion rotation times a nominal rotation radius.
``gearpipe sample-data`` rewrites the shipped CSV files. On the same machine a rerun gives the
same bytes; on another CPU the last digits may differ (vectorised transcendental functions round
differently per instruction set, and the root finders carry that on), within about 1e-14
relative of the shipped numbers. The tests check both.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from .condense import condense, lambda_p, mesh_groups
from .contact import Axis, GearPair

# ---- involute spur and helical pairs ---------------------------------------------------------


def involute_pair(teeth_p: int = 20, teeth_g: int = 40, module: float = 3e-3) -> GearPair:
    """Parallel-axis pair: pinion axis z through the origin, gear axis z through (a, 0, 0)."""
    a = module * (teeth_p + teeth_g) / 2
    return GearPair(teeth_p, teeth_g, 2e-3, 1.6e-2, 20e-6, 0.03,
                    Axis((0.0, 0.0, 0.0), (0.0, 0.0, 1.0)), Axis((a, 0.0, 0.0), (0.0, 0.0, 1.0)))  # fmt: skip


def involute_pair_json(**kwargs) -> str:
    """The involute pair as the JSON ``gearpipe condense --pair`` takes."""
    import json
    from dataclasses import asdict

    return json.dumps(asdict(involute_pair(**kwargs)))


def involute_table(
    torque: float = 200.0,
    helix_angle: float = 0.0,
    teeth_p: int = 20,
    teeth_g: int = 40,
    module: float = 3e-3,
    pressure_angle: float = 20.0,
    face_width: float = 20e-3,
    roll_angles: int = 64,
    cells_per_line: int = 21,
    slice_stiffness: float = 1.4e10,
) -> pd.DataFrame:
    """Contact cells of an involute spur (helix angle 0) or helical pair; angles in degrees.

    ``slice_stiffness`` is the mesh stiffness per unit length of contact line [N/m²].
    """
    alpha = math.radians(pressure_angle)
    beta_b = math.atan(math.tan(math.radians(helix_angle)) * math.cos(alpha))
    r_p, r_g = module * teeth_p / 2, module * teeth_g / 2
    rb_p, rb_g = r_p * math.cos(alpha), r_g * math.cos(alpha)
    a = r_p + r_g
    u = np.array([math.sin(alpha), math.cos(alpha), 0.0])  # line of action in the transverse plane
    tangent_p = rb_p * np.array([math.cos(alpha), -math.sin(alpha), 0.0])  # on the pinion base circle
    s_start = a * math.sin(alpha) - math.sqrt((r_g + module) ** 2 - rb_g**2)
    s_end = math.sqrt((r_p + module) ** 2 - rb_p**2)
    base_pitch = 2 * math.pi * rb_p / teeth_p
    normal = math.cos(beta_b) * u + math.sin(beta_b) * np.array([0.0, 0.0, 1.0])
    z = (np.arange(cells_per_line) + 0.5) * face_width / cells_per_line
    dl = face_width / cells_per_line / math.cos(beta_b)  # contact-line length per cell
    cycle = 2 * math.pi / teeth_p
    n_pairs = int(math.ceil((s_end - s_start + face_width * math.tan(beta_b)) / base_pitch)) + 2
    rows = []
    for i in range(roll_angles):
        roll = i * cycle / roll_angles
        cells = []
        for k in range(-n_pairs, n_pairs):
            s = s_start + rb_p * roll + k * base_pitch - z * math.tan(beta_b)
            for j in np.flatnonzero((s >= s_start) & (s <= s_end)):
                cells.append(tangent_p + s[j] * u + z[j] * np.array([0.0, 0.0, 1.0]))
        r = np.array(cells)
        arm = rb_p * math.cos(beta_b)  # λ of every cell: the base radius projected on the normal
        theta = torque / (slice_stiffness * dl * arm**2 * len(r))  # torque equilibrium, linear slices
        f = slice_stiffness * dl * theta * arm
        for c, ri in enumerate(r):
            rows.append((roll, c, *ri, *normal, f, theta * arm, 0.0, torque))
    return pd.DataFrame(rows, columns=["roll_angle", "cell", "rx", "ry", "rz", "nx", "ny", "nz", "f", "e_loaded",
                                       "e_unloaded", "pinion_torque"])  # fmt: skip


# ---- the baseline hypoid pair (docs/model.md §6) ------------------------------------------------

HYPOID_OFFSET = 0.0318
# 0.048 m from the pinion axis, at 45° so that F_x and F_y are both well away from zero (Eq. 23).
HYPOID_MEAN_POINT = 0.048 * np.array([math.sqrt(0.5), -math.sqrt(0.5), 0.0])
HYPOID_GEAR_AXIS_Z = math.sqrt(0.168**2 - (HYPOID_MEAN_POINT[0] - HYPOID_OFFSET) ** 2)  # 0.168 m from the gear axis
HYPOID_PAIR = GearPair(10, 43, 0.002, 0.05, 20e-6, 0.03,
                       Axis((0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
                       Axis((HYPOID_OFFSET, 0.0, HYPOID_GEAR_AXIS_Z), (0.0, 1.0, 0.0)))  # fmt: skip
HYPOID_TORQUES = (125.0, 200.0, 500.0, 1000.0)
#: Exponent of the cell load law f = K_c·approach^exponent (> 1: stiffening, load-dependent compliance).
CELL_EXPONENT = 1.1


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def conjugate_normals(r: np.ndarray, pair: GearPair, pressure_angle: float) -> np.ndarray:
    """Unit normals at points ``r`` perpendicular to the relative velocity of pinion and gear.

    n·(v_p − v_g) = 0 is the condition of conjugate action; it makes ω_p λp = ω_g λg, i.e.
    λg/λp = N_g/N_p. Of the normals that satisfy it, take the one at ``pressure_angle`` [rad]
    from the pinion's velocity (with the sliding part removed).
    """
    jp, ap = np.asarray(pair.pinion_axis.direction), np.asarray(pair.pinion_axis.point)
    jg, ag = np.asarray(pair.gear_axis.direction), np.asarray(pair.gear_axis.point)
    v_p = np.cross(jp, r - ap)
    v_g = -pair.pinion_teeth / pair.gear_teeth * np.cross(jg, r - ag)
    sliding = _unit(v_p - v_g)
    u1 = _unit(v_p - np.sum(v_p * sliding, axis=-1, keepdims=True) * sliding)
    u2 = _unit(np.cross(sliding, u1))
    return math.cos(pressure_angle) * u1 + math.sin(pressure_angle) * u2


def hypoid_cells(
    roll_angles: int = 64,
    contact_ratio: float = 2.8,
    cells_per_line: int = 9,
    path_length: float = 0.015,
    line_length: float = 0.004,
    path_ease_off: float = 60e-6,
    crowning: float = 0.0,
    pressure_angle: float = 20.0,
    path_tilt: float = 0.0,
    ease_off_power: float = 2.0,
    pair: GearPair = HYPOID_PAIR,
) -> pd.DataFrame:
    """Potential contact cells of the hypoid model per roll angle, with their initial gaps [m]."""
    alpha = math.radians(pressure_angle)
    n0 = conjugate_normals(HYPOID_MEAN_POINT[None, :], pair, alpha)[0]
    # Path across the tooth (toe to heel and root to tip), and the contact line across it.
    radial = _unit(HYPOID_MEAN_POINT * np.array([1.0, 1.0, 0.0]))
    along = np.array([0.0, 0.0, 1.0]) + path_tilt * radial
    d = _unit(along - np.dot(along, n0) * n0)
    c = _unit(np.cross(n0, d))
    offsets = np.linspace(-0.5, 0.5, cells_per_line)
    rows = []
    for i in range(roll_angles):
        roll = i * pair.mesh_cycle / roll_angles
        cell = 0
        for k in range(int(math.ceil(contact_ratio)) + 1):
            s = i / roll_angles + k  # mesh progress of tooth pair k, in mesh cycles
            if s >= contact_ratio:
                continue
            x = 2 * s / contact_ratio - 1  # −1 at the start of contact, +1 at the end
            centre = HYPOID_MEAN_POINT + 0.5 * x * path_length * d
            for o in offsets:
                rows.append((roll, cell, *(centre + o * line_length * c), path_ease_off * abs(x) ** ease_off_power + crowning * (2 * o) ** 2))
                cell += 1
    df = pd.DataFrame(rows, columns=["roll_angle", "cell", "rx", "ry", "rz", "gap"])
    n = conjugate_normals(df[["rx", "ry", "rz"]].to_numpy(), pair, alpha)
    df["nx"], df["ny"], df["nz"] = n.T
    return df


def load_cells(cells: pd.DataFrame, torque: float, stiffness: float, exponent: float = CELL_EXPONENT,
               pair: GearPair = HYPOID_PAIR) -> pd.DataFrame:
    """Loads of the cells in torque equilibrium: f = stiffness·max(0, φ λp − gap)^exponent.

    φ is the pinion rotation [rad] found at each roll angle so that Σ f λp equals ``torque``;
    the TEs along the LOA are rotations times the nominal radius λp at the mean point.
    """
    r = cells[["rx", "ry", "rz"]].to_numpy()
    arm = lambda_p(cells[["nx", "ny", "nz"]].to_numpy(), r, pair)
    nominal = float(lambda_p(conjugate_normals(HYPOID_MEAN_POINT[None, :], pair, math.radians(20.0)), HYPOID_MEAN_POINT[None, :], pair)[0])
    out = []
    for _, g in cells.groupby("roll_angle", sort=True):
        a, gap = arm[g.index], g["gap"].to_numpy()
        first = float(np.min(gap / a))  # rotation at first contact: the unloaded TE
        load = lambda phi: stiffness * np.maximum(phi * a - gap, 0.0) ** exponent  # noqa: E731
        hi = first + 1e-6
        while np.sum(load(hi) * a) < torque:
            hi = first + 2 * (hi - first)
        phi = brentq(lambda p: np.sum(load(p) * a) - torque, first, hi, xtol=1e-16, rtol=1e-14, maxiter=200)
        out.append(g.assign(f=load(phi), e_loaded=phi * nominal, e_unloaded=first * nominal, pinion_torque=torque))
    df = pd.concat(out, ignore_index=True)
    return df[["roll_angle", "cell", "rx", "ry", "rz", "nx", "ny", "nz", "f", "e_loaded", "e_unloaded", "pinion_torque"]]


def calibrated_stiffness(target_tp: float = 0.65, torque: float = 125.0, exponent: float = CELL_EXPONENT) -> float:
    """Cell stiffness K_c that gives Tp~ = ``target_tp`` at ``torque`` (the source's 0.65 at 125 N m)."""
    cells = hypoid_cells()

    def tp(log_k):
        df = load_cells(cells, torque, math.exp(log_k), exponent)
        return mesh_groups(condense(df, HYPOID_PAIR), HYPOID_PAIR, torque).Tp - target_tp

    return math.exp(brentq(tp, math.log(1e5), math.log(1e16), xtol=1e-12))


def hypoid_table(torque: float, stiffness: float | None = None) -> pd.DataFrame:
    """Contact-cell table of the baseline hypoid model at pinion ``torque`` [N m]."""
    return load_cells(hypoid_cells(), torque, stiffness if stiffness is not None else calibrated_stiffness())


def write_csv(df: pd.DataFrame, path: Path) -> Path:
    """Write a contact table as CSV with round-trip float formatting (same bytes on a rerun on one machine)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    df.to_csv(tmp, index=False, float_format="%.17g", lineterminator="\n")
    tmp.replace(path)
    return path


def write_sample_data(folder: str | Path) -> list[Path]:
    """Write every shipped sample table under ``folder``: hypoid/T*.csv, spur.csv, helical.csv."""
    folder = Path(folder)
    k = calibrated_stiffness()
    paths = [write_csv(hypoid_table(t, k), folder / "hypoid" / f"T{t:g}.csv") for t in HYPOID_TORQUES]
    paths.append(write_csv(involute_table(), folder / "involute" / "spur.csv"))
    paths.append(write_csv(involute_table(helix_angle=15.0), folder / "involute" / "helical.csv"))
    return paths
