"""3-D finite elements of a face-milled (spiral bevel or hypoid) tooth between its real flanks:
the reference the slice model of the flank contact analysis is checked against (docs/tca.md §2).

The tooth of one member is meshed in the coordinates its flanks are solved in: ℓ along the
pitch generatrix from the mean point (toe to heel), h square to it (root cone to face cone), and
t across the tooth from the loaded flank (t = 0) to the member's other flank (t = 1). A node
(ℓ, h, t) is the axial-section point (ℓ, h) turned about the member's axis to the angle
θ = θ_a + t (θ_b − θ_a) between the two flanks' angles there (both solved exactly,
:func:`~gearpipe.tca.flanks.flank_points`). Each cell of the (ℓ, h, t) grid is cut into six
tetrahedra (Kuhn's rule, which matches on shared faces), quadratic ones (P2) in the solve.

The flank generation gives the flanks down to the start of the active flank, not the fillet the
blade's edge cuts. Below it, to the root cone, each flank follows the fillet of the side's
virtual cylindrical gear (the rack-cut trochoid of its normal section, scaled to the face
position by the tooth taper, as the slice model scales the tooth; docs/tca.md §10), joined to
the real flanks at the lowest grid node where both are solved. The tooth is built in at the root
cone, as the slice model's cantilever is at the root circle
(:func:`~gearpipe.tca.fe.tooth_on_rigid_base`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..errors import GearpipeError
from .compliance import Material
from .cutting import perpendicular_frame
from .fe import STEEL, FaceInfluence, PatchLoad, _skfem, hertz_profile, patch_influence, positively_oriented
from .flanks import (
    FLANK_SIDES,
    axial_angle,
    axial_section,
    face_limits,
    flank_points,
    local_cos_spiral,
    root_height,
    section_limits,
)
from .geometry import half_tooth

#: Default cells of the tooth: along the face, up the profile, across the tooth.
TOOTH_CELLS = (24, 12, 6)
#: Half-width of the patches' Hertzian pressure [mean normal modules]: wide enough for the
#: default cells to resolve the flattening under it, which the work-conjugate reading includes.
LOAD_HALF_WIDTH = 0.5


@dataclass(frozen=True)
class FlankTooth:
    """A tetrahedral mesh of one tooth between its real flanks (:func:`flank_tooth`).

    Attributes
    ----------
    mesh : skfem.MeshTet
        In the pair frame at rotation 0, metres.
    index : ndarray (3, vertices)
        The (i, j, k) grid numbers of each vertex: along the face, up from the root cone,
        across from the loaded flank.
    member : int
    side : str
        The side (drive or coast) whose flank is the loaded one (k = 0).
    """

    mesh: object
    index: np.ndarray
    member: int
    side: str

    def _boundary_facets(self, axis: int, number: int) -> np.ndarray:
        facets = self.mesh.boundary_facets()
        return facets[(self.index[axis][self.mesh.facets[:, facets]] == number).all(axis=0)]

    def held_facets(self) -> np.ndarray:
        """Boundary facets on the root cone (j = 0), where the tooth is built in."""
        return self._boundary_facets(1, 0)

    def flank_facets(self) -> np.ndarray:
        """Boundary facets on the loaded flank (k = 0)."""
        return self._boundary_facets(2, 0)


def _flank(design, member: int, side: str):
    pair = design.flank_pair(side)
    return pair.pinion if member == 0 else pair.gear


def _virtual_half_thickness(design, member: int, side: str):
    """s(ρ) [m]: the half arc thickness of the side's virtual normal-section tooth at radius ρ
    from the fillet's foot to the tip, and the section's reference and root radii."""
    from .flank_contact import virtual_pair

    section = virtual_pair(design.frame, side).normal_section()
    r, psi = half_tooth(section, member)
    keep = r > section.root_radii[member] * (1 + 1e-12)
    r, psi = r[keep], psi[keep]
    r, first = np.unique(r, return_index=True)  # the tip circle's points share one radius
    s = r * psi[first]
    return (lambda rho: np.interp(rho, r, s)), section.reference_radii[member], section.root_radii[member]


def flank_tooth(design, member: int, side: str, cells: tuple[int, int, int] = TOOTH_CELLS) -> FlankTooth:
    """The mesh of one tooth of a face-milled member (0 pinion, 1 gear) of ``design``
    (:class:`~gearpipe.tca.face_milled.FaceMilledDesign`), the ``side`` flank (drive or coast)
    loaded, in ``cells`` = (along the face, up the profile, across the tooth) cells
    (module docstring)."""
    skfem, _, _ = _skfem()
    if not (len(cells) == 3 and all(isinstance(n, int) and n >= 1 for n in cells)):
        raise GearpipeError(f"cells: {cells!r}, expected three whole numbers ≥ 1")
    if side not in FLANK_SIDES:
        raise GearpipeError(f"side: {side!r}, expected 'drive' or 'coast'")
    other = "coast" if side == "drive" else "drive"
    fr = design.frame
    n_l, n_h, n_t = cells
    i = member + 1
    loaded, opposite = _flank(design, member, side), _flank(design, member, other)
    toe, heel = face_limits(fr, member)
    ell = np.linspace(toe, heel, n_l + 1)
    edge = loaded.generation.tool.blade.edge_height if member == 1 else 0.0
    bottom, top = section_limits(fr, member, ell, edge)
    root = root_height(fr, member, ell)
    h = root[:, None] + (top - root)[:, None] * np.linspace(0.0, 1.0, n_h + 1)[None, :]
    ell2 = np.repeat(ell[:, None], n_h + 1, axis=1)

    # Both flanks' angles about the axis at every (ℓ, h) node on the active flank.
    active = h >= bottom[:, None] - 1e-12
    theta = {}
    for name, flank in (("a", loaded), ("b", opposite)):
        t = np.full(h.shape, np.nan)
        x, _, _ = flank_points(fr, flank, ell2[active], h[active])
        t[active] = axial_angle(fr, member, x)
        theta[name] = t
    z_teeth = (fr.blank.design.pinion_teeth, fr.blank.design.gear_teeth)[member]
    pitch = 2 * math.pi / z_teeth
    # Into the tooth from the loaded flank is against its outward normal's turning direction.
    x_mid, n_mid, _ = flank_points(fr, loaded, [0.0], [0.0])
    a, k = fr.axis(member)
    sense = -np.sign(n_mid[0] @ np.cross(k, x_mid[0] - a))
    width = np.remainder(sense * (theta["b"] - theta["a"]), pitch)  # the tooth, not a space
    solved = np.isfinite(width) & active
    solved &= np.flip(np.cumprod(np.flip(solved, axis=1), axis=1), axis=1).astype(bool)  # and all above
    if not solved[:, -1].all() or (solved.sum(axis=1) < 2).any():
        raise GearpipeError("cells: the flanks have no points over the top of some face columns; use fewer cells")
    theta["b"] = theta["a"] + sense * width  # the other flank of this tooth, not of another

    # Below the lowest solved node of each column: the virtual gears' fillets (module docstring).
    cone = fr.v(f"Rm{i}")
    scale = (cone + ell) / cone
    fillets = {s: _virtual_half_thickness(design, member, s) for s in (side, other)}
    radius = axial_section(fr, member, ell2, h)[1]
    for col in range(n_l + 1):
        j0 = int(np.argmax(solved[col]))
        if j0 == 0:
            continue
        # The spiral turns the tooth's normal thickness into an arc about the axis.
        cos_spiral = float(local_cos_spiral(fr, loaded, ell[col], h[col, j0])[0])
        below = np.arange(j0)
        shift = {}
        for s, name in ((side, "a"), (other, "b")):
            half, r_ref, r_root = fillets[s]
            rho = np.maximum(r_ref + h[col] / scale[col], r_root)
            shift[name] = scale[col] * (half(rho[below]) - half(rho[j0])) / (radius[col, below] * cos_spiral)
        # The tooth's middle keeps its drift in h from the two lowest solved nodes.
        drift = (theta["a"][col, j0 + 1] + theta["b"][col, j0 + 1] - theta["a"][col, j0] - theta["b"][col, j0]) / 2
        drift /= h[col, j0 + 1] - h[col, j0]
        dh = h[col, below] - h[col, j0]
        theta["a"][col, below] = theta["a"][col, j0] + drift * dh - sense * shift["a"]
        theta["b"][col, below] = theta["b"][col, j0] + drift * dh + sense * shift["b"]
    width = sense * (theta["b"] - theta["a"])
    if not (width > 0).all():
        col, row = np.argwhere(~(width > 0))[0]
        raise GearpipeError(
            f"cells: the tooth's flanks cross at ℓ = {ell[col] * 1e3:.3g} mm, h = {h[col, row] * 1e3:.3g} mm "
            f"(the fillet joined below the active flank, which starts at h = {bottom[col] * 1e3:.3g} mm there)"
        )

    tt = np.linspace(0.0, 1.0, n_t + 1)
    angle = theta["a"][:, :, None] + sense * width[:, :, None] * tt[None, None, :]
    z, r = axial_section(fr, member, ell2, h)
    e1, e2 = perpendicular_frame(k)
    z, r = z[..., None], r[..., None]
    points = np.stack(
        [a[m] + k[m] * z + r * (np.cos(angle) * e1[m] + np.sin(angle) * e2[m]) for m in range(3)]
    ).reshape(3, -1)
    grid = np.meshgrid(np.arange(n_l + 1), np.arange(n_h + 1), np.arange(n_t + 1), indexing="ij")
    index = np.stack(grid).reshape(3, -1)
    return FlankTooth(skfem.MeshTet(points, _kuhn_tetrahedra((n_l, n_h, n_t), points)), index, member, side)


def _kuhn_tetrahedra(cells: tuple[int, int, int], points: np.ndarray) -> np.ndarray:
    """The six tetrahedra of each cell of a structured (n_l, n_h, n_t) grid, by Kuhn's rule
    (the paths from a cell's lowest corner to its highest along the axes in each order), which
    cut shared faces alike; oriented positively."""
    from itertools import permutations

    n_l, n_h, n_t = cells

    def vertex(i, j, k):
        return (i * (n_h + 1) + j) * (n_t + 1) + k

    i, j, k = (g.ravel() for g in np.meshgrid(np.arange(n_l), np.arange(n_h), np.arange(n_t), indexing="ij"))
    tets = []
    for order in permutations(range(3)):
        corner = [i.copy(), j.copy(), k.copy()]
        path = [vertex(*corner)]
        for axis in order:
            corner[axis] = corner[axis] + 1
            path.append(vertex(*corner))
        tets.append(np.stack(path))
    return positively_oriented(points, np.concatenate(tets, axis=1))


def _contact_cells(unloaded, roll_index: int | None, pair: int | None):
    """The cells of one tooth pair at one roll angle, by slice: by default the pair and roll
    angle with the most cells (of those, the roll angle nearest the middle)."""
    c = unloaded.cells
    counts = c.groupby(["roll_index", "pair"]).size()
    if roll_index is None or pair is None:
        middle = (c["roll_index"].max() + 1) / 2
        best = counts[counts == counts.max()].reset_index()
        pick = best.iloc[int(np.argmin(np.abs(best["roll_index"] - middle)))]
        roll_index, pair = int(pick["roll_index"]), int(pick["pair"])
    cells = c[(c["roll_index"] == roll_index) & (c["pair"] == pair)].sort_values("slice")
    if len(cells) < 2:
        raise GearpipeError(f"roll_index: {roll_index}, pair {pair} has {len(cells)} cells; expected a contact line")
    return cells


def _dense_line(points: np.ndarray, per_segment: int = 64):
    """A contact line through ``points`` (n, 3), in order, as dense samples (m, 3) and their
    parameter (the point number, fractional between points): a cubic through the points (a
    straight line through two), continued half a segment beyond each end along its end tangent
    (a cubic extrapolated would curve off the flank)."""
    from scipy.interpolate import CubicSpline

    n = len(points)
    inner = np.linspace(0.0, n - 1.0, per_segment * (n - 1) + 1)
    if n == 2:
        curve = points[0] + inner[:, None] * (points[1] - points[0])
        tangents = (points[1] - points[0], points[1] - points[0])
    else:
        spline = CubicSpline(np.arange(n), points, axis=0)
        curve, tangents = spline(inner), (spline(0.0, 1), spline(n - 1.0, 1))
    step = np.linspace(0.0, 0.5, per_segment // 2 + 1)[1:]
    before = curve[0] - step[::-1, None] * tangents[0]
    after = curve[-1] + step[:, None] * tangents[1]
    return np.concatenate([before, curve, after]), np.concatenate([-step[::-1], inner, n - 1.0 + step])


def fe_flank_influence(
    design,
    side: str,
    member: int,
    cells: tuple[int, int, int] = TOOTH_CELLS,
    roll_angles: int = 16,
    roll_index: int | None = None,
    pair: int | None = None,
    load_half_width: float | None = None,
    material: Material = STEEL,
) -> FaceInfluence:
    """Influence coefficients along the contact line of one face-milled tooth between its real
    flanks (:func:`flank_tooth`), by quadratic tetrahedra.

    The contact line is that of the unloaded contact analysis of ``side`` (``roll_angles`` roll
    angles; one tooth pair at one of them, by default the one with the most cells): a cubic
    through the cells' points on the member's flank, one patch per cell from midway to its
    neighbours (half a cell beyond the ends along the end tangents, where the flank goes so far,
    and no further: points whose nearest point of the line is its end carry nothing). Each patch carries in
    turn a unit normal force, a Hertzian pressure of half-width ``load_half_width`` [m] (default
    :data:`LOAD_HALF_WIDTH` mean normal modules) across the line, square to the flank at its cell. The result is
    work-conjugate (:func:`~gearpipe.tca.fe.patch_influence`); its ``roll`` are the cells' roll
    lengths on the side's virtual cylindrical gear (scaled by the tooth taper, as the loaded
    contact analysis takes the compliance) and ``patch_width`` the slices' width, so that
    :func:`flank_slice_influence` gives the slice model's matrix of the same patches."""
    from scipy.spatial import cKDTree

    from .flank_contact import _virtual_roll, virtual_pair

    fr = design.frame
    unloaded = design.unloaded(side, roll_angles)
    c = _contact_cells(unloaded, roll_index, pair)
    name = ("pinion", "gear")[member]
    ell, h = c[f"{name}_ell"].to_numpy(), c[f"{name}_h"].to_numpy()
    flank = _flank(design, member, side)
    x, n, _ = flank_points(fr, flank, ell, h)
    half = LOAD_HALF_WIDTH * fr.v("m_mn") if load_half_width is None else load_half_width
    tooth = flank_tooth(design, member, side, cells)
    mesh = tooth.mesh
    line, u = _dense_line(x)
    tree = cKDTree(line)
    facets = tooth.flank_facets()
    centres = mesh.p[:, mesh.facets[:, facets]].mean(axis=1)
    cell_size = np.linalg.norm(mesh.p[:, mesh.facets[0, facets]] - mesh.p[:, mesh.facets[1, facets]], axis=0).max()
    strip = facets[tree.query(centres.T)[0] < half + cell_size]
    if not len(strip):
        raise GearpipeError("cells: the flank's facets miss the contact line; use more cells")

    def nearest(points):
        """Distance to the line and the parameter of its nearest sample; NaN where that is an
        end sample (the point lies beyond an end of the line, where no patch reaches)."""
        shape = points.shape[1:]
        d, at = tree.query(points.reshape(3, -1).T)
        where = np.where((at == 0) | (at == len(u) - 1), np.nan, u[at])
        return d.reshape(shape), where.reshape(shape)

    loads = []
    for j in range(len(c)):

        def pressure(p, j=j):
            d, where = nearest(p)
            with np.errstate(invalid="ignore"):
                inside = np.abs(where - j) <= 0.5  # NaN (beyond the ends) is outside every patch
            return hertz_profile(d, half) * inside

        loads.append(PatchLoad(strip, pressure, -n[j]))
    influence = patch_influence(mesh, tooth.held_facets(), loads, material)
    roll = _virtual_roll(fr, virtual_pair(fr, side), member, ell, h)
    width = float(unloaded.slices[1] - unloaded.slices[0])
    return FaceInfluence(ell, roll, c["slice"].to_numpy(), width, influence, mesh.p.shape[1])


def flank_slice_influence(design, side: str, member: int, face: FaceInfluence, coupled: bool, load_half_width=None):
    """The slice model's influence matrix [m/N] of the patches of a :func:`fe_flank_influence`
    result, as the loaded flank contact analysis builds it: the side's virtual cylindrical gear
    in its normal section at each cell's scaled height (plane-strain FE on the same rigid base,
    :func:`~gearpipe.tca.fe.slice_model_influence`), coupled across the face slices as there
    (``coupled``) or not."""
    from .compliance import ComplianceOptions
    from .fe import curve_rolls, slice_model_influence
    from .flank_contact import slice_coupling, virtual_pair

    fr = design.frame
    geom = virtual_pair(fr, side)
    slices = design.flank_pair(side).pinion.grid.ell[:, 0]  # the unloaded analysis's face slices
    weights = slice_coupling(geom, slices, ComplianceOptions(coupling=coupled))[member]
    half = LOAD_HALF_WIDTH * fr.v("m_mn") if load_half_width is None else load_half_width
    # The taper scaling can put cells near the tip beyond the virtual tooth's tip (a tooth
    # deeper at the heel than the cone distance scales): the plane-strain tooth is loaded no
    # higher than its compliance curve's last point there.
    section = geom.normal_section()
    top = curve_rolls(section, member)[-1]
    rho_top = math.sqrt(top**2 + section.base_radii[member] ** 2) - section.reference_radii[member]
    rho_top += geom.reference_radii[member]
    roll = np.minimum(face.roll, math.sqrt(rho_top**2 - geom.base_radii[member] ** 2))
    return slice_model_influence(geom, member, dataclasses.replace(face, roll=roll), weights, half)


@dataclass(frozen=True)
class FlankComparison:
    """The 3-D tooth and the slice model on the same patches (:func:`flank_comparison`).

    Attributes
    ----------
    face : FaceInfluence
        The 3-D tooth's influence matrix and its patches.
    coupled, independent : ndarray
        The slice model's matrices [m/N], slices coupled across the face or not.
    """

    face: FaceInfluence
    coupled: np.ndarray
    independent: np.ndarray

    def stiffness_ratio(self, coupled: bool = True) -> float:
        """The slice model's stiffness of a uniform approach of the patches, 1ᵀC⁻¹1, over the
        3-D tooth's."""
        model = self.coupled if coupled else self.independent
        return float(np.linalg.inv(model).sum() / np.linalg.inv(self.face.influence).sum())

    def to_pandas(self):
        """One row per patch: ``ell`` [m] of its cell, ``slice``, and the forces [N/m] each patch
        takes for a uniform approach of all of them (``fe``, ``coupled``, ``independent``:
        C⁻¹1 per unit approach)."""
        import pandas as pd

        ones = np.ones(len(self.face.slices))
        return pd.DataFrame(
            {
                "ell": self.face.z,
                "slice": self.face.slices,
                **{
                    name: np.linalg.solve(matrix, ones)
                    for name, matrix in (
                        ("fe", self.face.influence),
                        ("coupled", self.coupled),
                        ("independent", self.independent),
                    )
                },
            }
        )


def flank_comparison(design, side: str, member: int, cells=TOOTH_CELLS, load_half_width=None) -> FlankComparison:
    """The 3-D tooth of :func:`fe_flank_influence` and the slice model of
    :func:`flank_slice_influence` on its patches, coupled and not, under the same pressure
    (half-width ``load_half_width``, default :data:`LOAD_HALF_WIDTH` m_mn)."""
    half = LOAD_HALF_WIDTH * design.frame.v("m_mn") if load_half_width is None else load_half_width
    face = fe_flank_influence(design, side, member, cells, load_half_width=half)
    coupled, independent = (flank_slice_influence(design, side, member, face, c, half) for c in (True, False))
    return FlankComparison(face, coupled, independent)
