"""Mesh models and the coefficients of Eq. (6a)."""

import math

import numpy as np
import pytest
from conftest import BASELINE

from gearpipe.eom import GearPairParameters, dead_zone, eq6a_coefficients
from gearpipe.errors import GearpipeError
from gearpipe.mesh import HarmonicMeshModel, MeshModel


def test_harmonic_second_derivative_matches_finite_differences():
    # Reference: sixth-order central differences of e~(θ) itself.
    mesh = HarmonicMeshModel.from_parameters({"ea_1": 0.5, "phie_1": 0.3, "ea_3": 0.1, "phie_3": -1.0})
    theta = np.linspace(0, 2 * np.pi, 37)
    h = 1e-2
    e = lambda x: mesh.evaluate(x).e  # noqa: E731
    fd = (
        2 * e(theta - 3 * h)
        - 27 * e(theta - 2 * h)
        + 270 * e(theta - h)
        - 490 * e(theta)
        + 270 * e(theta + h)
        - 27 * e(theta + 2 * h)
        + 2 * e(theta + 3 * h)
    ) / (180 * h**2)
    np.testing.assert_allclose(mesh.evaluate(theta).d2e, fd, atol=1e-9)


def test_harmonic_terms_and_means():
    mesh = HarmonicMeshModel.from_parameters(BASELINE)
    assert isinstance(mesh, MeshModel)
    theta = np.linspace(0, 2 * np.pi, 1000, endpoint=False)
    v = mesh.evaluate(theta)
    # Means over a mesh cycle are 1 (λ~, k~) and 0 (e~) by construction of the scales (docs/model.md §2).
    for x, mean in ((v.lambda_p, 1), (v.lambda_g, 1), (v.k, 1), (v.e, 0)):
        assert x.mean() == pytest.approx(mean, abs=1e-12)
    assert np.ptp(v.k) == pytest.approx(2 * BASELINE["ka_1"], rel=1e-5)
    assert v.k[0] == pytest.approx(1 + BASELINE["ka_1"] * math.cos(BASELINE["phik_1"]))
    assert HarmonicMeshModel.from_parameters({**BASELINE, "ka_2": 0.2}).truncated(1) == mesh


def test_phase_without_amplitude_is_an_error():
    with pytest.raises(GearpipeError, match="phik_2"):
        HarmonicMeshModel.from_parameters({"phik_2": 1.0})


def test_spur_case_is_eq18_by_configuration():
    # With λpa = λga = 0 the coefficients of Eq. (6a) must be those of Eq. (18):
    # damping 2ξ(1+η), stiffness 1 + ka cos(θ + φk), load Tp~ + Tg~ = Tp~(1+η).
    params = {**BASELINE, "lpa_1": 0.0, "lga_1": 0.0}
    mesh = HarmonicMeshModel.from_parameters(params)
    pair = GearPairParameters(params["Tp"], params["xi"], params["eta"])
    theta = np.linspace(0, 2 * np.pi, 50)
    c = eq6a_coefficients(mesh, pair, theta)
    np.testing.assert_allclose(c.damping, 2 * pair.xi * (1 + pair.eta))
    np.testing.assert_allclose(c.stiffness, 1 + params["ka_1"] * np.cos(theta + params["phik_1"]))
    np.testing.assert_allclose(c.load, pair.Tp * (1 + pair.eta))
    omega = 0.8
    np.testing.assert_allclose(
        c.excitation(omega) - c.load, omega**2 * params["ea_1"] * np.cos(theta + params["phie_1"]), atol=1e-14
    )


def test_dead_zone_is_eq7():
    p = np.array([-3.0, -1.0, -0.5, 0.0, 0.999, 1.0, 2.5])
    np.testing.assert_array_equal(dead_zone(p), [-2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.5])
    assert GearPairParameters(2.0, 0.03, 0.75).static_equilibrium() == pytest.approx(1 + 2.0 * 1.75)


def test_compiled_restoring_force_is_the_numpy_one_and_eq7_eq8():
    # Reference: Eq. (7) piecewise (p~ - 1, 0, p~ + 1) with backlash and Eq. (8) (f = p~) without;
    # the integrator's compiled f is the same function as numpy's, so equal to the last bit.
    from gearpipe._kernels import restoring_force as compiled
    from gearpipe.eom import restoring_force

    p = np.array([-3.5, -1.0 - 1e-12, -1.0, -0.3, 0.0, 0.7, 1.0, 1.0 + 1e-12, 2.25])
    eq7 = np.where(p >= 1, p - 1, np.where(p <= -1, p + 1, 0.0))
    for gap, expected in ((1.0, eq7), (0.0, p)):
        np.testing.assert_array_equal(restoring_force(p, gap), expected)
        np.testing.assert_array_equal([compiled(x, gap) for x in p], expected)
