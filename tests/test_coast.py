"""Drive and coast flanks with their own mesh parameters (docs/model.md §4a)."""

import numpy as np
import pytest

from gearpipe.integrate import Discretisation, kernel_table, run_periods
from gearpipe.mesh import HarmonicMeshModel, TwoFlankMesh
from gearpipe.reference import dop853_flow, dop853_record
from gearpipe.stability import shoot
from gearpipe.sweep import FrequencyGrid, SolverOptions, sweep

from conftest import BASELINE, case

#: A coast flank unlike the drive one in every term: stiffer on average, other stiffness and
#: rotation-radius harmonics, another kinematic error.
COAST = {"ka_1": 0.2, "phik_1": 0.5, "ea_1": 0.3, "phie_1": 0.0, "lpa_1": 0.05, "phip_1": 1.0}
COAST_MEANS = {"km": 1.3, "lpm": 1.05}
LIGHT = FrequencyGrid(0.7, 0.8, 0.05)  # Tp~ = 0.2: period-one double-sided impacts here


def two_flanks(Tp, coast=COAST, means=COAST_MEANS):
    drive, pair = case(Tp=Tp)
    coast_model = HarmonicMeshModel.from_parameters({**BASELINE, "Tp": Tp, **coast}, means)
    return drive, TwoFlankMesh(drive, coast_model), pair


def test_equal_flanks_reproduce_the_one_flank_model_bit_for_bit():
    # Reference: the one-flank model. A coast flank equal to the drive flank (a separate but
    # equal model, so the kernels read the coast arrays) gives identical sweeps, multipliers
    # and Lyapunov exponents on this machine, at double-sided impacts.
    drive, _, pair = two_flanks(0.2)
    twin = TwoFlankMesh(drive, HarmonicMeshModel.from_parameters({**BASELINE, "Tp": 0.2}))
    options = SolverOptions(stability=True, transient_periods=100, record_periods=16, max_period=8)
    a, b = (sweep(m, pair, LIGHT.values(), options) for m in (drive, twin))
    assert (a.impact == "double").any()
    for name in ("rms", "mean", "min", "max", "section", "floquet_max", "lyapunov"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name


@pytest.fixture(scope="module")
def impacting_orbit():
    """The period-one, double-sided impacting orbit of the asymmetric pair at ω~ = 0.75."""
    drive, mesh, pair = two_flanks(0.2)
    r = sweep(mesh, pair, LIGHT.values(), SolverOptions(transient_periods=200, record_periods=16, max_period=8))
    i = int(np.argmin(abs(r.omega - 0.75)))
    assert r.impact[i] == "double" and r.period[i] == 1
    orbit = shoot(mesh, pair, 0.75, r.section[i, 0], steps_per_period=256)
    assert orbit.status == "converged"
    return drive, mesh, pair, orbit


def test_impacting_orbit_rms_agrees_with_dop853_split_at_the_switches(impacting_orbit):
    # Reference: scipy DOP853 at rtol 1e-11 of the two-flank equation, restarted at every
    # crossing of p~ = ±1 with the coefficients of the side entered. The orbit closes (it is
    # periodic) and gearpipe's record over one period has the same rms.
    drive, mesh, pair, orbit = impacting_orbit
    w = 0.75
    n, table = Discretisation(mesh, pair, 256).at(w)
    out_p, out_v = np.empty(n), np.empty(n)
    run_periods(*orbit.state, w, kernel_table(table, w), 1.0, n, 1, out_p, out_v, 1e3, True)
    assert out_p.min() < -1.0  # back-side contact
    ref = dop853_record(mesh, pair, w, orbit.state, 1, switching=True)
    np.testing.assert_allclose(ref.final, orbit.state, atol=1e-6)
    assert out_p.std() == pytest.approx(ref.rms, rel=1e-5)
    # The coast flank matters here: the one-flank model's rms from the same state differs.
    assert abs(dop853_record(drive, pair, w, orbit.state, 1, switching=True).rms - ref.rms) > 1e-2


def test_impacting_orbit_floquet_multipliers_agree_with_dop853_finite_differences(impacting_orbit):
    # Reference: the monodromy matrix by central differences of the DOP853 period map (split
    # at the switches, rtol 1e-12, offsets 1e-6), against gearpipe's variational equations
    # with the saltation matrix at p~ = −1. Without the saltation term the two disagree,
    # because damping and excitation jump there when the flanks differ.
    _, mesh, pair, orbit = impacting_orbit
    w, eps = 0.75, 1e-6
    fd = np.column_stack([(dop853_flow(mesh, pair, w, orbit.state + d, 1) - dop853_flow(mesh, pair, w, orbit.state - d, 1))
                          / (2 * eps) for d in (np.array([eps, 0.0]), np.array([0.0, eps]))])  # fmt: skip
    np.testing.assert_allclose(orbit.monodromy, fd, atol=2e-4 * np.abs(fd).max())
    mu_fd = np.sort(np.abs(np.linalg.eigvals(fd)))
    np.testing.assert_allclose(np.sort(np.abs(orbit.multipliers)), mu_fd, rtol=1e-3)


def test_huge_mean_load_never_separates_and_equals_the_drive_only_and_linear_models():
    # Reference: with Tp~ = 50 the teeth never separate, so f(p~) = p~ − 1 throughout and the
    # response is the LTV model's (Eq. 8) shifted by 1; the coast flank is never used, so the
    # two-flank model equals the drive-only one exactly.
    drive, mesh, pair = two_flanks(50.0)
    w = FrequencyGrid(0.6, 1.4, 0.4).values()
    options = SolverOptions(transient_periods=150, record_periods=8, max_period=4)
    two = sweep(mesh, pair, w, options)
    one = sweep(drive, pair, w, options)
    ltv = sweep(drive, pair, w, options, nonlinear=False)
    assert (two.min > 1.0).all() and (two.impact == "none").all()
    assert np.array_equal(two.rms, one.rms) and np.array_equal(two.section, one.section)
    np.testing.assert_allclose(two.rms, ltv.rms, rtol=1e-8)
    np.testing.assert_allclose(two.mean, ltv.mean + 1.0, rtol=1e-10)
