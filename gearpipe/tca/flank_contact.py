"""Tooth contact analysis on the real flanks of a face-milled bevel or hypoid pair, unloaded
and loaded; docs/tca.md §10.

**Unloaded.** The pair turns at the ratio of its teeth: the pinion by Φ about its axis, the
gear by Φ z1/z2 about its own (both in the drive sense). For a pinion point the separation is
the distance along its normal to the gear flank, found exactly (a ray meets the gear's tool
surface or envelope, :meth:`~gearpipe.tca.cutting.Generation.solve_ray`). On each face slice
of the pinion (a column ℓ_i of its flank grid) the separation has a valley across the profile,
the line along which the flanks would touch: its lowest point (Newton's method on the exact
separation) is a *cell*, with its separation, place on both flanks, the gear's normal and the
relative curvature across the valley. Tooth pair k at roll angle φ is the reference pair at
Φ = φ + 2πk/z1. The unloaded transmission error of a roll angle is the least separation over
its cells divided by their rotation radius; the cell that has it is the point of the path of
contact.

**Loaded.** The cells go into the load distribution of the contact analysis (the complementarity
problem and torque balance about the real pinion axis of
:func:`~gearpipe.tca.load_distribution.distribute_load`) with their true positions, normals
and rotation radii. The tooth compliance per unit face width is that of the virtual
cylindrical pair's tooth (ISO 10300, §6) at the cell's height, scaled from the mean section by
the tooth taper (similar plane-strain sections have the same compliance per width); the
Hertzian term uses the relative curvature the flanks have across the contact line.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

import numpy as np
import pandas as pd

from ..errors import GearpipeError
from .checks import check_fields
from .compliance import (
    ComplianceOptions,
    contact_depth,
    coupling_length,
    face_coupling,
    flattening_compliance,
    line_contact_half_width,
    tooth_compliance,
)
from .condense import rotation_radius
from .contact import FLANK_COLUMNS, Axis, GearPair
from .cutting import rotate
from .flanks import (
    FLANK_SIDES,
    EaseOff,
    Flank,
    PairFrame,
    axial_section,
    drive_senses,
    face_limits,
    flank_points,
    measured_ease_off,
    nearest_parameters,
    section_coordinates,
    section_limits,
)
from .geometry import ContactGrid, FlankModifications, GearPairGeometry, Misalignment
from .hypoid import virtual_cylindrical_pair
from .load_distribution import (
    LoadCase,
    LoadedContact,
    Placement,
    SolverOptions,
    check_load,
    distribute_load,
)


@dataclass(frozen=True)
class UnloadedOptions:
    """Discretisation of the unloaded contact analysis.

    Attributes
    ----------
    roll_angles : int
        Per mesh cycle.
    max_separation : float
        [m]: cells further apart are left out (they carry no load at any torque the analysis
        accepts; a tenth of a millimetre is far beyond the deflection of steel teeth).
    pairs : int
        Tooth pairs tried each side of the reference pair.
    """

    roll_angles: int = 64
    max_separation: float = 1e-4
    pairs: int = 4

    def __post_init__(self):
        check_fields(self)
        if self.roll_angles < 8:
            raise GearpipeError(f"roll_angles: {self.roll_angles}; at least 8 per mesh cycle are needed")
        if not self.max_separation > 0:
            raise GearpipeError(f"max_separation: {self.max_separation:g} m is not positive")
        if self.pairs < 1:
            raise GearpipeError(f"pairs: {self.pairs}; at least 1 tooth pair each side is needed")


@dataclass(frozen=True)
class FlankPair:
    """The pinion and gear flank of one side (drive or coast) of a pair, as cut, and the
    ease-off taken off the pinion's (zero for a pinion cut by its own machine settings, whose
    ``conjugate`` flank is then kept to measure its ease-off against).

    Points and normals are the flanks' (body frames = the pair frame at rotation 0)."""

    frame: PairFrame
    side: str
    pinion: Flank
    gear: Flank
    ease_off: EaseOff = EaseOff()
    conjugate: Flank | None = None

    def __post_init__(self):
        if self.side not in FLANK_SIDES:
            raise GearpipeError(f"flank: {self.side!r}, expected 'drive' or 'coast'")

    @cached_property
    def senses(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis directions of pinion and gear turning in the drive sense
        (:func:`~gearpipe.tca.flanks.drive_senses`)."""
        return drive_senses(self.frame, self.gear.generation.tool, self.gear.side)

    @property
    def gear_speed(self) -> float:
        """ω2/ω1 = z1/z2: the gear's turn per unit turn of the pinion."""
        d = self.frame.blank.design
        return d.pinion_teeth / d.gear_teeth

    def ease_off_map(self) -> pd.DataFrame:
        """The pinion's ease-off at its solved grid nodes: ``ell``, ``h`` [m] of the axial
        section and ``ease_off`` [m] (material off the conjugate flank along its normal):
        the declared one, or measured against the conjugate flank for a machine-cut pinion."""
        pin = self.pinion
        if self.conjugate is None:
            values = self.relief(pin.grid.ell, pin.grid.h)
            ok = pin.solved
        else:
            values = measured_ease_off(self.conjugate, pin)
            ok = np.isfinite(values)
        return pd.DataFrame({"ell": pin.grid.ell[ok], "h": pin.grid.h[ok], "ease_off": values[ok]})

    # ---- the pinion surface with its ease-off -------------------------------------------
    def relief(self, ell, h):
        """Ease-off E(ℓ, h) [m] at pinion section points."""
        fr = self.frame
        xi = 2 * np.asarray(ell, float) / (fr.v("bi2") + fr.v("be2"))
        h0 = (fr.v("ham1") - fr.v("ham2")) / 2
        eta = 2 * (np.asarray(h, float) - h0) / fr.v("hmw")
        return self.ease_off(xi, eta)

    def pinion_points(self, ell, h, guess):
        """Exact pinion points and normals (body frame) at section points (ℓ, h), the ease-off
        taken off along the normal; ``guess`` the flank parameters to start from."""
        z, r = axial_section(self.frame, 0, ell, h)
        x = self.pinion.generation.solve_axial(z, r, guess)
        pos, n = self.pinion.generation.points(x)
        return pos - self.relief(ell, h)[:, None] * n, n, x

    # ---- separation along the pinion normal ----------------------------------------------
    def to_gear(self, x, n, roll):
        """Pinion body points and normals at pinion roll ``roll`` in the gear's body frame."""
        jp, jg = self.senses
        a1, _ = self.frame.axis(0)
        a2, _ = self.frame.axis(1)
        xm = rotate(x - a1, jp, roll) + a1
        nm = rotate(n, jp, roll)
        back = -np.asarray(roll) * self.gear_speed
        return rotate(xm - a2, jg, back) + a2, rotate(nm, jg, back)

    @cached_property
    def _gear_nodes(self):
        from scipy.spatial import cKDTree  # scipy on use: reading a config need not load it

        ok = self.gear.solved
        return cKDTree(self.gear.position[ok]), self.gear.parameters[ok]

    def separation(self, x, n, roll):
        """Exact separation along the pinion normal: (t [m], gear point, gear normal, both in
        the gear body frame); NaN where the line misses the gear flank."""
        xg, ng = self.to_gear(x, n, roll)
        t = np.full(len(xg), np.nan)
        hit, normal = np.full((len(xg), 3), np.nan), np.full((len(xg), 3), np.nan)
        ok = np.flatnonzero(np.isfinite(xg).all(axis=1) & np.isfinite(ng).all(axis=1))
        tree, params = self._gear_nodes
        _, near = tree.query(xg[ok])
        guess = np.concatenate([params[near], np.zeros((len(ok), 1))], axis=1)
        sol = self.gear.generation.solve_ray(xg[ok], ng[ok], guess)
        t[ok] = sol[:, -1]
        hit[ok], normal[ok] = self.gear.generation.points(sol[:, :-1])
        return t, hit, normal

    def separation_map(self, roll: float) -> pd.DataFrame:
        """The separation along the pinion normal at every solved node of the pinion's flank
        grid, for the tooth pair at pinion roll Φ = ``roll`` [rad]: ``ell``, ``h`` [m] of the node,
        ``gap`` [m] (NaN where the normal line misses the gear's active flank). Its level
        lines at a small approach (6 µm, the marking compound's) outline the unloaded contact
        pattern of that instant."""
        pin = self.pinion
        ok = pin.solved
        ell, h = pin.grid.ell[ok], pin.grid.h[ok]
        x = pin.position[ok] - self.relief(ell, h)[:, None] * pin.normal[ok]
        gap, hit, _ = self.separation(x, pin.normal[ok], np.full(len(ell), float(roll)))
        gap = np.where(self.on_gear_flank(hit), gap, np.nan)
        return pd.DataFrame({"ell": ell, "h": h, "gap": gap})

    def gear_section(self, hit):
        z, r = self.gear.generation.axial(hit)
        return section_coordinates(self.frame, 1, z, r)

    def on_gear_flank(self, hit) -> np.ndarray:
        """Whether gear points lie on the gear's active flank (face and depth)."""
        ell, h = self.gear_section(hit)
        toe, heel = face_limits(self.frame, 1)
        bottom, top = section_limits(self.frame, 1, ell, self.gear.generation.tool.blade.edge_height)
        with np.errstate(invalid="ignore"):
            return (ell >= toe) & (ell <= heel) & (h >= bottom) & (h <= top)


@dataclass(frozen=True)
class UnloadedContact:
    """The unloaded contact of a flank pair: its cells and the transmission error.

    Attributes
    ----------
    cells : pandas.DataFrame
        One row per (roll angle, tooth pair, face slice) cell: ``roll_index``, ``roll_angle``
        [rad], ``pair``, ``slice``, ``gap`` [m], position ``rx, ry, rz`` and unit normal ``nx,
        ny, nz`` (along the load on the gear, drive; on the pinion, coast) in the pair frame at
        that roll angle, ``arm`` λ [m], ``pinion_ell, pinion_h, gear_ell, gear_h`` [m] (places
        on the two axial sections), ``curvature`` [1/m] (relative, across the contact line),
        ``length`` [m] (of contact line the cell stands for), ``meshing`` (n·(v_p − v_g) per unit
        pinion speed [m/rad] at the cell).
    per_roll_angle : pandas.DataFrame
        ``roll_angle``, ``e_unloaded`` [m] (along the mean-point normal), ``pinion_ell``,
        ``pinion_h`` of the point of least separation (the path of contact).
    arm_nominal : float
        λ at the mean point [m], with which rotations are written as lengths.
    slices : ndarray
        ℓ [m] of the pinion's face slices (``slice`` numbers them).
    """

    frame: PairFrame
    side: str
    cells: pd.DataFrame = field(repr=False)
    per_roll_angle: pd.DataFrame = field(repr=False)
    arm_nominal: float
    slices: np.ndarray = field(repr=False)

    def to_pandas(self) -> pd.DataFrame:
        """The cells as a table (kind ``unloaded_contact``)."""
        return self.cells.copy()

    @classmethod
    def from_table(
        cls, frame: PairFrame, side: str, cells: pd.DataFrame, arm_nominal: float, slices
    ) -> UnloadedContact:
        """The unloaded contact read back from its table (the blank and side as it was written)."""
        return cls(frame, side, cells, transmission_error(cells), float(arm_nominal), np.asarray(slices))


def transmission_error(cells: pd.DataFrame) -> pd.DataFrame:
    """Per roll angle: the unloaded transmission error and the point of the path of contact
    (the cells' columns ``e_unloaded``, ``path_ell``, ``path_h``; the same on every row of a
    roll angle)."""
    first = cells.groupby("roll_index", sort=True).first()
    return pd.DataFrame(
        {
            "roll_angle": first["roll_angle"].to_numpy(),
            "e_unloaded": first["e_unloaded"].to_numpy(),
            "pinion_ell": first["path_ell"].to_numpy(),
            "pinion_h": first["path_h"].to_numpy(),
        }
    )


#: Newton steps of :func:`_path_of_contact` (each at most a slice and a profile node long).
PATH_ITERATIONS = 5


def _path_of_contact(pair: FlankPair, cells: pd.DataFrame, roll: np.ndarray, sign: float):
    """Least separation over rotation radius of each tooth pair at each roll angle, over the
    whole pinion flank (not only its slices): Newton's method in (ℓ, h) with a nine-point
    difference stencil, from the pair's best cell, each step kept only if it lowers the value
    and stays on both flanks. ``roll`` holds each cell's Φ. Returns, per (roll angle, tooth
    pair) that has cells: its roll index, e = g/λ [rad], ℓ and h of the least."""
    fr, pin = pair.frame, pair.pinion
    jp, _ = pair.senses
    a1, _ = fr.axis(0)
    ell_nodes = pin.grid.ell[:, 0]
    bottom_nodes, top_nodes = pin.grid.h[:, 0], pin.grid.h[:, -1]

    def value(ell, h, phi, guess):
        lo, hi = np.interp(ell, ell_nodes, bottom_nodes), np.interp(ell, ell_nodes, top_nodes)
        x, n, params = pair.pinion_points(ell, np.clip(h, lo, hi), guess)
        gap, hit, _ = pair.separation(x, n, phi)
        arm = sign * rotation_radius(n, x, a1, jp)
        e = gap / arm
        inside = (h >= lo) & (h <= hi) & (ell >= ell_nodes[0]) & (ell <= ell_nodes[-1]) & pair.on_gear_flank(hit)
        return np.where(inside & np.isfinite(e), e, np.inf), params

    e_cell = (cells["gap"] / cells["arm"]).to_numpy()
    best = pd.Series(e_cell).groupby([cells["roll_index"], cells["pair"]]).idxmin()
    rows = best.to_numpy()
    ell = cells["pinion_ell"].to_numpy()[rows]
    h = cells["pinion_h"].to_numpy()[rows]
    phi = roll[rows]
    guess = nearest_parameters(pin, ell, h)
    e, guess = value(ell, h, phi, guess)  # of the value function itself: the stencil's centre
    dl = 1e-3 * (ell_nodes[-1] - ell_nodes[0])
    dh = 1e-3 * float(np.mean(top_nodes - bottom_nodes))
    for _ in range(PATH_ITERATIONS):
        # The eight neighbours in one solve; the centre is the current value.
        offsets = [(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1) if (i, j) != (0, 0)]
        n = len(e)
        around = value(
            np.concatenate([ell + i * dl for i, _ in offsets]),
            np.concatenate([h + j * dh for _, j in offsets]),
            np.tile(phi, len(offsets)),
            np.tile(guess, (len(offsets), 1)),
        )[0]
        f = {o: around[k * n : (k + 1) * n] for k, o in enumerate(offsets)}
        f[0, 0] = e
        with np.errstate(all="ignore"):
            g = np.stack([(f[1, 0] - f[-1, 0]) / (2 * dl), (f[0, 1] - f[0, -1]) / (2 * dh)], axis=1)
            hll = (f[1, 0] - 2 * f[0, 0] + f[-1, 0]) / dl**2
            hhh = (f[0, 1] - 2 * f[0, 0] + f[0, -1]) / dh**2
            hlh = (f[1, 1] - f[1, -1] - f[-1, 1] + f[-1, -1]) / (4 * dl * dh)
            det = hll * hhh - hlh**2
            ok = np.isfinite(det) & (det > 0) & (hll > 0) & np.isfinite(g).all(axis=1)
            step_l = np.where(ok, -(hhh * g[:, 0] - hlh * g[:, 1]) / det, 0.0)
            step_h = np.where(ok, -(hll * g[:, 1] - hlh * g[:, 0]) / det, 0.0)
        # At most a slice and a profile node per step, the direction kept (the valley is
        # narrow and inclined), then halved until the value falls.
        span = float(np.mean(top_nodes - bottom_nodes)) / (pin.grid.h.shape[1] - 1)
        scale = np.maximum.reduce(
            [np.abs(step_l) / (ell_nodes[1] - ell_nodes[0]), np.abs(step_h) / span, np.ones(len(e))]
        )
        step_l, step_h = step_l / scale, step_h / scale
        todo = ok.copy()
        for factor in (1.0, 0.5, 0.25):
            if not todo.any():
                break
            rows_ = np.flatnonzero(todo)
            e_new, params = value(
                ell[rows_] + factor * step_l[rows_], h[rows_] + factor * step_h[rows_], phi[rows_], guess[rows_]
            )
            better = e_new < e[rows_]
            take = rows_[better]
            ell[take] += factor * step_l[take]
            h[take] += factor * step_h[take]
            e[take] = e_new[better]
            guess[take] = params[better]
            todo[take] = False
    keys = best.index.to_frame(index=False)
    return keys["roll_index"].to_numpy(), np.minimum(e, e_cell[rows]), ell, h  # the cell is a point too


def _valley(values, valid):
    """Index of the least valid value along the last axis and the parabola's vertex offset
    (in nodes, within ±½) through it and its two neighbours where both are valid."""
    masked = np.where(valid, values, np.inf)
    j = np.argmin(masked, axis=-1)
    n = values.shape[-1]
    jl, jr = np.clip(j - 1, 0, n - 1), np.clip(j + 1, 0, n - 1)
    take = lambda a, k: np.take_along_axis(a, k[..., None], axis=-1)[..., 0]  # noqa: E731
    g0, gl, gr = take(masked, j), take(masked, jl), take(masked, jr)
    inner = (j > 0) & (j < n - 1) & np.isfinite(gl) & np.isfinite(gr)
    with np.errstate(all="ignore"):
        den = gl - 2 * g0 + gr
        offset = np.where(inner & (den > 0), 0.5 * (gl - gr) / den, 0.0)
    return j, np.clip(offset, -0.5, 0.5), np.isfinite(g0)


def unloaded_contact(pair: FlankPair, options: UnloadedOptions = UnloadedOptions()) -> UnloadedContact:
    """The unloaded tooth contact analysis of ``pair`` (module docstring)."""
    fr, pin = pair.frame, pair.pinion
    z1 = fr.blank.design.pinion_teeth
    cycle = 2 * math.pi / z1
    phi = np.arange(options.roll_angles) * cycle / options.roll_angles
    ks = np.arange(-options.pairs, options.pairs + 1)
    n_ell, n_h = pin.grid.ell.shape
    roll = (phi[:, None] + ks[None, :] * cycle).ravel()  # (R,)
    # Pinion nodes with their ease-off.
    node_x = pin.position - pair.relief(pin.grid.ell, pin.grid.h)[..., None] * pin.normal
    # Coarse pass: separation of every node against the tangent plane of the nearest gear node.
    xs = np.broadcast_to(node_x, (len(roll),) + node_x.shape).reshape(-1, 3)
    ns = np.broadcast_to(pin.normal, (len(roll),) + node_x.shape).reshape(-1, 3)
    rr = np.repeat(roll, n_ell * n_h)
    ok = np.isfinite(xs).all(axis=1)
    xg, ng = pair.to_gear(np.where(ok[:, None], xs, 0.0), np.where(ok[:, None], ns, 1.0), rr)
    tree, _ = pair._gear_nodes
    dist, near = tree.query(xg)
    gp = pair.gear.position[pair.gear.solved][near]
    gn = pair.gear.normal[pair.gear.solved][near]
    with np.errstate(all="ignore"):
        t = np.einsum("ij,ij->i", gp - xg, gn) / np.einsum("ij,ij->i", ng, gn)
    spacing = _node_spacing(pair.gear)
    coarse_ok = ok & (dist < 2 * spacing) & pair.on_gear_flank(xg + t[:, None] * ng)
    t = t.reshape(len(roll), n_ell, n_h)
    j, offset, found = _valley(t, coarse_ok.reshape(t.shape))
    found &= np.take_along_axis(t, j[..., None], axis=-1)[..., 0] < 2 * options.max_separation
    # Refine each found valley: Newton on dt/dh with the exact separation.
    ri, li = np.nonzero(found)
    jj = j[ri, li]
    s_grid = np.linspace(0.0, 1.0, n_h)
    frac = s_grid[jj] + offset[ri, li] * (s_grid[1] - s_grid[0])
    ell = pin.grid.ell[li, 0]
    bottom, top = pin.grid.h[li, 0], pin.grid.h[li, -1]
    h = bottom + (top - bottom) * frac
    guess = pin.parameters[li, jj]
    rolls = roll[ri]
    dh = 1e-3 * (top - bottom)  # a few µm: the separation (to 1e-13 m) has a clean second difference
    for _ in range(3):
        x0, n0, centre = pair.pinion_points(ell, h, guess)
        solved = np.isfinite(centre).all(axis=1)
        guess = np.where(solved[:, None], centre, guess)  # the next solves start next to their point
        g = [
            pair.separation(*pair.pinion_points(ell, np.clip(h - dh, bottom, top), guess)[:2], rolls)[0],
            pair.separation(x0, n0, rolls)[0],
            pair.separation(*pair.pinion_points(ell, np.clip(h + dh, bottom, top), guess)[:2], rolls)[0],
        ]
        with np.errstate(all="ignore"):
            curv = (g[0] - 2 * g[1] + g[2]) / dh**2
            slope = (g[2] - g[0]) / (2 * dh)
            step = np.where(curv > 0, -slope / curv, 0.0)
        h = np.clip(h + np.clip(np.nan_to_num(step), -(top - bottom) / n_h, (top - bottom) / n_h), bottom, top)
    x, n, params = pair.pinion_points(ell, h, guess)
    gap, hit, gear_normal = pair.separation(x, n, rolls)
    valid = np.isfinite(gap) & pair.on_gear_flank(hit) & (gap < options.max_separation)
    # The relative curvature across the valley: d²t/dh² over the square of the step across
    # the contact line that dh makes.
    xh_plus = pair.pinion_points(ell, np.clip(h + dh, bottom, top), params)[0]
    xh_minus = pair.pinion_points(ell, np.clip(h - dh, bottom, top), params)[0]
    g_plus = pair.separation(xh_plus, n, rolls)[0]
    g_minus = pair.separation(xh_minus, n, rolls)[0]
    with np.errstate(all="ignore"):
        curvature = (g_plus - 2 * gap + g_minus) / dh**2
    # A valley cut off by an edge of the active profile has no curvature across it: the clipped
    # stencil would give a slope over dh. NaN, so the loaded analysis takes the median.
    curvature[(h - dh <= bottom) | (h + dh >= top)] = np.nan
    valleys = _Valleys(ri, li, rolls, x, hit, gear_normal, gap, valid, (xh_plus - xh_minus) / (2 * dh)[:, None])
    return _unloaded_result(pair, valleys, phi, ks, curvature, ell, h, options)


def _node_spacing(flank: Flank) -> float:
    d = np.concatenate(
        [
            np.linalg.norm(np.diff(flank.position, axis=0), axis=-1).ravel(),
            np.linalg.norm(np.diff(flank.position, axis=1), axis=-1).ravel(),
        ]
    )
    return float(np.nanmax(d))


class _Valleys(NamedTuple):
    """The refined valley points of :func:`unloaded_contact`, one per (Φ, slice) row."""

    roll_row: np.ndarray  # row of the (roll angle, tooth pair) grid
    slice: np.ndarray
    roll: np.ndarray  # Φ
    x: np.ndarray  # pinion point (body frame)
    hit: np.ndarray  # gear point (gear body frame)
    gear_normal: np.ndarray
    gap: np.ndarray
    valid: np.ndarray
    x_h: np.ndarray  # d(pinion point)/dh


def _unloaded_result(pair: FlankPair, v: _Valleys, phi, ks, curvature, ell, h, options) -> UnloadedContact:
    """The cells of :func:`unloaded_contact` in the pair frame, with their rotation radii,
    curvatures and lengths, and the whole-flank transmission error of each roll angle."""
    fr = pair.frame
    cycle = 2 * math.pi / fr.blank.design.pinion_teeth
    jp, jg = pair.senses
    a1, _ = fr.axis(0)
    a2, _ = fr.axis(1)
    n_roll = len(phi)
    sign = 1.0 if pair.side == "drive" else -1.0
    ok = v.valid
    roll = v.roll[ok]
    # Into the pair frame at the roll angle (the pinion at Φ, the gear at Φ z1/z2).
    pos = rotate(v.x[ok] - a1, jp, roll) + a1
    normal_gear = rotate(v.gear_normal[ok], jg, roll * pair.gear_speed)
    normal = -sign * normal_gear  # the load on the gear (drive) or on the pinion (coast)
    arm = rotation_radius(normal, pos, a1, jp)
    x_h = rotate(v.x_h[ok], jp, roll)
    across = x_h - np.einsum("ij,ij->i", x_h, normal)[:, None] * normal
    roll_index = v.roll_row[ok] // len(ks)
    k = ks[v.roll_row[ok] % len(ks)]
    # Contact-line direction: the valley points of neighbouring slices of one pair and roll.
    line = _line_direction(pos, roll_index, k, v.slice[ok], normal)
    across_line = np.abs(np.einsum("ij,ij->i", across, np.cross(normal, line)))
    with np.errstate(all="ignore"):
        kappa = curvature[ok] / across_line**2
    kappa = np.where(np.isfinite(kappa), kappa, 0.0)  # 0: no valley (a cell at an edge of a flank)
    length = _cell_lengths(pos, roll_index, k, v.slice[ok])
    ell_g, h_g = pair.gear_section(v.hit[ok])
    v_p = np.cross(jp, pos - a1)
    v_g = pair.gear_speed * np.cross(jg, pos - a2)
    cells = pd.DataFrame(
        {
            "roll_index": roll_index,
            "roll_angle": phi[roll_index],
            "pair": k,
            "slice": v.slice[ok],
            "gap": v.gap[ok],
            "rx": pos[:, 0],
            "ry": pos[:, 1],
            "rz": pos[:, 2],
            "nx": normal[:, 0],
            "ny": normal[:, 1],
            "nz": normal[:, 2],
            "arm": arm,
            "pinion_ell": ell[ok],
            "pinion_h": h[ok],
            "gear_ell": ell_g,
            "gear_h": h_g,
            "curvature": kappa,
            "length": length,
            "meshing": np.einsum("ij,ij->i", normal, v_p - v_g),
        }
    ).sort_values(["roll_index", "pair", "slice"], kind="stable", ignore_index=True)
    missing = sorted(set(range(n_roll)) - set(cells["roll_index"]))
    if missing:
        raise GearpipeError(
            f"ease_off: no contact within {options.max_separation:g} m at {len(missing)} of {n_roll} roll "
            "angles (the flanks do not touch there: too much ease-off or settings far from the blank's)"
        )
    arm_nominal = mean_arm(fr, pair.pinion, pair.senses[0])
    rolls = cells["roll_angle"].to_numpy() + cells["pair"].to_numpy() * cycle
    index, e, path_ell, path_h = _path_of_contact(pair, cells, rolls, sign)
    least = pd.DataFrame({"roll_index": index, "e": e, "ell": path_ell, "h": path_h})
    least = least.loc[least.groupby("roll_index")["e"].idxmin()].set_index("roll_index")
    at = cells["roll_index"]
    cells["e_unloaded"] = least["e"].reindex(at).to_numpy() * arm_nominal
    cells["path_ell"] = least["ell"].reindex(at).to_numpy()
    cells["path_h"] = least["h"].reindex(at).to_numpy()
    return UnloadedContact(fr, pair.side, cells, transmission_error(cells), arm_nominal, pair.pinion.grid.ell[:, 0])


def mean_arm(frame: PairFrame, pinion: Flank, sense) -> float:
    """|λ| at a pinion flank's mean point, (ℓ, h) = (0, 0) of its axial section (on the pitch
    cone at the mean cone distance), along its normal, for the pinion turning about ``sense``:
    the same whatever the grid."""
    x, n, _ = flank_points(frame, pinion, np.zeros(1), np.zeros(1))
    return float(abs(rotation_radius(n[0], x[0], frame.axis(0)[0], sense)))


def _line_segments(pos, roll_index, pair, slice_):
    """The cells sorted along their contact lines (roll angle, tooth pair, then slice), and the
    segment from each sorted cell to the next where both are on one line (else 0).

    Returns
    -------
    order : ndarray
        The sort.
    segment : ndarray (n − 1, 3)
        Sorted cell i + 1 less sorted cell i, zero between lines.
    """
    order = np.lexsort((slice_, pair, roll_index))
    same = (
        (np.diff(roll_index[order]) == 0) & (np.diff(pair[order]) == 0) & (np.diff(slice_[order]) == 1)
    )  # consecutive slices of one line
    p = pos[order]
    return order, np.where(same[:, None], p[1:] - p[:-1], 0.0)


def _line_direction(pos, roll_index, pair, slice_, normal):
    """Unit direction of the contact line at each cell, from its neighbours on the line."""
    order, seg = _line_segments(pos, roll_index, pair, slice_)
    d = np.zeros((len(order), 3))
    d[:-1] += seg
    d[1:] += seg
    out = np.empty_like(d)
    out[order] = d
    out -= np.einsum("ij,ij->i", out, normal)[:, None] * normal
    with np.errstate(all="ignore"):
        return out / np.linalg.norm(out, axis=1, keepdims=True)


def _cell_lengths(pos, roll_index, pair, slice_):
    """Contact-line length of each cell: half the distance to each neighbour on its line (a
    cell alone on its line: the mean segment)."""
    order, seg = _line_segments(pos, roll_index, pair, slice_)
    seg = np.linalg.norm(seg, axis=1)
    length = np.zeros(len(order))
    length[:-1] += seg / 2
    length[1:] += seg / 2
    alone = length == 0
    if alone.any():
        length[alone] = np.mean(seg[seg > 0]) if (seg > 0).any() else 1e-3
    out = np.empty(len(order))
    out[order] = length
    return out


#: The blank key behind each key of the virtual cylindrical pair, for its errors.
VIRTUAL_BLANK_KEYS = {
    "pinion_teeth": "pinion_teeth",
    "gear_teeth": "gear_teeth",
    "normal_module": "gear_outer_pitch_diameter",
    "normal_pressure_angle": "{side}_pressure_angle",
    "helix_angle": "spiral_angle",
    "face_width": "face_width",
    "pinion_shift": "profile_shift",
    "gear_shift": "profile_shift",
    "addendum_factor": "addendum_factor",
    "dedendum_factor": "dedendum_factor",
    "pinion_thickness_modification": "thickness_modification",
    "gear_thickness_modification": "thickness_modification",
}


def virtual_pair(frame: PairFrame, side: str) -> GearPairGeometry:
    """The virtual cylindrical pair of one side of a blank
    (:func:`~gearpipe.tca.hypoid.virtual_cylindrical_pair`: the mean radii, pitch angles and
    spiral angles, the mean normal module, the side's generated pressure angle, the gear's face
    width and the blank's depths), whose tooth sections give the compliance; its errors name the
    blank key behind (``blank.<key>``)."""
    try:
        return _virtual_pair(frame, side)
    except GearpipeError as exc:
        if exc.key in VIRTUAL_BLANK_KEYS:
            raise exc.rekeyed(
                f"blank.{VIRTUAL_BLANK_KEYS[exc.key].format(side=side)}",
                f"in the {side} side's virtual cylindrical pair, whose tooth sections give the compliance, "
                "docs/tca.md §10",
            ) from None
        raise


def _virtual_pair(frame: PairFrame, side: str) -> GearPairGeometry:
    v, d = frame.values, frame.blank.design
    alpha = v["alpha_nD" if side == "drive" else "alpha_nC"]
    shifts = (d.profile_shift, -d.profile_shift)
    m = frame.v("m_mn")
    # The real teeth's mean normal thicknesses: the gear's as the blank gives it (its cutter's
    # point width), the pinion's what is left of the pitch (a conjugate pinion fills the gear's
    # tooth space, tests/test_tca_flanks.py). The profile shift alone would leave out the
    # blank's thickness modification, which the 3-D FE tooth shows matters (docs/tca.md §2).
    gear = frame.v("smn2")
    thickness = (math.pi * m - gear, gear)
    modifications = tuple(
        (s / m - math.pi / 2 - 2 * x * math.tan(math.radians(alpha))) / 2 for s, x in zip(thickness, shifts)
    )
    return virtual_cylindrical_pair(
        (frame.v("dm1") / 2, frame.v("dm2") / 2),
        (frame.cone_angle(0), frame.cone_angle(1)),
        (v["beta_m1"], v["beta_m2"]),
        m,
        alpha,
        frame.v("bi2") + frame.v("be2"),
        shifts,
        d.addendum_factor,
        d.dedendum_factor,
        modifications,
    )


def _virtual_roll(frame: PairFrame, geom: GearPairGeometry, member: int, ell, h):
    """Roll length on the virtual member's profile of a point at (ℓ, h) of its axial section:
    the height scaled to the mean section by the tooth taper (cone distance R_m/(R_m + ℓ))."""
    cone = frame.v(f"Rm{member + 1}")
    radius = geom.reference_radii[member] + np.asarray(h) * cone / (cone + np.asarray(ell))
    rb = geom.base_radii[member]
    return np.sqrt(np.maximum(radius**2 - rb**2, 0.0))


def slice_coupling(geom: GearPairGeometry, slices, compliance: ComplianceOptions) -> list[np.ndarray]:
    """The face coupling weights of pinion and gear over the pinion's face ``slices`` (ℓ [m],
    equally spaced), from the virtual pair ``geom``
    (:func:`~gearpipe.tca.compliance.face_coupling`; the identity without coupling)."""
    n = len(slices)
    width = float(slices[1] - slices[0]) * n
    if not compliance.coupling:
        return [np.eye(n), np.eye(n)]
    return [face_coupling(width, n, coupling_length(geom, m)) for m in (0, 1)]


def flank_loaded_contact(
    unloaded: UnloadedContact,
    load_case: LoadCase,
    compliance: ComplianceOptions = ComplianceOptions(),
    solver: SolverOptions = SolverOptions(),
) -> LoadedContact:
    """The loaded tooth contact analysis of one load case on the cells of ``unloaded``.

    ``load_case.flank`` must be the side of the flank pair; its modifications and misalignment
    must be none (a real-flank design carries its relief in its ease-off).
    """
    if load_case.flank != unloaded.side:
        raise GearpipeError(
            f"flank: the load case is on the {load_case.flank} flank, the flanks are the {unloaded.side}"
        )
    if load_case.modifications != FlankModifications() or load_case.misalignment != Misalignment():
        raise GearpipeError(
            "modifications: a face-milled pair carries its relief in its ease-off and its placement in its blank; "
            "the load case's flank modifications and misalignment must be none"
        )
    fr = unloaded.frame
    geom = virtual_pair(fr, unloaded.side)
    check_load(geom, load_case, compliance)
    c = unloaded.cells
    n_roll = int(c["roll_index"].max()) + 1
    ell_nodes = unloaded.slices
    slice_width = float(ell_nodes[1] - ell_nodes[0])
    roll1 = _virtual_roll(fr, geom, 0, c["pinion_ell"].to_numpy(), c["pinion_h"].to_numpy())
    roll2 = _virtual_roll(fr, geom, 1, c["gear_ell"].to_numpy(), c["gear_h"].to_numpy())
    with np.errstate(all="ignore"):
        c_tooth = [tooth_compliance(geom, 0, roll1, compliance), tooth_compliance(geom, 1, roll2, compliance)]
    for member, ct in enumerate(c_tooth):
        if not (np.isfinite(ct) & (ct > 0)).all():
            name = ("pinion", "gear")[member]
            raise GearpipeError(
                f"{name}_teeth: the {name}'s tooth compliance of its virtual cylindrical gear is not positive at some "
                "cells; expected teeth that give a positive compliance"
            )
    depths = [
        contact_depth(geom, 0, roll1),
        contact_depth(geom, 1, roll2),
    ]
    kappa = c["curvature"].to_numpy()
    good = np.isfinite(kappa) & (kappa > 0)
    # Cells at an edge of the active flank have no valley across the line: the median of the rest.
    kappa = np.where(good, kappa, np.median(kappa[good]) if good.any() else 1.0 / geom.normal_module)
    radius = 1.0 / kappa
    grid = ContactGrid(
        roll_angle=c["roll_angle"].to_numpy(),
        roll_index=c["roll_index"].to_numpy(),
        pair=c["pair"].to_numpy(),
        slice=c["slice"].to_numpy(),
        s=roll1,
        y=c["pinion_ell"].to_numpy() - ell_nodes[0],
        length=c["length"].to_numpy(),
        slice_width=slice_width,
        roll_angles=np.sort(c["roll_angle"].unique()),
    )
    where = Placement(
        grid.roll_angle,
        c[["rx", "ry", "rz"]].to_numpy(),
        c[["nx", "ny", "nz"]].to_numpy(),
        c["arm"].to_numpy(),
        unloaded.arm_nominal,
    )
    coupling = slice_coupling(geom, ell_nodes, compliance)

    def hertz(idx, q):
        b = line_contact_half_width(radius[idx], q, compliance)
        return flattening_compliance(b, [depths[0][idx], depths[1][idx]], compliance)

    options = dataclasses.replace(solver, roll_angles=n_roll)
    result = distribute_load(geom, load_case, grid, where, c["gap"].to_numpy(), c_tooth, coupling, hertz, options)
    # The unloaded TE of the whole flank, not only of the cells (they lie on face slices).
    per = result.per_roll_angle.copy()
    per["e_unloaded"] = unloaded.per_roll_angle["e_unloaded"].to_numpy()
    per["k_m"] = per["total_force"] / (per["e_loaded"] - per["e_unloaded"])
    cells = result.cells
    cells["e_unloaded"] = per["e_unloaded"].to_numpy()[grid.roll_index]
    for name in FLANK_COLUMNS:
        cells[name] = c[name].to_numpy()
    return LoadedContact(geom, load_case, cells, per)


def flank_gear_pair(
    frame: PairFrame, gear_tool, pinion_inertia: float, gear_inertia: float, backlash: float, damping_ratio: float
) -> GearPair:
    """The :class:`~gearpipe.tca.contact.GearPair` of a pair frame's tables: the pinion axis in
    its drive sense (:func:`~gearpipe.tca.flanks.drive_senses`, from the gear's convex
    ``gear_tool``), the gear axis against its own, as Eq. (4) takes it (the gear turns
    negatively about its axis when the pinion turns positively about its own)."""
    d = frame.blank.design
    k1, k2 = drive_senses(frame, gear_tool, "convex")
    a1, _ = frame.axis(0)
    a2, _ = frame.axis(1)
    return GearPair(
        d.pinion_teeth,
        d.gear_teeth,
        pinion_inertia,
        gear_inertia,
        backlash,
        damping_ratio,
        Axis(tuple(a1), tuple(k1)),
        Axis(tuple(a2), tuple(-k2)),
    )
