"""Plane-strain finite elements: the reference the tooth-compliance model is checked against
(docs/tca.md §2).

scikit-fem (the ``fe`` extra) assembles and solves linear elasticity with quadratic triangles
(P2, which bend without locking); this module only meshes a polygon and states the loads and
supports. Meshes: the polygon's edges resampled at a spacing, a hexagonal lattice of interior
points at that spacing, their Delaunay triangulation (scipy), the triangles whose centroids
fall outside the polygon dropped. Quadratic triangles on straight-sided cells: a curved
boundary is its polygon, so the polygon should follow it to well under the accuracy asked.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..errors import GearpipeError
from .compliance import Material


def _skfem():
    try:
        import skfem
        from skfem.models.elasticity import lame_parameters, linear_elasticity
    except ImportError:  # pragma: no cover - depends on the installation
        raise GearpipeError(
            "the finite-element reference needs scikit-fem: pip install 'gearpipe[fe]' (or make setup)"
        ) from None
    return skfem, lame_parameters, linear_elasticity


def _shoelace(poly) -> float:
    return 0.5 * abs(np.dot(poly[:, 0], np.roll(poly[:, 1], -1)) - np.dot(poly[:, 1], np.roll(poly[:, 0], -1)))


def triangulate(polygon, spacing: float, holes=(), size: Callable | None = None):
    """A triangle mesh (``skfem.MeshTri``) of the simple ``polygon`` (n, 2) [m] less its
    ``holes`` (polygons inside it), its cells ``spacing`` [m] across, or ``size(points)`` (n,)
    [m] (≥ spacing) where given: every edge resampled at the local size, interior points on
    hexagonal lattices of spacing × 2^k (each where the size is between it and twice it),
    Delaunay, the flat cells and those outside dropped; the cells must cover the area."""
    from matplotlib.path import Path
    from scipy.spatial import Delaunay, cKDTree

    skfem, _, _ = _skfem()
    loops = [np.asarray(p, float) for p in (polygon, *holes)]
    for loop in loops:
        if loop.ndim != 2 or loop.shape[1] != 2 or len(loop) < 3:
            raise GearpipeError(f"polygon: expected (n ≥ 3, 2) vertices, got shape {loop.shape}")
    if not spacing > 0:
        raise GearpipeError(f"spacing: {spacing:g} m is not positive")

    def local(points):
        return np.full(len(points), spacing) if size is None else np.maximum(size(points), spacing)

    edges = []  # every vertex of the loops, and their edges resampled at the local size
    for loop in loops:
        ends = np.roll(loop, -1, axis=0)
        h = np.minimum(local(loop), local(ends))
        for a, b, hh in zip(loop, ends, h):
            n = max(1, int(np.ceil(np.linalg.norm(b - a) / hh)))
            edges.append(a + (np.arange(n) / n)[:, None] * (b - a))
    boundary = np.concatenate(edges)
    lo, hi = loops[0].min(axis=0), loops[0].max(axis=0)
    outer, inner = Path(loops[0]), [Path(h) for h in loops[1:]]

    def inside(points):
        ok = outer.contains_points(points)
        for path in inner:
            ok &= ~path.contains_points(points)
        return ok

    tree = cKDTree(boundary)
    interior, level = [], 0
    while True:
        h = spacing * 2**level
        dy = h * np.sqrt(3) / 2
        ys = np.arange(lo[1], hi[1] + dy, dy)
        rows = []
        for k, y in enumerate(ys):
            xs = np.arange(lo[0] + (k % 2) * h / 2, hi[0] + h, h)
            rows.append(np.column_stack([xs, np.full_like(xs, y)]))
        lattice = np.concatenate(rows)
        target = local(lattice)
        mine = (target >= h) & ((target < 2 * h) | (level >= 12))
        lattice = lattice[mine]
        if len(lattice):
            near, _ = tree.query(lattice)
            interior.append(lattice[inside(lattice) & (near > 0.5 * local(lattice))])  # no slivers at the edges
        if not (local(boundary).max() >= 2 * h) or level >= 12:
            break
        level += 1
    points = np.concatenate([boundary, *interior])
    cells = Delaunay(points).simplices
    corner = points[cells]
    a, b = corner[:, 1] - corner[:, 0], corner[:, 2] - corner[:, 0]
    areas = 0.5 * np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
    # Inside, and not flat (three collinear boundary points of a straight edge).
    keep = inside(corner.mean(axis=1)) & (areas > 1e-9 * spacing**2)
    cells, area = cells[keep], areas[keep].sum()
    # A cell across the boundary or a hole at it shows in the area.
    shape = _shoelace(loops[0]) - sum(_shoelace(h) for h in loops[1:])
    if not abs(area - shape) < 1e-6 * shape:
        raise GearpipeError(
            f"spacing: {spacing:g} m is too coarse for the polygon's narrowest parts (the cells cover "
            f"{area / shape:.6f} of its area)"
        )
    return skfem.MeshTri(points.T.copy(), cells.T.copy())


@dataclass(frozen=True)
class Support:
    """Displacement components held at zero on the boundary where ``where(x) `` (x: (2, n)
    coordinates) is true: ``components`` a subset of ("x", "y")."""

    where: Callable
    components: tuple[str, ...] = ("x", "y")


@dataclass(frozen=True)
class Traction:
    """A surface load [Pa, N per m² of boundary per m of depth]: ``value(x)`` (2, ...) at boundary
    points x (2, ...), on the boundary facets whose midpoints satisfy ``where``."""

    where: Callable
    value: Callable


@dataclass(frozen=True)
class PlaneStrainSolution:
    """Displacements of a plane-strain problem (:func:`plane_strain`).

    Attributes
    ----------
    mesh, basis
        The scikit-fem mesh and its vector P2 basis.
    dofs : ndarray
        The displacement degrees of freedom [m].
    """

    mesh: object = field(repr=False)
    basis: object = field(repr=False)
    dofs: np.ndarray = field(repr=False)
    resultant: np.ndarray = field(default_factory=lambda: np.zeros(2))
    work: float = 0.0  # the load's work through the displacement, f·u [J per m of depth]

    def displacement(self, points) -> np.ndarray:
        """Displacements (n, 2) [m] at ``points`` (n, 2) inside the mesh."""
        pts = np.asarray(points, float).reshape(-1, 2)
        values = self.basis.probes(pts.T) @ self.dofs
        return values.reshape(2, -1).T

    @property
    def nodes(self) -> int:
        return self.mesh.p.shape[1]


class PlaneStrainBody:
    """A body in plane strain on ``mesh`` (quadratic triangles), held by its ``supports``
    (:class:`Support`): assembled and factorised once, solved for any number of load cases."""

    def __init__(self, mesh, material: Material, supports):
        from scipy.sparse.linalg import splu

        skfem, lame_parameters, linear_elasticity = _skfem()
        self.mesh = mesh
        self.element = skfem.ElementVector(skfem.ElementTriP2())
        self.basis = skfem.Basis(mesh, self.element)
        lam, mu = lame_parameters(material.youngs_modulus, material.poisson_ratio)  # 2-D: plane strain
        stiffness = skfem.asm(linear_elasticity(lam, mu), self.basis)
        fixed = []
        for s in supports:
            dofs = self.basis.get_dofs(s.where)
            for c in s.components:
                fixed.append(dofs.all({"x": "u^1", "y": "u^2"}[c]))
        fixed = np.unique(np.concatenate(fixed)) if fixed else np.zeros(0, int)
        if not len(fixed):
            raise GearpipeError("supports: none hold the body (its rigid motions would be free)")
        self.free = np.setdiff1d(np.arange(stiffness.shape[0]), fixed)
        self._lu = splu(stiffness[self.free][:, self.free].tocsc())

    def solve(self, tractions) -> PlaneStrainSolution:
        """The displacements under ``tractions`` (:class:`Traction`)."""
        skfem, _, _ = _skfem()
        load = np.zeros(self.basis.N)
        resultant = np.zeros(2)
        for t in tractions:
            facets = self.mesh.facets_satisfying(t.where, boundaries_only=True)
            if not len(facets):
                raise GearpipeError("traction: no boundary facet where it is applied")
            facet_basis = skfem.FacetBasis(self.mesh, self.element, facets=facets)

            @skfem.LinearForm
            def form(v, w, value=t.value):
                q = value(w.x)
                return q[0] * v[0] + q[1] * v[1]

            load += skfem.asm(form, facet_basis)
            # The force the quadrature applied: a pressure narrower than a few facets is not
            # integrated exactly, and a compliance is per unit of the force applied.
            for c in (0, 1):
                resultant[c] += skfem.asm(skfem.Functional(lambda w, c=c, value=t.value: value(w.x)[c]), facet_basis)
        dofs = np.zeros(self.basis.N)
        dofs[self.free] = self._lu.solve(load[self.free])
        return PlaneStrainSolution(self.mesh, self.basis, dofs, resultant, float(load @ dofs))


def plane_strain(mesh, material: Material, supports, tractions) -> PlaneStrainSolution:
    """Linear elasticity in plane strain on ``mesh`` (quadratic triangles): the ``supports``
    (:class:`Support`) held, the ``tractions`` (:class:`Traction`) applied."""
    return PlaneStrainBody(mesh, material, supports).solve(tractions)


# ---- the tooth of an involute gear on its body ------------------------------------------------
def _xy(r, theta) -> np.ndarray:
    """Points at radii ``r`` and angles ``theta`` from the +y axis towards +x (the frame of the
    teeth here: the loaded tooth on the +y axis)."""
    r, theta = np.broadcast_arrays(np.asarray(r, float), np.asarray(theta, float))
    return np.column_stack([r * np.sin(theta), r * np.cos(theta)])


#: The analytical model's default material (compliance.Material()).
STEEL = Material()
#: Teeth on the finite-element body (the loaded one in the middle).
SEGMENT_TEETH = 5
#: Half-width of the Hertzian pressure the finite-element tooth is loaded with [normal modules]
#: (0.25 mm at 4 mm): the displacement is read at the tooth's centreline, far enough from the
#: contact for its width not to matter (the local flattening is the analytical Hertzian term's,
#: docs/tca.md §2).
LOAD_HALF_WIDTH = 0.0625
#: Cell size at the teeth of the compliance curve's body [normal modules] (0.4 mm at 4 mm; the
#: compliance changes by under 0.5 % from 0.15 to 0.075 modules, tests/test_tca_fe.py).
CURVE_SPACING = 0.1
#: Load points of the compliance curve, Chebyshev–Lobatto from the form circle to the tip.
CURVE_POINTS = 9
#: Raised whenever the finite-element model changes what it computes: old cache files are then
#: not read.
CURVE_VERSION = 2


def gear_body(geom, member: int, spacing: float, teeth: int = SEGMENT_TEETH, bore_radius: float | None = None):
    """The mesh of a member's whole body, a ring from the bore to the root circle, carrying
    ``teeth`` rack-generated teeth (:func:`~gearpipe.tca.geometry.half_tooth`) about the +y
    axis (the loaded one on it; the rest of the rim is its root circle: teeth far from the load
    bear on it as little as the body does). Cells ``spacing`` [m] across at the teeth, growing
    to a tenth of the rim's depth away from them. The bore (default 0.4 × the reference radius,
    as the analytical model's) is a hole; returns (mesh, bore radius)."""
    from .geometry import tooth_outline

    z = geom.teeth[member]
    tooth_r, tooth_theta = tooth_outline(geom, member)
    k = np.arange(teeth) - teeth // 2
    rr = np.concatenate([tooth_r[:-1]] * teeth + [tooth_r[-1:]])
    tt = np.concatenate(
        [tooth_theta[:-1] + 2 * math.pi * i / z for i in k] + [tooth_theta[-1:] + 2 * math.pi * k[-1] / z]
    )
    r_root = geom.root_radii[member]
    bore = 0.4 * geom.reference_radii[member] if bore_radius is None else bore_radius
    if not 0 < bore < r_root:
        raise GearpipeError(f"bore_radius: {bore:g} m is not between 0 and the root radius {r_root:g} m")
    coarse = max(spacing, 0.1 * (r_root - bore))
    centre = np.array([0.0, geom.reference_radii[member]])

    def size(points):
        return spacing + 0.25 * np.maximum(np.linalg.norm(points - centre, axis=1) - 2 * geom.normal_module, 0.0)

    def arc(radius, start, stop):
        n = max(8, int(np.ceil(abs(stop - start) * radius / min(coarse, 4 * spacing))))
        return _xy(radius, np.linspace(start, stop, n + 1)[1:-1])

    teeth_xy = _xy(rr, tt)
    rim = arc(r_root, tt[-1], tt[0] + 2 * math.pi)  # the rest of the root circle
    outer = np.concatenate([teeth_xy, rim])[::-1]  # counter-clockwise
    hole = arc(bore, 0.0, 2 * math.pi)
    mesh = triangulate(outer, spacing, holes=[hole], size=lambda p: np.minimum(size(p), coarse))
    return mesh, bore


def tooth_on_rigid_base(geom, member: int, spacing: float):
    """The mesh of one rack-generated tooth above the root circle, the root circle its base:
    the tooth alone, built in where the analytical cantilever is (the foundation left out)."""
    from .geometry import tooth_outline

    r, theta = tooth_outline(geom, member)
    r_root = geom.root_radii[member]
    above = r > r_root * (1 + 1e-12)  # from one fillet's start over the tip to the other's
    r, theta = r[above], theta[above]
    base = np.linspace(theta[-1], theta[0], max(4, int(np.ceil((theta[-1] - theta[0]) * r_root / spacing))) + 1)
    outline = np.concatenate([_xy(r, theta), _xy(r_root, base[1:-1])])[::-1]
    return triangulate(outline, spacing), r_root


@dataclass(frozen=True)
class ToothCompliance:
    """Finite-element compliance of one tooth per unit face width (:func:`fe_tooth_compliance`).

    Attributes
    ----------
    roll : ndarray
        Roll lengths [m] of the load points from the member's base-circle tangency.
    compliance : ndarray
        [m²/N]: the displacement along the line of action of the point where the line of the
        load meets the tooth's centreline, per unit line load.
    nodes : int
        Nodes of the mesh.
    """

    roll: np.ndarray
    compliance: np.ndarray
    nodes: int

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame({"roll": self.roll, "compliance": self.compliance})


def fe_tooth_compliance(
    geom,
    member: int,
    roll,
    spacing: float,
    material: Material = STEEL,
    bore_radius: float | None = None,
    teeth: int = SEGMENT_TEETH,
    base: str = "body",
    load_half_width: float | None = None,
    reading: str = "centreline",
) -> ToothCompliance:
    """The compliance of a member's tooth on its body, by finite elements in plane strain: the
    body of :func:`gear_body` meshed at ``spacing`` [m] at the teeth, the bore held, a Hertzian
    pressure of half-width ``load_half_width`` [m] (default :data:`LOAD_HALF_WIDTH` modules)
    along the line of action at each load point
    (roll length ``roll`` [m] from the base-circle tangency) on the middle tooth's flank, the
    displacement read where the line of the load meets the tooth's centreline (the analytical
    model's tooth terms; its flattening term takes the surface to that depth). ``base="rigid"``:
    the tooth alone, built in at its root circle (:func:`tooth_on_rigid_base`), which leaves the
    foundation out: the analytical cantilever's terms without the foundation's.
    ``reading="surface"``: the work-conjugate displacement of the load itself (its work per
    unit force squared), which adds the local flattening under the pressure."""
    roll = np.atleast_1d(np.asarray(roll, float))
    if reading not in ("centreline", "surface"):
        raise GearpipeError(f"reading: {reading!r}, expected 'centreline' or 'surface'")
    if base == "body":
        mesh, held = gear_body(geom, member, spacing, teeth, bore_radius)
    elif base == "rigid":
        mesh, held = tooth_on_rigid_base(geom, member, spacing)
    else:
        raise GearpipeError(f"base: {base!r}, expected 'body' or 'rigid'")
    # The bore's (or base's) polygon lies inside its circle; hold every node on it.
    body = PlaneStrainBody(mesh, material, [Support(lambda x: np.hypot(x[0], x[1]) < held * (1 + 1e-6))])
    out = []
    for s in roll:
        rho = math.hypot(geom.base_radii[member], s)
        if not rho < geom.tip_radii[member]:
            raise GearpipeError(f"roll: {s:g} m puts the load at radius {rho:g} m, beyond the tip")
        psi = float(geom.half_thickness_angle(rho, member))
        p = np.array([rho * math.sin(psi), rho * math.cos(psi)])  # on the middle tooth's +x flank
        # Into the tooth along the flank's normal: square to the involute's tangent there.
        step = 1e-7
        psi_out = float(geom.half_thickness_angle(rho + step, member))
        tangent = np.array([(rho + step) * math.sin(psi_out), (rho + step) * math.cos(psi_out)]) - p
        inward = np.array([-tangent[1], tangent[0]]) / np.linalg.norm(tangent)
        if inward[0] > 0:
            inward = -inward
        b = LOAD_HALF_WIDTH * geom.normal_module if load_half_width is None else load_half_width

        def near(x, p=p):
            return np.hypot(x[0] - p[0], x[1] - p[1]) < b

        def pressure(x, p=p, inward=inward):
            d = np.hypot(x[0] - p[0], x[1] - p[1])
            value = 2 / (math.pi * b) * hertz_profile(d, b)  # unit line load
            return np.stack([value * inward[0], value * inward[1]])

        solution = body.solve([Traction(near, pressure)])
        force = solution.resultant @ inward
        if reading == "surface":
            out.append(solution.work / force**2)
        else:
            centre = p - p[0] / inward[0] * inward
            out.append(solution.displacement(centre[None, :])[0] @ inward / force)
    return ToothCompliance(roll, np.array(out), mesh.p.shape[1])


# ---- the compliance curve of a tooth form, computed once ----------------------------------------
@dataclass(frozen=True)
class ComplianceCurve:
    """The finite-element compliance of one tooth form on its body along its profile
    (:func:`fe_compliance_curve`): c(roll) [m²/N] per unit face width, a cubic spline through
    the load points, continued along its end tangents beyond them (the last point is
    0.075 modules below the tip, where the compliance still rises steeply).

    Attributes
    ----------
    roll, compliance : ndarray
        The load points' roll lengths [m] and their compliances [m²/N].
    """

    roll: np.ndarray
    compliance: np.ndarray

    def __call__(self, roll) -> np.ndarray:
        from scipy.interpolate import CubicSpline

        spline = CubicSpline(self.roll, self.compliance)
        roll = np.asarray(roll, float)
        inside = spline(np.clip(roll, self.roll[0], self.roll[-1]))
        slope = spline.derivative()
        below, above = roll < self.roll[0], roll > self.roll[-1]
        return (
            inside
            + below * slope(self.roll[0]) * (roll - self.roll[0])
            + above * slope(self.roll[-1]) * (roll - self.roll[-1])
        )

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame({"roll": self.roll, "compliance": self.compliance})


def curve_rolls(geom, member: int) -> np.ndarray:
    """The load points of :func:`fe_compliance_curve` [m]: :data:`CURVE_POINTS` Chebyshev–Lobatto
    points from 0.05 modules above the form circle (or base circle) to 0.075 modules below the
    tip, where a pressure of :data:`LOAD_HALF_WIDTH` stays on the involute."""
    rb, m = geom.base_radii[member], geom.normal_module
    lo = float(geom.roll_length(math.hypot(rb, max(geom.form_roll_length(member), 0.0)) + 0.05 * m, member))
    hi = float(geom.roll_length(geom.tip_radii[member] - 0.075 * m, member))
    return lo + (hi - lo) * (1 - np.cos(np.linspace(0.0, math.pi, CURVE_POINTS))) / 2


def _curve_key(geom, member: int, material: Material, bore_radius: float) -> dict:
    """What the tooth form's curve depends on (one member of a spur geometry)."""
    return {
        "version": CURVE_VERSION,
        "teeth": float(geom.teeth[member]),
        "normal_module": geom.normal_module,
        "pressure_angle": geom.normal_pressure_angle,
        "shift": geom.shifts[member],
        "thickness_modification": geom.thickness_modifications[member],
        "addendum_factor": geom.addendum_factor,
        "dedendum_factor": geom.dedendum_factor,
        "tip_radius": geom.tip_radii[member],
        "youngs_modulus": material.youngs_modulus,
        "poisson_ratio": material.poisson_ratio,
        "bore_radius": float(bore_radius),
        "spacing": CURVE_SPACING,
        "points": CURVE_POINTS,
        "segment_teeth": SEGMENT_TEETH,
        "load_half_width": LOAD_HALF_WIDTH,
    }


def cache_directory():
    """Where finite-element compliance curves are kept between runs: ``$GEARPIPE_CACHE/fe``, by
    default ``~/.cache/gearpipe/fe`` (``$XDG_CACHE_HOME`` if set)."""
    import os
    from pathlib import Path

    root = os.environ.get("GEARPIPE_CACHE")
    if root is None:
        root = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "gearpipe"
    return Path(root) / "fe"


_CURVES: dict[str, ComplianceCurve] = {}


def fe_compliance_curve(geom, member: int, material: Material = STEEL, bore_radius: float | None = None):
    """The finite-element compliance of a member's tooth form along its profile, computed once.

    :func:`fe_tooth_compliance` of the tooth on its body (cells :data:`CURVE_SPACING` modules at
    the teeth) at :func:`curve_rolls`, one factorisation for all of them, as a
    :class:`ComplianceCurve`. A spur (or normal-section) ``geom``: helical teeth go through
    :func:`~gearpipe.tca.compliance.normal_section`. The curve is kept in memory and in
    :func:`cache_directory` under a hash of what it depends on (tooth form, material, bore,
    the model's settings and :data:`CURVE_VERSION`), so each tooth form is paid for once, not
    per load case or per process.
    """
    import hashlib
    import json
    import os
    import tempfile

    if geom.helix_angle != 0.0:
        raise GearpipeError(
            "fe_compliance_curve: expected a spur (normal-section) geometry; see compliance.normal_section"
        )
    bore = 0.4 * geom.reference_radii[member] if bore_radius is None else bore_radius
    key = _curve_key(geom, member, material, bore)
    digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:24]
    if digest in _CURVES:
        return _CURVES[digest]
    path = cache_directory() / f"{digest}.json"
    curve = None
    try:
        stored = json.loads(path.read_text())
        if stored.get("key") == key:
            curve = ComplianceCurve(np.array(stored["roll"]), np.array(stored["compliance"]))
    except (OSError, ValueError, KeyError, TypeError):
        curve = None
    if curve is None:
        rolls = curve_rolls(geom, member)
        result = fe_tooth_compliance(geom, member, rolls, CURVE_SPACING * geom.normal_module, material, bore)
        curve = ComplianceCurve(rolls, result.compliance)
        try:  # a cache that cannot be written costs time, never a result
            path.parent.mkdir(parents=True, exist_ok=True)
            text = json.dumps({"key": key, "roll": rolls.tolist(), "compliance": result.compliance.tolist()})
            with tempfile.NamedTemporaryFile("w", dir=path.parent, suffix=".tmp", delete=False) as partial:
                partial.write(text)
            try:
                os.replace(partial.name, path)
            finally:
                if os.path.exists(partial.name):
                    os.unlink(partial.name)
        except OSError:
            pass
    _CURVES[digest] = curve
    return curve


# ---- 3-D: a helical tooth and the influence of a load across its face -------------------------
def _helix_turn(geom, member: int, z):
    """The angle [rad] the member's transverse section at axial position ``z`` is turned by
    about the axis: z tan β / r, the helix at the reference circle."""
    return np.asarray(z, float) * math.tan(geom.beta) / geom.reference_radii[member]


def _turned(x, y, angle):
    """Points (x, y) turned by ``angle`` about the axis (counter-clockwise)."""
    return np.cos(angle) * x - np.sin(angle) * y, np.sin(angle) * x + np.cos(angle) * y


def extruded_tooth(geom, member: int, spacing: float, layers: int, face_width: float | None = None):
    """A tetrahedral mesh (``skfem.MeshTet``) of one tooth above its root circle, helical as the
    member's: the transverse section of :func:`tooth_on_rigid_base` (cells ``spacing`` [m])
    swept over the face z ∈ [0, b] in ``layers`` layers, the section at z turned by
    φ(z) = z tan β / r about the axis (the helix at the reference circle; a transverse section
    of an involute helicoid is the involute turned so). Each prism of the sweep is cut into three
    tetrahedra by a rule on its vertex numbers alone (the diagonal of each side face from the
    lower-numbered bottom vertex to the higher-numbered top one), so neighbours share faces.
    Returns (mesh, root radius)."""
    skfem, _, _ = _skfem()
    flat, r_root = tooth_on_rigid_base(geom, member, spacing)
    b = geom.face_width if face_width is None else face_width
    if not (isinstance(layers, int) and layers >= 1):
        raise GearpipeError(f"layers: {layers!r}, expected a whole number ≥ 1")
    z = np.linspace(0.0, b, layers + 1)
    phi = _helix_turn(geom, member, z)
    xy = flat.p
    n = xy.shape[1]
    turned = [_turned(xy[0], xy[1], f) for f in phi]
    points = np.concatenate([np.vstack([x, y, np.full(n, zz)]) for (x, y), zz in zip(turned, z)], axis=1)
    tri = np.sort(flat.t, axis=0)  # a < b < c by number
    a, bb, c = tri
    tets = []
    for k in range(layers):
        lo, hi = k * n, (k + 1) * n
        tets += [
            np.vstack([a + lo, bb + lo, c + lo, c + hi]),
            np.vstack([a + lo, bb + lo, bb + hi, c + hi]),
            np.vstack([a + lo, a + hi, bb + hi, c + hi]),
        ]
    return skfem.MeshTet(points, positively_oriented(points, np.concatenate(tets, axis=1))), r_root


def positively_oriented(points: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """Tetrahedra ``cells`` (4, n) of ``points`` (3, m), two vertices swapped where needed so
    that every one has a positive volume (scikit-fem's mappings expect it)."""
    cells = cells.copy()
    p0, p1, p2, p3 = (points[:, cells[i]] for i in range(4))
    volume = np.einsum("ij,ij->j", np.cross((p1 - p0).T, (p2 - p0).T).T, p3 - p0)
    cells[[1, 2]] = np.where(volume < 0, cells[[2, 1]], cells[[1, 2]])
    return cells


def hertz_profile(distance, half_width):
    """The shape √(1 − (d/b)²) of a Hertzian line-contact pressure at ``distance`` d from its
    middle, half-width b; zero beyond it (any scale: the loads are normalised to a unit force)."""
    return np.sqrt(np.clip(1 - (np.asarray(distance) / half_width) ** 2, 0.0, None))


@dataclass(frozen=True)
class FaceInfluence:
    """Influence coefficients of a tooth's face (:func:`fe_face_influence`).

    Attributes
    ----------
    z : ndarray
        Axial positions [m] of the patches along the contact line.
    roll : ndarray
        Their roll lengths [m] in the transverse section (from the base-circle tangency).
    slices : ndarray
        Their places among the equal lengths the face was cut into (patches off the flank are
        left out).
    patch_width : float
        The length of face of each patch [m].
    influence : ndarray
        (patches, patches) [m/N]: the work-conjugate deflection of patch i (row) per unit
        normal force on patch j (column); symmetric (Maxwell–Betti) to rounding.
    nodes : int
    """

    z: np.ndarray
    roll: np.ndarray
    slices: np.ndarray
    patch_width: float
    influence: np.ndarray
    nodes: int


def _helicoid(geom, member: int, z, roll):
    """Points (3, ...) of the member's +x flank: the involute at roll lengths ``roll`` of the
    transverse sections at axial positions ``z`` (arrays of one shape), turned as in
    :func:`extruded_tooth`."""
    z, roll = np.broadcast_arrays(np.asarray(z, float), np.asarray(roll, float))
    rho = np.hypot(geom.base_radii[member], roll)
    psi = geom.half_thickness_angle(rho, member)
    x, y = _turned(rho * np.sin(psi), rho * np.cos(psi), _helix_turn(geom, member, z))
    return np.stack([x, y, z])


def fe_face_influence(
    geom,
    member: int,
    roll: float,
    patches: int,
    spacing: float,
    layers: int,
    face_width: float | None = None,
    material: Material = STEEL,
    load_half_width: float | None = None,
) -> FaceInfluence:
    """Influence coefficients across the face of one helical tooth built in at its root circle,
    by quadratic tetrahedra (:func:`extruded_tooth`).

    The contact line through roll length ``roll`` at mid-face runs across the flank with the
    transverse roll length s(z) = s_mid − (z − b/2) tan β_b (a straight line of the plane of
    action; tests/test_tca_fe.py checks it is one). It
    is cut into ``patches`` equal lengths of face; each on the flank (within the range of
    :func:`curve_rolls`) carries in turn a unit normal force, a Hertzian pressure of half-width
    ``load_half_width`` [m] (default :data:`LOAD_HALF_WIDTH` modules) across the line; the cells
    should resolve it, since the reading includes the flattening under it. The reading is work-conjugate: influence
    F_ij is the work of patch i's unit load through the displacement under patch j's, so F is
    symmetric (Maxwell–Betti) and positive definite, and includes the local flattening under
    each pressure, as :func:`fe_tooth_compliance` with ``reading="surface"`` does in 2-D.
    """
    b = geom.face_width if face_width is None else face_width
    mesh, r_root = extruded_tooth(geom, member, spacing, layers, b)

    # The contact line is straight in the plane of action: turning the section at z by
    # +z tan β / r (extruded_tooth) moves the flank's intersection with it by −z tan β_b.
    slope = -math.tan(geom.base_helix_angle)
    edges = np.linspace(0.0, b, patches + 1)
    centres = (edges[:-1] + edges[1:]) / 2
    rolls = roll + (centres - b / 2) * slope
    # Where the line leaves the flank (beyond the tip or below the form circle) the face carries
    # nothing: those patches stay unloaded, the tooth is still there.
    span = curve_rolls(geom, member)
    on_flank = np.flatnonzero((rolls >= span[0]) & (rolls <= span[-1]))
    patch_width = b / patches
    if not len(on_flank):
        raise GearpipeError(f"roll: {roll:g} m puts the whole contact line off the flank")
    edges = np.stack([edges[on_flank], edges[on_flank + 1]])
    centres, rolls, slices = centres[on_flank], rolls[on_flank], on_flank
    patches = len(on_flank)

    def line_point(z):
        return _helicoid(geom, member, z, roll + (np.asarray(z) - b / 2) * slope)

    def normal(z):  # into the tooth, square to the flank
        step = 1e-6 * geom.normal_module
        s = roll + (z - b / 2) * slope
        du = _helicoid(geom, member, z, s + step) - _helicoid(geom, member, z, s - step)
        dz = _helicoid(geom, member, z + step, s) - _helicoid(geom, member, z - step, s)
        n = np.cross(du, dz)
        n /= np.linalg.norm(n)
        middle = np.array([*_turned(0.0, geom.reference_radii[member], _helix_turn(geom, member, z)), 0.0])
        return n if n @ (middle - line_point(z)) > 0 else -n

    half = LOAD_HALF_WIDTH * geom.normal_module if load_half_width is None else load_half_width

    def distance(x):  # from the contact line, in the point's transverse section
        return np.linalg.norm(x - line_point(x[2]), axis=0)

    loads = []
    for j in range(patches):
        lo, hi = edges[0, j], edges[1, j]

        def near(x, lo=lo, hi=hi):
            return (x[2] >= lo - 1e-12) & (x[2] <= hi + 1e-12) & (distance(x) < half)

        def pressure(x, lo=lo, hi=hi):
            inside = (x[2] >= lo) & (x[2] <= hi)
            return hertz_profile(distance(x), half) * inside

        facets = mesh.facets_satisfying(near, boundaries_only=True)
        if not len(facets):
            raise GearpipeError(f"spacing: {spacing:g} m is too coarse for a load {half:g} m wide on the flank")
        loads.append(PatchLoad(facets, pressure, normal(centres[j])))
    held = mesh.facets_satisfying(lambda x: np.hypot(x[0], x[1]) < r_root * (1 + 1e-6), boundaries_only=True)
    influence = patch_influence(mesh, held, loads, material)
    return FaceInfluence(centres, rolls, slices, patch_width, influence, mesh.p.shape[1])


@dataclass(frozen=True)
class PatchLoad:
    """A unit normal force on a patch of a 3-D body's surface (:func:`patch_influence`):
    ``pressure(x)`` (any scale; x (3, ...) points) over the boundary ``facets``, along the unit
    ``normal`` (into the body)."""

    facets: np.ndarray
    pressure: Callable
    normal: np.ndarray


def patch_influence(mesh, held_facets, loads, material: Material = STEEL) -> np.ndarray:
    """Influence matrix [m/N] of surface patches of a 3-D body, by quadratic tetrahedra
    (scikit-fem): the body ``mesh`` (``skfem.MeshTet``) held on ``held_facets``, each
    :class:`PatchLoad` of ``loads`` applied in turn as a unit force. Entry (i, j) is the work of
    load i through the displacement under load j: work-conjugate, so the matrix is symmetric
    (Maxwell–Betti) and positive definite, and includes the flattening under each pressure."""
    skfem, lame_parameters, linear_elasticity = _skfem()
    from scipy.sparse.linalg import splu

    element = skfem.ElementVector(skfem.ElementTetP2())
    basis = skfem.Basis(mesh, element)
    lam, mu = lame_parameters(material.youngs_modulus, material.poisson_ratio)
    stiffness = skfem.asm(linear_elasticity(lam, mu), basis)
    free = np.setdiff1d(np.arange(basis.N), basis.get_dofs(held_facets).all())
    lu = splu(stiffness[free][:, free].tocsc())
    vectors = np.zeros((basis.N, len(loads)))
    for j, load in enumerate(loads):
        fb = skfem.FacetBasis(mesh, element, facets=load.facets)
        n = load.normal

        @skfem.LinearForm
        def form(v, w, n=n, pressure=load.pressure):
            return pressure(w.x) * (n[0] * v[0] + n[1] * v[1] + n[2] * v[2])

        total = skfem.asm(skfem.Functional(lambda w, pressure=load.pressure: pressure(w.x)), fb)
        if not total > 0:
            raise GearpipeError(f"patch {j}: its pressure integrates to {total:g} over its facets; expected a load")
        vectors[:, j] = skfem.asm(form, fb) / total  # a unit normal force
    solution = np.zeros((basis.N, len(loads)))
    solution[free] = lu.solve(vectors[free])
    return vectors.T @ solution


def slice_model_influence(geom, member: int, face: FaceInfluence, weights, load_half_width: float, spacing=None):
    """The slice model's influence matrix [m/N] of the loaded patches of a
    :func:`fe_face_influence` result, for comparing the two: cos β_b [A⁻¹ + diag(c_s − c_c)]/Δy,
    with c_c and c_s the plane-strain FE tooth of the normal section on the same rigid base
    under the same pressure, read at the centreline (the tooth terms, coupled across the face by
    ``weights``, :func:`~gearpipe.tca.compliance.coupled_compliance`; the identity for
    independent slices) and at the surface (which adds the flattening under the pressure, not
    coupled). Cells ``spacing`` (default :data:`CURVE_SPACING` modules)."""
    from .compliance import ComplianceOptions, coupled_compliance, normal_section, shear_layer

    section, roll_n, _ = normal_section(geom, member, face.roll, ComplianceOptions())
    h = CURVE_SPACING * geom.normal_module if spacing is None else spacing
    centre, surface = (
        fe_tooth_compliance(
            section, member, roll_n, h, base="rigid", load_half_width=load_half_width, reading=reading
        ).compliance
        for reading in ("centreline", "surface")
    )
    weights = np.asarray(weights, float)
    local = np.diag(surface - centre)
    return (
        math.cos(geom.base_helix_angle)
        * (coupled_compliance(shear_layer(weights), face.slices, centre) + local)
        / face.patch_width
    )


def compliance_comparison(geom, member: int, points: int = 15, spacing: float | None = None):
    """The analytical tooth on its body and its terms beside the finite-element tooth, along the
    profile (docs/tca.md §2): a DataFrame of ``roll`` [m] (from the base-circle tangency),
    ``radius`` [m], ``fe_body`` and ``fe_rigid`` (the FE tooth on its body and on a rigid base),
    ``analytical``, ``beam`` and ``ring`` (the analytical total and its terms) [m²/N per unit
    face width] at ``points`` load points from the form circle to the tip (:func:`curve_rolls`'
    range; cells ``spacing``, default :data:`CURVE_SPACING` modules). A spur (normal-section)
    ``geom``."""
    import pandas as pd

    from .compliance import ComplianceOptions, foundation_compliance, tooth_compliance, tooth_section

    span = curve_rolls(geom, member)
    rolls = np.linspace(span[0], span[-1], points)
    h = CURVE_SPACING * geom.normal_module if spacing is None else spacing
    body = fe_tooth_compliance(geom, member, rolls, h).compliance
    rigid = fe_tooth_compliance(geom, member, rolls, h, base="rigid").compliance
    total = tooth_compliance(geom, member, rolls)
    ring = foundation_compliance(geom, member, tooth_section(geom, member, rolls), ComplianceOptions())
    return pd.DataFrame(
        {
            "roll": rolls,
            "radius": np.hypot(geom.base_radii[member], rolls),
            "fe_body": body,
            "fe_rigid": rigid,
            "analytical": total,
            "beam": total - ring,
            "ring": ring,
        }
    )
