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
from gearpipe.tca.geometry import GearPairGeometry

SPUR = GearPairGeometry(20, 40, 3e-3)


def _beam_compliance_by_quad(geom, member, roll, mat):
    """Independent route: Castigliano on the tooth built from the parametric involute
    P(t) = r_b (cos t + t sin t, sin t − t cos t), rotated onto the tooth centreline, from the
    form circle (roll t_F) up, and a radial line below it down to the root circle; integrated
    with scipy's adaptive quad in t (resp. the radius), in Cartesian coordinates."""
    rb, rf = geom.base_radii[member], geom.root_radii[member]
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
    psi_f, r_form = math.atan2(h_f, y_f), math.hypot(h_f, y_f)

    def on_fillet(rho):  # radial line at the form circle's half-angle
        return energy(rho * math.sin(psi_f), rho * math.cos(psi_f), math.cos(psi_f))

    return (
        quad(on_fillet, rf, r_form, epsabs=0, epsrel=1e-11)[0]
        + quad(on_involute, t_form, t_c, epsabs=0, epsrel=1e-11)[0]
    )


@pytest.mark.parametrize("member", [0, 1])
@pytest.mark.parametrize("where", [0.05, 0.5, 0.95])
def test_tooth_compliance_equals_castigliano_by_quad(member, where):
    # Reference: an independent calculation (above) of the potential-energy integrals of
    # Yang & Lin (1987) / Tian (2004); the foundation term of Sainsot et al. is added to both.
    s_a, s_e = SPUR.path_of_contact
    s = s_a + where * (s_e - s_a)
    roll = s if member == 0 else SPUR.line_of_action_length - s
    options = ComplianceOptions()
    beam = _beam_compliance_by_quad(SPUR, member, roll, options.material(member))
    foundation = foundation_compliance(SPUR, member, tooth_section(SPUR, member, np.array([roll])), options)[0]
    assert tooth_compliance(SPUR, member, roll, options) == pytest.approx(beam + foundation, rel=1e-9)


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
