"""Tooth, foundation, Hertzian and face-coupling compliance of the LTCA."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from gearpipe.errors import GearpipeError
from gearpipe.tca.compliance import (
    ComplianceOptions,
    Material,
    face_coupling,
    flattening,
    foundation_compliance,
    hertz_compliance,
    hertz_half_width,
    tooth_compliance,
    tooth_section,
)
from gearpipe.tca.geometry import GearPairGeometry, rack_fillet

SPUR = GearPairGeometry(20, 40, 3e-3)


def _beam_compliance_by_quad(geom, member, roll, mat):
    """Independent route: Castigliano on the tooth built from the parametric involute
    P(t) = r_b (cos t + t sin t, sin t − t cos t), rotated onto the tooth centreline, from the
    form circle (roll t_F) up, and below it the chords of the rack-cut fillet (the points of
    ``geometry.rack_fillet``, tested on their own in test_tca_fe.py) down to the root circle;
    integrated with scipy's adaptive quad in t (resp. the height), in Cartesian coordinates."""
    rb = geom.base_radii[member]
    t_form = max(geom.form_roll_length(member), 0.0) / rb
    z, x = geom.teeth[member], geom.shifts[member]
    psi_b = (math.pi / 2 + 2 * x * math.tan(geom.alpha_n)) / z + math.tan(geom.alpha_t) - geom.alpha_t
    e, g = mat.plane_strain_modulus, mat.shear_modulus

    def point(t):  # centreline coordinates (half-thickness h, height y) of the involute at roll t
        px, py = rb * (math.cos(t) + t * math.sin(t)), rb * (math.sin(t) - t * math.cos(t))
        angle = psi_b - math.atan2(py, px)
        rho = math.hypot(px, py)
        return rho * math.sin(angle), rho * math.cos(angle)

    t_c = roll / rb
    h_c, y_c = point(t_c)
    alpha_f = math.atan(t_c) - math.atan2(h_c, y_c)  # pressure angle minus half-thickness angle
    ca, sa = math.cos(alpha_f), math.sin(alpha_f)

    def energy(h, y, dy):
        moment = (y_c - y) * ca - h_c * sa
        return (moment**2 / (e * (2 * h) ** 3 / 12) + 1.2 * ca**2 / (g * 2 * h) + sa**2 / (e * 2 * h)) * dy

    def on_involute(t):
        h, y = point(t)
        # d/dt of y = ρ cos(ψ_b − θ) with ρ = r_b √(1 + t²), θ = t − atan t
        rho, angle = math.hypot(h, y), math.atan2(h, y)
        dy = rb * t / math.sqrt(1 + t * t) * math.cos(angle) + rho * math.sin(angle) * t * t / (1 + t * t)
        return energy(h, y, dy)

    h_f, y_f = point(t_form)
    r_fillet, theta = rack_fillet(geom, member)
    psi = math.pi / z - theta
    y_fillet, h_fillet = r_fillet * np.cos(psi), r_fillet * np.sin(psi)
    order = np.argsort(y_fillet)

    def on_fillet(y):
        return energy(float(np.interp(y, y_fillet[order], h_fillet[order])), y, 1.0)

    return (
        quad(on_fillet, y_fillet.min(), y_f, epsabs=0, epsrel=1e-8, limit=400)[0]
        + quad(on_involute, t_form, t_c, epsabs=0, epsrel=1e-11)[0]
    )


@pytest.mark.parametrize("member", [0, 1])
@pytest.mark.parametrize("where", [0.05, 0.5, 0.95])
def test_tooth_compliance_equals_castigliano_by_quad(member, where):
    # Reference: an independent calculation (above) of the potential-energy integrals of
    # Yang & Lin (1987) / Tian (2004) on the rack-cut tooth; the ring foundation is added to both.
    s_a, s_e = SPUR.path_of_contact
    s = s_a + where * (s_e - s_a)
    roll = s if member == 0 else SPUR.line_of_action_length - s
    options = ComplianceOptions()
    beam = _beam_compliance_by_quad(SPUR, member, roll, options.material(member))
    foundation = foundation_compliance(SPUR, member, tooth_section(SPUR, member, np.array([roll])), options)[0]
    assert tooth_compliance(SPUR, member, roll, options) == pytest.approx(beam + foundation, rel=1e-6)


def test_tooth_compliance_scales_with_the_modulus_and_rises_towards_the_tip():
    # Reference: every term is linear in 1/E at fixed ν (the elastic energy of a linear body);
    # a load nearer the tip has the longer lever arm, so the pinion is softest at its tip (s_E).
    s_a, s_e = SPUR.path_of_contact
    s = np.linspace(s_a, s_e, 9)
    soft = ComplianceOptions(pinion_material=Material(103e9, 0.3))
    np.testing.assert_allclose(tooth_compliance(SPUR, 0, s, soft), 2 * tooth_compliance(SPUR, 0, s), rtol=1e-12)
    assert np.all(np.diff(tooth_compliance(SPUR, 0, s)) > 0)


def test_foundation_sensitivity_to_the_body():
    # Reference: Sainsot et al. (2004) fit in h_f = r_f / r_int; a thinner rim (larger r_int)
    # changes the foundation term, a bore outside the root circle is impossible geometry.
    s = np.array([0.01])
    with pytest.raises(GearpipeError, match=r"^pinion_bore_radius: "):
        tooth_compliance(SPUR, 0, s, ComplianceOptions(pinion_bore_radius=0.03))
    assert tooth_compliance(SPUR, 0, s, ComplianceOptions(pinion_bore_radius=0.02)) != tooth_compliance(SPUR, 0, s)


def _flattening_by_flamant(q, a, depth, mat):
    """Independent route: the Hertz pressure p(x) = p0 √(1 − x²/a²) superposed from Flamant's
    line-load solution (Johnson 1985, eq. 2.23) on the axis, σ_z(z) = −(2z³/π) ∫ p/(x² + z²)² dx,
    σ_x(z) = −(2z/π) ∫ p x²/(x² + z²)² dx, both by adaptive quad, then the plane-strain
    ε_z = [(1 − ν²) σ_z − ν(1 + ν) σ_x]/E integrated from the surface to ``depth``."""
    nu, E = mat.poisson_ratio, mat.youngs_modulus
    p0 = 2 * q / (math.pi * a)
    p = lambda x: p0 * math.sqrt(max(1 - (x / a) ** 2, 0.0))  # noqa: E731

    def strain(z):
        if z == 0.0:  # at the surface: σ_x = σ_z = −p0
            return -(1 - nu**2 - nu * (1 + nu)) * p0 / E
        sz = -2 * z**3 / math.pi * 2 * quad(lambda x: p(x) / (x * x + z * z) ** 2, 0, a, epsabs=0, epsrel=1e-12)[0]
        sx = -2 * z / math.pi * 2 * quad(lambda x: p(x) * x * x / (x * x + z * z) ** 2, 0, a, epsabs=0, epsrel=1e-12)[0]
        return ((1 - nu**2) * sz - nu * (1 + nu) * sx) / E

    return -quad(strain, 0, depth, epsabs=0, epsrel=1e-11, limit=200, points=[a])[0]


@pytest.mark.parametrize("ratio", [0.2, 1.0, 3.0, 30.0])
def test_flattening_is_the_half_space_integral_of_the_hertz_field(ratio):
    # Reference: Flamant superposition of the Hertz pressure by quadrature (above), at depths
    # from a fifth of the half-width (where the Weber–Banaschek form is negative) to 30 of it.
    mat, q, a = Material(), 3e5, 2e-4
    assert flattening(q, a, ratio * a, mat) == pytest.approx(_flattening_by_flamant(q, a, ratio * a, mat), rel=1e-7)


def test_flattening_tends_to_the_weber_banaschek_form():
    # Reference: Weber & Banaschek (1953), δ = 2q(1 − ν²)/(πE) [ln(2d/a) − ν/(2(1 − ν))], the
    # d ≫ a asymptote; the exact integral differs from it by O((a/d)²).
    mat, q, a = Material(youngs_modulus=2.1e11, poisson_ratio=0.28), 1e5, 1e-4
    nu, E = mat.poisson_ratio, mat.youngs_modulus
    for t, tol in ((100.0, 1e-4), (1e4, 1e-8)):
        weber = 2 * q * (1 - nu**2) / (math.pi * E) * (math.log(2 * t) - nu / (2 * (1 - nu)))
        assert flattening(q, a, t * a, mat) == pytest.approx(weber, rel=tol)


def test_hertz_compliance_is_positive_and_stiffening_at_every_load():
    # Reference: with b_H ∝ √q (Johnson §4.2) the secant compliance must stay positive and fall
    # with load, and the flattening δ = q c_H must rise with load (a positive tangent stiffness),
    # from 1 N/mm to line loads where b_H is tens of tooth thicknesses (the Weber–Banaschek
    # form turned negative at b_H ≈ 1.6 h, which made the contact matrix indefinite).
    s = np.array([0.006, 0.01, 0.015])[:, None]
    q = np.logspace(3, 13, 400)[None, :]
    c = hertz_compliance(SPUR, s, q)
    h = tooth_section(SPUR, 0, s[:, 0]).half_thickness
    assert hertz_half_width(SPUR, s, q)[:, -1].min() > 10 * h.max()
    assert np.all(c > 0)
    assert np.all(np.diff(c, axis=1) < 0)
    assert np.all(np.diff(q * c, axis=1) > 0)
    # b_H from Johnson's closed form for two cylinders of radii ρ1, ρ2 (normal section).
    rho1, rho2 = 0.01, SPUR.line_of_action_length - 0.01
    e_star = 206e9 / (2 * (1 - 0.3**2))
    assert hertz_half_width(SPUR, 0.01, 2e5) == pytest.approx(
        math.sqrt(4 * 2e5 * rho1 * rho2 / (rho1 + rho2) / (math.pi * e_star)), rel=1e-12
    )


def test_face_coupling_is_the_neumann_green_function():
    # Reference: Green's function of w − λ² w'' = q with w'(0) = w'(b) = 0: rows of the slice
    # weights sum to 1 (uniform load → each slice its own deflection), symmetric and positive
    # definite, and away from the ends neighbouring weights fall by exp(−Δy/λ).
    b, n, lam = 0.04, 40, 4e-3
    G = face_coupling(b, n, lam)
    np.testing.assert_allclose(G.sum(axis=1), 1.0, rtol=1e-13)
    np.testing.assert_allclose(G, G.T, rtol=1e-13, atol=1e-16)
    assert np.linalg.eigvalsh(G).min() > 0
    dy = b / n
    j = n // 2
    np.testing.assert_allclose(G[j, j + 3] / G[j, j + 2], math.exp(-dy / lam), rtol=1e-3)


def test_the_coupled_face_stays_positive_definite_however_the_slices_differ():
    # Reference: the shear layer of face_coupling links neighbouring slices only, with positive
    # weights (G⁻¹ − I is s times the free chain's difference operator, s = 1/(4 sinh²(Δy/2λ))),
    # so the coupled stiffness is a diagonally dominant M-matrix: positive definite for any
    # positive slice compliances, here varying a hundredfold between neighbours and strongly
    # coupled (λ = 3 Δy).
    from gearpipe.tca.compliance import coupled_compliance, shear_layer

    n, b = 21, 0.03
    weights = face_coupling(b, n, 3 * b / n)
    layer = shear_layer(weights)
    s = 1 / (4 * math.sinh(1 / 6) ** 2)
    np.testing.assert_allclose(np.diag(layer, 1), s, rtol=1e-9)
    assert np.abs(np.triu(layer, 2)).max() < 1e-9 * s
    rng = np.random.default_rng(3)
    c = 10.0 ** rng.uniform(-12, -10, n)
    for loaded in (np.arange(n), np.arange(6, 14)):
        matrix = coupled_compliance(layer, loaded, c[loaded])
        np.testing.assert_allclose(matrix, matrix.T, rtol=1e-9, atol=1e-9 * np.abs(matrix).max())
        assert np.linalg.eigvalsh(matrix).min() > 0


def test_ring_modes_at_n_0_are_lames_ring_and_its_torsion():
    # Reference: closed forms of a plane-strain ring held at r = a, loaded on r = b. Radial:
    # u = A r + B/r with u(a) = 0 and σ_rr(b) = T give U(b) = T (b − a²/b) / (2(λ + μ) + 2μ a²/b²).
    # Torsion: u_θ = C r + D/r with u_θ(a) = 0 and τ(b) = T give W(b) = T b (b²/a² − 1)/(2μ).
    from gearpipe.tca.compliance import _ring_modes

    a, b, mat = 0.012, 0.035, Material()
    e, nu = mat.youngs_modulus, mat.poisson_ratio
    lam, mu = e * nu / ((1 + nu) * (1 - 2 * nu)), e / (2 * (1 + nu))
    g0 = _ring_modes(a, b, 0, e, nu)[0]
    assert g0[0, 0] == pytest.approx((b - a * a / b) / (2 * (lam + mu) + 2 * mu * a * a / b**2), rel=1e-8)
    assert g0[1, 1] == pytest.approx(b * (b * b / (a * a) - 1) / (2 * mu), rel=1e-8)
    assert abs(g0[0, 1]) < 1e-12 * g0[0, 0]


def test_high_harmonics_of_the_ring_are_the_half_plane():
    # Reference: a plane-strain half-plane under a normal traction p cos kx moves by
    # 2(1 − ν²) p/(E k) normal to its surface, and the same under a tangential one (Johnson 1985,
    # §2.9); on the ring k = n/b. The ring's harmonics tend to it as 1/n, which is what the
    # foundation's sum assumes beyond RING_MODES.
    from gearpipe.tca.compliance import RING_MODES, _ring_modes

    a, b, mat = 0.012, 0.035, Material()
    modes = _ring_modes(a, b, RING_MODES, mat.youngs_modulus, mat.poisson_ratio)
    half_plane = 2 * (1 - mat.poisson_ratio**2) / mat.youngs_modulus
    coupled = (1 - 2 * mat.poisson_ratio) * (1 + mat.poisson_ratio) / mat.youngs_modulus  # normal–tangential
    for n in (RING_MODES // 2, RING_MODES):
        assert modes[n, 0, 0] * n / b == pytest.approx(half_plane, rel=2e-3)
        assert modes[n, 1, 1] * n / b == pytest.approx(half_plane, rel=2e-3)
        assert abs(modes[n, 0, 1]) * n / b == pytest.approx(coupled, rel=1e-2)


def test_ring_foundation_is_converged_in_its_harmonics(monkeypatch):
    # Reference: the same sum with twice the harmonics and twice the radial modes solved.
    import gearpipe.tca.compliance as comp

    args = (0.012, 0.035, 0.15, 206e9, 0.3)
    base = comp.ring_root_compliance(*args)
    monkeypatch.setattr(comp, "RING_HARMONICS_PER_RADIAN", 2 * comp.RING_HARMONICS_PER_RADIAN)
    monkeypatch.setattr(comp, "RING_MODES", 2 * comp.RING_MODES)
    comp.ring_root_compliance.cache_clear()
    finer = comp.ring_root_compliance(*args)
    comp.ring_root_compliance.cache_clear()
    np.testing.assert_allclose(finer, base, rtol=1e-4, atol=0)
    # An elastic energy: symmetric positive definite.
    np.testing.assert_allclose(base, base.T, rtol=1e-12, atol=1e-12 * np.abs(base).max())
    assert np.all(np.linalg.eigvalsh(base) > 0)


def test_the_foundation_holds_for_many_teeth_where_the_sainsot_fit_failed():
    # Reference: an elastic energy is positive; the Sainsot et al. (2004) fit turned negative
    # at about 200 teeth (the normal section of the baseline hypoid's gear), so the LTCA refused
    # the pair. The foundation of a large gear also approaches that of the rack: it changes
    # little from 200 to 400 teeth at the same bore ratio.
    options = ComplianceOptions()
    values = []
    for z in (200, 400):
        g = GearPairGeometry(20, z, 3e-3)
        roll = g.roll_length(g.reference_radii[1], 1)
        values.append(tooth_compliance(g, 1, roll, options))
    assert all(v > 0 for v in values)
    assert values[1] == pytest.approx(values[0], rel=0.1)


def test_a_helical_tooth_is_its_normal_section():
    # Reference: ISO 6336-1's virtual spur gear z_n = z/(cos²β_b cos β), d_n = d/cos²β_b; a
    # spur pair is its own normal section; as β → 0 the helical compliance tends to the spur's
    # (continuity of the normal-section mapping and of c_n / cos β_b).
    helical = GearPairGeometry(25, 50, 3e-3, helix_angle=20.0)
    n = helical.normal_section()
    cos_bb = math.cos(helical.base_helix_angle)
    assert n.pinion_teeth == pytest.approx(25 / (cos_bb**2 * math.cos(helical.beta)), rel=1e-14)
    assert n.reference_radii[1] == pytest.approx(helical.reference_radii[1] / cos_bb**2, rel=1e-14)
    assert n.tip_radii[0] - n.reference_radii[0] == pytest.approx(helical.tip_radii[0] - helical.reference_radii[0])
    assert SPUR.normal_section() is SPUR
    s = np.linspace(0.011, 0.016, 5)
    nearly = GearPairGeometry(20, 40, 3e-3, helix_angle=1e-6)
    np.testing.assert_allclose(tooth_compliance(nearly, 0, s), tooth_compliance(SPUR, 0, s), rtol=1e-7)


def test_coupled_compliance_is_the_shear_layer_over_the_slices():
    # Reference: its limits and its physics. For a uniform slice compliance it is c·G (the
    # Pasternak Green's function), with no coupling diag(c); a uniform deflection needs exactly
    # the loads 1/c (a shear layer does not resist a uniform deflection); permuting the loaded
    # slices permutes the matrix, ties in "the nearest loaded slice" included.
    from gearpipe.tca.compliance import coupled_compliance, shear_layer

    n = 10
    weights = face_coupling(0.02, n, 0.004)
    layer = shear_layer(weights)
    every = np.arange(n)
    np.testing.assert_allclose(coupled_compliance(layer, every, np.full(n, 3e-11)), 3e-11 * weights, rtol=1e-9)
    c = np.linspace(2e-11, 6e-11, n)
    np.testing.assert_allclose(coupled_compliance(shear_layer(np.eye(n)), every, c), np.diag(c), rtol=1e-12)
    loads = np.linalg.solve(coupled_compliance(layer, every, c), np.ones(n))
    np.testing.assert_allclose(loads, 1 / c, rtol=1e-9)
    some = np.array([2, 3, 5, 8])  # slice 4 is as near to 3 as to 5
    perm = np.array([3, 0, 2, 1])
    a = coupled_compliance(layer, some, c[some])
    b = coupled_compliance(layer, some[perm], c[some][perm])
    np.testing.assert_allclose(b, a[np.ix_(perm, perm)], rtol=1e-12)
