"""Condensation of contact cells into mesh parameters per roll angle (docs/model.md §4, Eqs. 20–28),
and the dimensionless groups of Eq. (6) computed from physical inputs.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from .contact import GearPair
from .errors import GearpipeError

#: Eq. (23) divides by F_y and F_x; below this fraction of F_total it is ill-conditioned.
MIN_FORCE_FRACTION = 1e-3


def lambda_p(n: np.ndarray, r: np.ndarray, pair: GearPair) -> np.ndarray:
    """Directional rotation radius of the pinion, Eq. (4): λp = n · (j_p × r_p)."""
    j, a = np.asarray(pair.pinion_axis.direction), np.asarray(pair.pinion_axis.point)
    return np.einsum("ij,ij->i", n, np.cross(j, r - a))


def lambda_g(n: np.ndarray, r: np.ndarray, pair: GearPair) -> np.ndarray:
    """Directional rotation radius of the gear, Eq. (4): λg = n · (r_g × j_g)."""
    j, a = np.asarray(pair.gear_axis.direction), np.asarray(pair.gear_axis.point)
    return np.einsum("ij,ij->i", n, np.cross(r - a, j))


def condense(cells: pd.DataFrame, pair: GearPair, source: str = "contact table") -> pd.DataFrame:
    """Mesh parameters per roll angle from a checked contact-cell table (Eqs. 20–28).

    Returns one row per roll angle with ``roll_angle``, ``theta`` (mesh phase N_p·(roll angle −
    first roll angle)), ``total_force``, the LOA ``loa_x..z``, the mesh point ``mesh_x..z``,
    ``lambda_p``, ``lambda_g``, ``k_m``, ``e`` and ``e_loaded`` (physical), the dimensionless
    ``lambda_p_t``, ``lambda_g_t``, ``k_t``, ``e_t`` (Eqs. 25–28), and the audit columns
    ``n_loaded``, ``moment_arm_p``, ``moment_arm_g`` (moment of the cell forces about each axis
    over F_total, to compare with λp and λg from the mesh point), ``fx_fraction`` and
    ``fy_fraction`` (|F_x|/F_total and |F_y|/F_total, the divisors of Eq. 23).
    """
    c = cells
    f = c["f"].to_numpy()
    n = c[["nx", "ny", "nz"]].to_numpy()
    r = c[["rx", "ry", "rz"]].to_numpy()
    fn = f[:, None] * n
    key = c["roll_angle"].to_numpy()
    angles, index = np.unique(key, return_inverse=True)

    def per_angle(values):  # sums over the cells of each roll angle
        out = np.zeros((len(angles),) + values.shape[1:])
        np.add.at(out, index, values)
        return out

    F = per_angle(fn)  # Eq. (20)
    F_total = np.linalg.norm(F, axis=1)
    loa = F / F_total[:, None]  # Eq. (21)
    M = per_angle(np.cross(r, fn))  # Eq. (22)
    fx, fy = np.abs(F[:, 0]) / F_total, np.abs(F[:, 1]) / F_total
    for frac, name in ((fy, "F_y"), (fx, "F_x")):
        if (frac < MIN_FORCE_FRACTION).any():
            i = int(np.argmin(frac))
            raise GearpipeError(
                f"{source}: roll angle {angles[i]:.9g}: Eq. (23) is ill-conditioned, {name}/F_total = {frac[i]:.1e}: "
                "export the cells in a frame where both F_x and F_y are well away from zero (e.g. pinion axis along z, "
                "gear axis along y, with neither the force nor an axis along x or y)"
            )
    # Eq. (23): mesh point of the resultant.
    y = per_angle(f * r[:, 1]) / per_angle(f)
    x = (M[:, 2] + F[:, 0] * y) / F[:, 1]
    z = (M[:, 1] + F[:, 2] * x) / F[:, 0]
    mesh = np.column_stack([x, y, z])
    first = c.groupby("roll_angle", sort=True).first()
    e = first["e_unloaded"].to_numpy()
    e_loaded = first["e_loaded"].to_numpy()
    k_m = F_total / (e_loaded - e)  # Eq. (24)
    lp, lg = lambda_p(loa, mesh, pair), lambda_g(loa, mesh, pair)
    if (lp <= 0).any() or (lg <= 0).any():
        i = int(np.argmin(np.minimum(lp, lg)))
        raise GearpipeError(f"{source}: roll angle {angles[i]:.9g}: λp = {lp[i]:.4g} m, λg = {lg[i]:.4g} m: a rotation "
                            "radius is not positive; check the axis directions and that normals point from pinion to gear")  # fmt: skip
    # Audit: moments of the cells about each axis over F_total (λ of Eq. 4 if the mesh point is exact).
    jp, ap = np.asarray(pair.pinion_axis.direction), np.asarray(pair.pinion_axis.point)
    jg, ag = np.asarray(pair.gear_axis.direction), np.asarray(pair.gear_axis.point)
    arm_p = per_angle(np.cross(r - ap, fn) @ jp) / F_total
    arm_g = -per_angle(np.cross(r - ag, fn) @ jg) / F_total
    out = pd.DataFrame({
        "roll_angle": angles,
        "theta": pair.pinion_teeth * (angles - angles[0]),
        "total_force": F_total,
        "loa_x": loa[:, 0], "loa_y": loa[:, 1], "loa_z": loa[:, 2],
        "mesh_x": x, "mesh_y": y, "mesh_z": z,
        "lambda_p": lp, "lambda_g": lg, "k_m": k_m, "e": e, "e_loaded": e_loaded,
        "lambda_p_t": lp / lp.mean(), "lambda_g_t": lg / lg.mean(), "k_t": k_m / k_m.mean(), "e_t": e / pair.b,
        "n_loaded": per_angle((f > 0).astype(float)).astype(np.int64),
        "moment_arm_p": arm_p, "moment_arm_g": arm_g,
        "fx_fraction": fx, "fy_fraction": fy,
    })  # fmt: skip
    return out


@dataclass(frozen=True)
class MeshGroups:
    """Mean mesh values and the dimensionless groups of Eq. (6) of one load case.

    Attributes
    ----------
    pinion_torque : float  [N m]
    lambda_pm, lambda_gm : float  [m]
        Means of λp, λg over the mesh cycle.
    k_mm : float  [N/m]
        Mean mesh stiffness.
    m_em : float  [kg]
        Equivalent mass 1/(λpm²/I_p + λgm²/I_g), Eq. (6c).
    omega_n : float  [rad/s]
        sqrt(k_mm/m_em), Eq. (6b).
    c_m : float  [N s/m]
        Mesh damping 2 ζ sqrt(k_mm m_em).
    xi, eta, Tp : float  [-]
        Eqs. (6d), (6e), (6f).
    b : float  [m]
        Backlash half-width.
    """

    pinion_torque: float
    lambda_pm: float
    lambda_gm: float
    k_mm: float
    m_em: float
    omega_n: float
    c_m: float
    xi: float
    eta: float
    Tp: float
    b: float

    def to_dict(self) -> dict:
        return asdict(self)


def mesh_groups(condensed: pd.DataFrame, pair: GearPair, pinion_torque: float) -> MeshGroups:
    """Eq. (6) groups from the condensed mesh parameters and the physical gear-pair data."""
    lpm = float(condensed["lambda_p"].mean())
    lgm = float(condensed["lambda_g"].mean())
    k_mm = float(condensed["k_m"].mean())
    m_em = 1.0 / (lpm**2 / pair.pinion_inertia + lgm**2 / pair.gear_inertia)
    omega_n = math.sqrt(k_mm / m_em)
    c_m = 2 * pair.damping_ratio * math.sqrt(k_mm * m_em)
    return MeshGroups(
        pinion_torque=float(pinion_torque), lambda_pm=lpm, lambda_gm=lgm, k_mm=k_mm, m_em=m_em, omega_n=omega_n, c_m=c_m,
        xi=lpm**2 * c_m / (2 * pair.pinion_inertia * omega_n),
        eta=lgm**2 * pair.pinion_inertia / (lpm**2 * pair.gear_inertia),
        Tp=lpm * pinion_torque / (pair.b * omega_n**2 * pair.pinion_inertia),
        b=pair.b,
    )  # fmt: skip
