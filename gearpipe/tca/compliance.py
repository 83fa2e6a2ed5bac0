"""Compliance of involute teeth from physics: bending, shear and axial compression of the tooth
as a cantilever on its real (rack-cut) section (potential-energy method), the body as an
elastic ring under the tooth's root forces, the coupling of slices across the face, and the
load-dependent Hertzian line-contact term.

Formulas and sources are in docs/tca.md §2.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import GearpipeError
from .checks import check_fields, check_positive
from .geometry import GearPairGeometry, rack_fillet

#: Timoshenko shear correction of a rectangular section (1.2 = 6/5).
SHEAR_FACTOR = 1.2
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(24)
#: Models of the tooth on its body (:attr:`ComplianceOptions.model`).
COMPLIANCE_MODELS = ("analytical", "fe")


@dataclass(frozen=True)
class Material:
    """Isotropic elastic material: Young's modulus E [Pa] and Poisson's ratio ν."""

    youngs_modulus: float = 206e9
    poisson_ratio: float = 0.3

    def __post_init__(self):
        check_fields(self)
        if not self.youngs_modulus > 0:
            raise GearpipeError(f"youngs_modulus: {self.youngs_modulus:g} Pa is not positive")
        if not 0 <= self.poisson_ratio < 0.5:
            raise GearpipeError(f"poisson_ratio: {self.poisson_ratio:g} is outside [0, 0.5)")

    @property
    def shear_modulus(self) -> float:
        return self.youngs_modulus / (2 * (1 + self.poisson_ratio))

    @property
    def plane_strain_modulus(self) -> float:
        return self.youngs_modulus / (1 - self.poisson_ratio**2)


@dataclass(frozen=True)
class ComplianceOptions:
    """Materials and body data of the two members.

    Attributes
    ----------
    pinion_material, gear_material : Material
    pinion_bore_radius, gear_bore_radius : float or None
        Inner radius of the gear body [m] (the rim of Sainsot's h_f = r_f / r_int); None for a
        solid body on a shaft of 0.4 × the reference radius.
    plane_strain : bool
        Bending and compression of a slice inside a wide face in plane strain (E/(1 − ν²));
        False for plane stress (E).
    coupling : bool
        Couple the slices across the face (False: independent slices).
    model : {"analytical", "fe"}
        The tooth on its body: the cantilever on the rack-cut section and the body as an elastic
        ring (``"analytical"``), or the plane-strain finite-element tooth on its body (``"fe"``,
        :func:`~gearpipe.tca.fe.fe_compliance_curve`, computed once per tooth form and cached;
        needs the ``fe`` extra; always plane strain, ``plane_strain`` does not apply).
        Config key ``compliance``.
    """

    pinion_material: Material = Material()
    gear_material: Material = Material()
    pinion_bore_radius: float | None = None
    gear_bore_radius: float | None = None
    plane_strain: bool = True
    coupling: bool = True
    model: str = "analytical"

    def __post_init__(self):
        check_fields(self)
        for name in ("pinion_material", "gear_material"):
            if not isinstance(getattr(self, name), Material):
                raise GearpipeError(f"{name}: expected a material (youngs_modulus, poisson_ratio)")
        check_positive(self, ("pinion_bore_radius", "gear_bore_radius"), "m")
        if self.model not in COMPLIANCE_MODELS:
            raise GearpipeError(
                f"compliance: {self.model!r} is not a compliance model; expected one of {', '.join(COMPLIANCE_MODELS)}"
            )

    def material(self, member: int) -> Material:
        return (self.pinion_material, self.gear_material)[member]

    def check_bores(self, geom: GearPairGeometry) -> None:
        """Raise naming the key if a bore radius is not inside the member's root circle."""
        for member in (0, 1):
            self.bore_radius(geom, member)

    def bore_radius(self, geom: GearPairGeometry, member: int) -> float:
        given = (self.pinion_bore_radius, self.gear_bore_radius)[member]
        rf = geom.root_radii[member]
        r_int = given if given is not None else 0.4 * geom.reference_radii[member]
        name = ("pinion", "gear")[member]
        if given is None and not r_int < rf:  # the default bore: what the user set is the dedendum
            raise GearpipeError(
                f"dedendum_factor: {geom.dedendum_factor:g} puts the {name} root circle at {rf:.4g} m, inside the "
                f"default {name} bore (0.4 × the reference radius, {r_int:.4g} m): the tooth would be deeper than "
                f"the rim; lower dedendum_factor (or {name}_shift), or give {name}_bore_radius"
            )
        if not 0 < r_int < rf:
            raise GearpipeError(
                f"{('pinion', 'gear')[member]}_bore_radius: {r_int:g} m is not between 0 and the root radius {rf:g} m"
            )
        return r_int


@dataclass(frozen=True)
class ToothSection:
    """Tooth of one member as a cantilever on its centreline (arrays over the load points)."""

    radius: np.ndarray  # contact radius ρ_c
    load_angle: np.ndarray  # α_F: between the force and the normal to the centreline
    height: np.ndarray  # y_F: load point along the centreline, from the gear centre
    half_thickness: np.ndarray  # h_F at the load point


def _involute_start(geom: GearPairGeometry, member: int) -> float:
    """Radius where the generated involute begins: the form circle (never inside the base circle)."""
    rb = geom.base_radii[member]
    return math.hypot(rb, max(geom.form_roll_length(member), 0.0))


def _involute(geom: GearPairGeometry, member: int, rho):
    """Half-thickness angle ψ(ρ) and dψ/dρ of the involute at radius ρ (on or above its start)."""
    rb = geom.base_radii[member]
    rho = np.asarray(rho, dtype=float)
    psi = geom.half_thickness_angle(rho, member)
    alpha = np.arccos(np.minimum(rb / rho, 1.0))
    dpsi = -(np.tan(alpha) ** 2) * rb / (rho**2 * np.sin(np.maximum(alpha, 1e-300)))
    return psi, dpsi


@dataclass(frozen=True)
class RootSection:
    """The rack-cut fillet of one member as the cantilever's section below the involute.

    Attributes
    ----------
    height, half_width : ndarray
        Chords of the tooth across its centreline: height y [m] from the gear centre (rising)
        and half-width h(y) [m], from the fillet's lowest point (where it leaves the root
        circle) to the start of the involute.
    base_angle : float
        Half the angle ψ_0 [rad] the tooth stands on at the root circle: from the centreline to
        where the fillet leaves the root circle.
    """

    height: np.ndarray
    half_width: np.ndarray
    base_angle: float


@functools.lru_cache(maxsize=256)
def root_section(geom: GearPairGeometry, member: int) -> RootSection:
    """The :class:`RootSection` of a member, from the trochoidal fillet the basic rack cuts
    (:func:`~gearpipe.tca.geometry.rack_fillet`)."""
    r, theta = rack_fillet(geom, member)
    psi = math.pi / geom.teeth[member] - theta
    y, h = r * np.cos(psi), r * np.sin(psi)
    order = np.argsort(y)
    return RootSection(y[order], h[order], float(psi[np.argmin(r)]))


def tooth_section(geom: GearPairGeometry, member: int, roll: np.ndarray) -> ToothSection:
    """Load point data for contact at roll length ``roll`` from the member's own tangency point."""
    rb = geom.base_radii[member]
    rho = np.hypot(rb, roll)
    psi, _ = _involute(geom, member, np.maximum(rho, _involute_start(geom, member)))
    alpha = np.arccos(rb / rho)
    return ToothSection(rho, alpha - psi, rho * np.cos(psi), rho * np.sin(psi))


def normal_section(geom: GearPairGeometry, member: int, roll, options: ComplianceOptions):
    """Where a transverse load point of a (helical) member lies on its normal section.

    The normal section is the virtual spur gear of :meth:`GearPairGeometry.normal_section`; a
    point at radius ρ maps to the same height above the reference circle, ρ_n = r_n + ρ − r,
    and the body keeps its rim (r_f − r_int). Returns (section geometry, roll lengths on it,
    options with its bore radii); a spur member is its own section.
    """
    roll = np.asarray(roll, dtype=float)
    section = geom.normal_section()
    if section is geom:
        return geom, roll, options
    rho = np.hypot(geom.base_radii[member], roll) - geom.reference_radii[member] + section.reference_radii[member]
    roll_n = np.sqrt(np.maximum(rho**2 - section.base_radii[member] ** 2, 0.0))
    bores = {
        f"{name}_bore_radius": section.root_radii[i] - (geom.root_radii[i] - options.bore_radius(geom, i))
        for i, name in enumerate(("pinion", "gear"))
    }
    return section, roll_n, dataclasses.replace(options, **bores)


def tooth_compliance(geom: GearPairGeometry, member: int, roll, options: ComplianceOptions = ComplianceOptions()):
    """Compliance per unit face width of one tooth on its body, for the transverse slices of
    the load distribution [m²/N].

    A line load q [N/m] at roll length ``roll`` (from this member's tangency point) deflects
    the tooth by q·c along the line of action. The tooth is taken in its normal section
    (:func:`normal_section`): a helical tooth bends as the virtual spur tooth of the normal
    section under the load normal to the flank, c_n; per unit face width of a transverse slice
    that is c = c_n / cos β_b (the slice carries cos β_b of the normal load and deflects cos β_b
    of the normal deflection, :func:`~gearpipe.tca.load_distribution.distribute_load`). c_n is
    the cantilever and foundation (:func:`section_compliance`) or the finite-element tooth
    (``options.model = "fe"``).

    Returns
    -------
    ndarray
        Compliance c(roll), same shape as ``roll``.
    """
    roll = np.asarray(roll, dtype=float)
    section, roll_n, section_options = normal_section(geom, member, roll, options)
    if options.model == "fe":
        from .fe import fe_compliance_curve

        curve = fe_compliance_curve(
            section, member, options.material(member), section_options.bore_radius(section, member)
        )
        c_n = curve(roll_n)
    else:
        c_n = section_compliance(section, member, roll_n, section_options)
    return c_n / math.cos(geom.base_helix_angle)


def contact_depth(geom: GearPairGeometry, member: int, roll):
    """Depth [m] from the flank to the tooth's middle at roll length ``roll``, in the normal
    section (:func:`normal_section`): down to where the tooth terms take the deflection, the
    depth the Hertzian flattening is integrated to."""
    section, roll_n, _ = normal_section(geom, member, roll, ComplianceOptions())
    return tooth_section(section, member, roll_n).half_thickness


def section_compliance(geom: GearPairGeometry, member: int, roll, options: ComplianceOptions = ComplianceOptions()):
    """Compliance per unit face width of a spur tooth on its body [m²/N], analytically.

    Bending + shear + axial compression of the tooth as a cantilever (potential-energy method,
    Yang & Lin 1987, Tian 2004) on its real section: the involute, then the trochoidal fillet
    the rack cuts (:func:`root_section`) down to where it leaves the root circle; plus the body
    under the tooth's root forces (:func:`foundation_compliance`), for a line load along the
    line of action at roll length ``roll``.
    """
    roll = np.asarray(roll, dtype=float)
    mat = options.material(member)
    e_beam = mat.plane_strain_modulus if options.plane_strain else mat.youngs_modulus
    load = tooth_section(geom, member, roll.ravel())
    cos_a, sin_a = np.cos(load.load_angle), np.sin(load.load_angle)
    root = root_section(geom, member)
    r_start = _involute_start(geom, member)
    psi_start, _ = _involute(geom, member, r_start)
    y_start = r_start * math.cos(float(psi_start))

    def energy(y, h, dy):
        moment = (load.height[:, None] - y) * cos_a[:, None] - load.half_thickness[:, None] * sin_a[:, None]
        area, inertia = 2 * h, (2 * h) ** 3 / 12
        return (
            moment**2 / (e_beam * inertia)
            + SHEAR_FACTOR * cos_a[:, None] ** 2 / (mat.shear_modulus * area)
            + sin_a[:, None] ** 2 / (e_beam * area)
        ) * dy

    # The fillet, in the height y (its chords are tabulated; the fillet is tangent to the root
    # circle, so the radius is a poor variable there), then the involute, in the radius.
    lo, hi = root.height[0], min(y_start, root.height[-1])
    y = (lo + hi) / 2 + (hi - lo) / 2 * _GAUSS_X
    h = np.interp(y, root.height, root.half_width)
    total = (hi - lo) / 2 * (energy(y[None, :], h[None, :], 1.0) @ _GAUSS_W)
    lo, hi = np.full_like(load.radius, r_start), np.maximum(load.radius, r_start)
    half = (hi - lo) / 2
    rho = (lo + hi)[:, None] / 2 + half[:, None] * _GAUSS_X[None, :]
    psi, dpsi = _involute(geom, member, rho)
    dy = np.cos(psi) - rho * np.sin(psi) * dpsi  # dy/dρ along the centreline
    total = total + half * (energy(rho * np.cos(psi), rho * np.sin(psi), dy) @ _GAUSS_W)
    total += foundation_compliance(geom, member, load, options)
    return total.reshape(roll.shape)


#: Harmonics of the ring solution solved by the radial finite elements; above it the ring is
#: a half-plane (the compliance of harmonic n falls as 1/n, tests/test_tca_compliance.py).
RING_MODES = 400
#: Harmonics summed, per radian of the base's half-angle ψ_0 (the loads' spectra reach n ≈ 1/ψ_0).
RING_HARMONICS_PER_RADIAN = 200.0


def foundation_compliance(geom: GearPairGeometry, member: int, load: ToothSection, options: ComplianceOptions):
    """Compliance per unit face width of the body under a tooth [m²/N]: the gear's body as an
    elastic ring from the bore (held) to the root circle, loaded by the tooth's root forces.

    The tooth stands on the root circle over ±ψ_0 (:func:`root_section`). A unit load at the
    load point gives at its base the compression N = sin α_F, the shear V = −cos α_F and the
    moment M = (y_F − r_f) cos α_F − h_F sin α_F; they reach the ring as beam stresses over the
    base (N and M linear, V parabolic). The work of those tractions through the ring's
    displacement is the foundation's compliance: (N, V, M) Q (N, V, M)ᵀ, with Q from
    :func:`ring_root_compliance` (an exact plane-strain solution of the ring, by harmonics).
    This replaces the Sainsot et al. (2004) fit, which is negative outside the tooth forms it
    was fitted on (many teeth); docs/tca.md §2 compares both with the finite-element body.
    """
    mat = options.material(member)
    q = ring_root_compliance(
        options.bore_radius(geom, member),
        geom.root_radii[member],
        root_section(geom, member).base_angle,
        mat.youngs_modulus,
        mat.poisson_ratio,
    )
    alpha = load.load_angle
    forces = np.stack(
        [
            np.sin(alpha),
            -np.cos(alpha),
            (load.height - geom.root_radii[member]) * np.cos(alpha) - load.half_thickness * np.sin(alpha),
        ]
    )
    return np.einsum("i...,ij,j...->...", forces, q, forces)


def _ring_modes(inner: float, outer: float, harmonics: int, youngs_modulus: float, poisson_ratio: float):
    """Outer-boundary compliance of an elastic ring, held at ``inner``, per harmonic.

    For n = 0 … ``harmonics``: the 2 × 2 matrix G_n taking the Fourier coefficients (T_r, T_θ)
    of a traction t_r = T_r cos nθ, t_θ = T_θ sin nθ on the outer circle to the displacement
    (U, W) there (u_r = U cos nθ, u_θ = W sin nθ); the same matrix serves the other family
    (sin, −cos). Plane strain; the radial dependence by quadratic finite elements graded
    geometrically towards the loaded circle (the harmonic n lives within outer/n of it).
    At n = 0, U is the radial (Lamé) mode and W the torsion.
    """
    lam = youngs_modulus * poisson_ratio / ((1 + poisson_ratio) * (1 - 2 * poisson_ratio))
    mu = youngs_modulus / (2 * (1 + poisson_ratio))
    d = np.array([[lam + 2 * mu, lam, 0.0], [lam, lam + 2 * mu, 0.0], [0.0, 0.0, mu]])
    elements, ratio = 48, 1.2
    sizes = ratio ** np.arange(elements)[::-1]
    edges = inner + (outer - inner) * np.concatenate([[0.0], np.cumsum(sizes)]) / sizes.sum()
    nodes = np.empty(2 * elements + 1)
    nodes[0::2], nodes[1::2] = edges, (edges[:-1] + edges[1:]) / 2
    n_nodes = len(nodes)
    gx, gw = np.polynomial.legendre.leggauss(4)
    # K(n) = K0 + n K1 + n² K2: the strains are B0 + n B1 of the nodal (U, W), interleaved
    # (U_i, W_i), so that K is banded (5 on each side of the diagonal).
    k = np.zeros((3, 2 * n_nodes, 2 * n_nodes))
    for e in range(elements):
        idx = np.array([2 * e, 2 * e + 1, 2 * e + 2])
        re = nodes[idx]
        dofs = np.concatenate([2 * idx, 2 * idx + 1])
        for xi, w in zip(gx, gw):
            shape = np.array([xi * (xi - 1) / 2, 1 - xi * xi, xi * (xi + 1) / 2])
            dshape = np.array([xi - 0.5, -2 * xi, xi + 0.5])
            jac = dshape @ re
            r = shape @ re
            dr = dshape / jac
            b0, b1 = np.zeros((3, 6)), np.zeros((3, 6))
            b0[0, :3] = dr  # ε_rr = U'
            b0[1, :3] = shape / r  # ε_θθ = (U + n W)/r
            b1[1, 3:] = shape / r
            b0[2, 3:] = dr - shape / r  # γ_rθ = −n U/r + W' − W/r
            b1[2, :3] = -shape / r
            weight = r * jac * w
            block = np.ix_(dofs, dofs)
            k[0][block] += b0.T @ d @ b0 * weight
            k[1][block] += (b0.T @ d @ b1 + b1.T @ d @ b0) * weight
            k[2][block] += b1.T @ d @ b1 * weight
    k = k[:, 2:, 2:]  # the inner node held
    n = np.arange(harmonics + 1, dtype=float)
    period = np.where(n == 0, 2 * math.pi, math.pi)  # ∫ cos² nθ dθ over the circle
    stiff = (k[0] + n[:, None, None] * k[1] + n[:, None, None] ** 2 * k[2]) * period[:, None, None]
    rhs = np.zeros((len(n), k.shape[1], 2))
    rhs[:, -2, 0] = rhs[:, -1, 1] = outer * period  # U and W of the outer node
    sol = _banded_spd_solve(stiff, rhs, 5)
    return sol[:, -2:, :]


def _banded_spd_solve(a: np.ndarray, b: np.ndarray, band: int) -> np.ndarray:
    """Solve a stack of symmetric positive definite systems a x = b whose matrices vanish more
    than ``band`` off the diagonal: Gaussian elimination without pivoting inside the band,
    vectorised over the stack. Elementwise arithmetic only, so the result does not depend on
    how many threads the BLAS library uses (a batched LAPACK solve did, in the last digit)."""
    a, b = a.copy(), b.copy()
    size = a.shape[1]
    for k in range(size - 1):
        stop = min(k + band + 1, size)
        factor = a[:, k + 1 : stop, k] / a[:, k, k][:, None]
        a[:, k + 1 : stop, k:stop] -= factor[:, :, None] * a[:, k, None, k:stop]
        b[:, k + 1 : stop] -= factor[:, :, None] * b[:, k, None, :]
    x = np.zeros_like(b)
    for i in range(size - 1, -1, -1):
        stop = min(i + band + 1, size)
        x[:, i] = (b[:, i] - np.einsum("nj,njc->nc", a[:, i, i + 1 : stop], x[:, i + 1 : stop])) / a[:, i, i][:, None]
    return x


@functools.lru_cache(maxsize=256)
def ring_root_compliance(inner: float, outer: float, base_angle: float, youngs_modulus: float, poisson_ratio: float):
    """The 3 × 3 compliance Q [m²/N per unit face width] of a ring (held at ``inner``) to the
    root forces (N, V, M) of a tooth standing on its outer circle over ±``base_angle``.

    The loads per unit force, on the arc s = r_f θ of width S = 2 r_f ψ_0: t_r = −N/S + 12 M s/S³
    (compression and the bending couple, as beam stresses) and t_θ = (3/2) V (1 − (θ/ψ_0)²)/S
    (shear). Their Fourier coefficients are closed-form; harmonic n of the ring is
    :func:`_ring_modes` up to :data:`RING_MODES` and the half-plane's G_n ∝ 1/n beyond, summed
    to :data:`RING_HARMONICS_PER_RADIAN`/ψ_0. Q_ij is the work of load i through the
    displacement of load j (symmetric positive definite: it is an elastic energy).
    """
    psi = base_angle
    width = 2 * outer * psi
    top = max(int(RING_HARMONICS_PER_RADIAN / psi), RING_MODES)
    modes = _ring_modes(inner, outer, min(RING_MODES, top), youngs_modulus, poisson_ratio)
    n = np.arange(top + 1, dtype=float)
    g = np.empty((top + 1, 2, 2))
    g[: len(modes)] = modes
    g[len(modes) :] = modes[-1] * (len(modes) - 1) / n[len(modes) :, None, None]
    nn = np.maximum(n, 1.0)
    np_ = nn * psi
    sin, cos = np.sin(np_), np.cos(np_)
    period = np.where(n == 0, 2 * math.pi, math.pi)
    # Fourier coefficients (1/period) ∫ t(θ) {cos, sin} nθ dθ of the three unit loads:
    uniform = np.where(n == 0, 2 * psi, 2 * sin / nn) / period  # ∫ cos nθ over ±ψ
    odd = np.where(n == 0, 0.0, 2 * (sin - np_ * cos) / nn**2) / period  # ∫ θ sin nθ
    bell = np.where(n == 0, 4 * psi / 3, 4 * (sin - np_ * cos) / (nn**3 * psi**2)) / period  # ∫ (1 − θ²/ψ²) cos nθ
    t_n = -uniform / width  # N: t_r, cos family
    t_m = 12 * outer * odd / width**3  # M: t_r, sin family
    t_v = 1.5 * bell / width  # V: t_θ, cos, i.e. −(−cos) of the second family
    weight = outer * period
    q = np.zeros((3, 3))
    q[0, 0] = np.sum(weight * t_n**2 * g[:, 0, 0])
    # Second family: (T_r, T_θ) = (M t_m, −V t_v) against (u_r, u_θ) = (U sin, −W cos).
    vec = np.stack([np.zeros_like(t_v), -t_v]), np.stack([t_m, np.zeros_like(t_m)])  # V, M
    for i, a in enumerate(vec):
        for j, b in enumerate(vec):
            q[1 + i, 1 + j] = np.sum(weight * np.einsum("kn,nkl,ln->n", a, g, b))
    return q


def flattening(line_load, half_width, depth, material: Material):
    """Approach δ [m] of the contact centre and a point at ``depth`` below it, in one body under a
    Hertzian line contact of ``line_load`` q [N/m] and half-width ``half_width`` a [m].

    The strain ε_z on the axis of symmetry, integrated from the surface to the depth d, in plane
    strain, with the exact subsurface stresses of the Hertz pressure (Johnson 1985, eq. 4.49:
    σ_z = −p0 a/√(a² + z²), σ_x = −p0 [(a² + 2z²)/√(a² + z²) − 2z]/a, p0 = 2q/(π a)):

        δ = 2q/(π E) · [(1 − ν²) asinh(t) − ν(1 + ν) t (√(1 + t²) − t)],   t = d/a.

    For d ≫ a it is the Weber–Banaschek form 2q(1 − ν²)/(π E) [ln(2d/a) − ν/(2(1 − ν))] (the
    second term tends to ν(1 + ν)/2); unlike that asymptote it is positive for every width: the
    bracket is 0 at t = 0 and strictly increasing (its derivative is (1 + ν)/√(1 + t²) ·
    [1 − 2ν + 2ν t (√(1 + t²) − t)] > 0), so δ/q falls with load and stays positive.
    """
    t = np.asarray(depth, dtype=float) / np.asarray(half_width, dtype=float)
    nu = material.poisson_ratio
    # t (√(1 + t²) − t) = t / (√(1 + t²) + t): no cancellation at large t.
    bracket = (1 - nu**2) * np.arcsinh(t) - nu * (1 + nu) * t / (np.sqrt(1 + t * t) + t)
    return 2 * np.asarray(line_load, dtype=float) / (math.pi * material.youngs_modulus) * bracket


def hertz_half_width(geom: GearPairGeometry, s, line_load, options: ComplianceOptions = ComplianceOptions()):
    """Hertz half-width b_H = √(4 q R / (π E*)) [m] of the line contact at roll length ``s``
    from T1 (Johnson 1985, §4.2), R from the involute radii of curvature in the normal section,
    ρ_i / cos β_b, and 1/E* = Σ (1 − ν_i²)/E_i."""
    s = np.asarray(s, dtype=float)
    cos_bb = math.cos(geom.base_helix_angle)
    rho = [s / cos_bb, (geom.line_of_action_length - s) / cos_bb]
    return line_contact_half_width(rho[0] * rho[1] / (rho[0] + rho[1]), line_load, options)


def line_contact_half_width(radius, line_load, options: ComplianceOptions = ComplianceOptions()):
    """b_H = √(4 q R / (π E*)) [m] of a line contact of relative radius of curvature R [m]
    across the line (1/R the sum of the two bodies' curvatures there)."""
    inv_e_star = sum((1 - options.material(i).poisson_ratio ** 2) / options.material(i).youngs_modulus for i in (0, 1))
    return np.sqrt(4 * np.asarray(line_load, dtype=float) * np.asarray(radius, dtype=float) * inv_e_star / math.pi)


def hertz_compliance(
    geom: GearPairGeometry, s, line_load, options: ComplianceOptions = ComplianceOptions(), depths=None
):
    """Secant Hertzian compliance δ_H/q of the line contact at roll length ``s`` from T1 [m²/N].

    Each body flattens down to its tooth centreline (depth h_i, the half tooth thickness at the
    contact in the normal section, :func:`contact_depth`) by :func:`flattening`, the exact
    half-space integral of the Hertz field, which is the Weber–Banaschek form
    δ_i = 2q(1 − ν_i²)/(π E_i) [ln(2 h_i / b_H) − ν_i / (2(1 − ν_i))] while b_H ≪ h_i, and
    stays positive where that form would not (b_H ≳ 1.6 h_i). It depends on
    the load through b_H (:func:`hertz_half_width`).

    Parameters
    ----------
    s : array_like
        Roll length from the pinion's tangency point T1 [m].
    line_load : array_like
        Load per unit length of contact line q [N/m] (> 0).
    depths : (array_like, array_like), optional
        :func:`contact_depth` of pinion and gear at ``s``, when the caller has them (they do
        not depend on the load: the load distribution's fixed-point iteration computes them once).
    """
    s = np.asarray(s, dtype=float)
    if depths is None:
        rolls = (s, geom.line_of_action_length - s)
        depths = [contact_depth(geom, i, rolls[i]) for i in (0, 1)]
    return flattening_compliance(hertz_half_width(geom, s, line_load, options), depths, options)


def flattening_compliance(half_width, depths, options: ComplianceOptions = ComplianceOptions()):
    """δ_H/q [m²/N] of both bodies flattened to the ``depths`` (one array per member) under a
    Hertzian line contact of ``half_width`` (:func:`flattening` per body)."""
    out = 0.0
    for i in (0, 1):
        out = out + flattening(1.0, half_width, depths[i], options.material(i))
    return np.broadcast_to(out, np.broadcast(np.asarray(half_width), *map(np.asarray, depths)).shape) * 1.0


def coupling_length(geom: GearPairGeometry, member: int) -> float:
    """Decay length λ of the face coupling [m]: the height of the operating pitch point above
    the root circle, the lever arm over which a concentrated load spreads to the root."""
    z1, z2 = geom.teeth
    r_w = geom.operating_centre_distance * geom.teeth[member] / (z1 + z2)
    return r_w - geom.root_radii[member]


def face_coupling(face_width: float, face_cells: int, length: float) -> np.ndarray:
    """Weights G[j, l] of the load on slice l in the deflection of slice j (rows sum to 1).

    The slices are springs coupled by a shear layer (a Pasternak foundation): deflection w(y)
    of a line load q(y) obeys w − λ² w'' = c q with free ends, w'(0) = w'(b) = 0, whose Green's
    function decays as exp(−|y − η|/λ)/(2λ) away from the ends (the exponential influence of
    Weber-type slice models). Over the slices it is G = (I + s L)⁻¹, L the free-ended chain's
    difference operator (2 on the diagonal, 1 at the ends, −1 to each neighbour) and
    s = 1 / (4 sinh²(Δy / 2λ)) (≈ λ²/Δy²), which makes neighbouring weights fall by exactly
    exp(−Δy/λ) away from the ends. G is symmetric and positive definite, a uniform load gives
    every slice exactly its own deflection c q, and G⁻¹ − I = s L links neighbours only, with
    positive weights, so the coupled compliance of varying slices
    (:func:`coupled_compliance`) stays positive definite however much the slices differ. (The
    continuous Green's function averaged over slice pairs, used before, links further slices
    with alternating signs; with slice compliances varying tenfold along a hypoid gear's
    contact line that made the coupled matrix indefinite, docs/tca.md §2.)
    """
    n = face_cells
    s = 1.0 / (4.0 * math.sinh(face_width / n / (2.0 * length)) ** 2)
    chain = np.diag(np.full(n, 2.0)) - np.eye(n, k=1) - np.eye(n, k=-1)
    chain[0, 0] = chain[-1, -1] = 1.0
    if n == 1:
        chain[0, 0] = 0.0
    return np.linalg.inv(np.eye(n) + s * chain)


def shear_layer(weights: np.ndarray) -> np.ndarray:
    """The links −P_jl (zero diagonal) of the shear layer between a face's slices, from the
    weights G of :func:`face_coupling`: for a uniform slice compliance G = (I + P)⁻¹, so
    P = G⁻¹ − I, per unit 1/c. Its rows sum to zero: it does not resist a uniform deflection.
    Computed once per member; :func:`coupled_compliance` weights the links by the springs."""
    links = -(np.linalg.inv(weights) - np.eye(weights.shape[0]))
    np.fill_diagonal(links, 0.0)
    return links


def coupled_compliance(links: np.ndarray, slices: np.ndarray, compliance: np.ndarray) -> np.ndarray:
    """Compliance matrix [m²/N · slice] among the loaded ``slices`` of one tooth whose slices
    have the compliances ``compliance`` (one per loaded slice), coupled across the face by the
    shear layer ``links`` (:func:`shear_layer` of the face's :func:`face_coupling`).

    The coupled face is a Pasternak foundation: springs 1/c_j under each slice and the shear
    layer between them. With c varying along the contact line (helical and bevel teeth), each
    link between slices j and l keeps its weight times the mean spring 1/c of its two ends, and
    the stiffness is A = diag(1/c) + that layer; the compliance is A⁻¹ on the loaded slices. A
    uniform c gives c·G; a uniform deflection needs loads c_j⁻¹ exactly, as with no coupling.
    Unloaded slices take the compliance of the nearest loaded one.
    """
    n = links.shape[0]
    slices = np.asarray(slices)
    order = np.argsort(slices, kind="stable")  # ties go to the lower slice, whatever the input order
    nearest = order[np.argmin(np.abs(slices[order][None, :] - np.arange(n)[:, None]), axis=1)]
    stiff = 1.0 / np.asarray(compliance, float)[nearest]
    layer = links * (stiff[:, None] + stiff[None, :]) / 2
    a = np.diag(stiff + layer.sum(axis=1)) - layer
    return np.linalg.inv(a)[np.ix_(slices, slices)]
