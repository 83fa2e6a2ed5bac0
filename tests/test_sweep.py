"""Sweeps: subharmonic states against an independent integration, details, divergence."""

import dataclasses

import numpy as np
import pytest
from conftest import case
from scipy.integrate import solve_ivp

from gearpipe.eom import eq6a_rhs
from gearpipe.errors import GearpipeError
from gearpipe.options import FrequencyGrid, SolverOptions
from gearpipe.status import Status
from gearpipe.steady_state import steady_state_detail
from gearpipe.sweep import frequency_response, sweep

SHORT = FrequencyGrid(0.9, 1.0, 0.0125)


@pytest.fixture(scope="module")
def light_load():
    """Tp~ = 0.2 baseline swept up over 0.9..1.0, where it period-doubles."""
    mesh, pair = case(Tp=0.2)
    return mesh, pair, sweep(mesh, pair, SHORT.values(), SolverOptions())


def test_period_two_state_is_period_two_for_dop853(light_load):
    # Reference: DOP853 at rtol 1e-11 from the swept Poincaré point returns to it after two
    # excitation periods, but not after one.
    mesh, pair, result = light_load
    i = int(np.argmin(abs(result.omega - 1.0)))
    assert result.period[i] == 2 and result.impact[i] == "single"
    w, x0 = result.omega[i], result.section[i, 0]
    T = 2 * np.pi / w
    sol = solve_ivp(eq6a_rhs(mesh, pair, w), (0, 2 * T), x0, method="DOP853", rtol=1e-11, atol=1e-13, t_eval=[T, 2 * T])
    assert np.linalg.norm(sol.y[:, 1] - x0) < 1e-6
    assert np.linalg.norm(sol.y[:, 0] - x0) > 1e-2


def test_detail_reproduces_the_swept_record(light_load):
    mesh, pair, result = light_load
    i = len(result.omega) - 1
    d = steady_state_detail(mesh, pair, result.omega[i], result.section[i, 0], SolverOptions())
    assert d.p.std() == pytest.approx(result.rms[i], rel=1e-12)
    np.testing.assert_allclose(np.column_stack([d.p[d.poincare], d.dp[d.poincare]]), result.section[i], rtol=1e-12)
    assert d.period == result.period[i]
    # A period-2 state has its strongest subharmonic line at mesh order 1/2.
    sub = d.amplitude[(d.order > 0) & (d.order < 1)]
    assert d.order[(d.order > 0) & (d.order < 1)][np.argmax(sub)] == pytest.approx(0.5)


def test_ltv_impact_class_says_where_the_nltv_model_would_separate():
    # Reference: DOP853 of the NLTV model from the LTV Poincaré point shifted by +1. Where the
    # LTV p~ stays ≥ 0 (compressive contact force) the two equations coincide along the orbit,
    # so the NLTV record is the LTV one shifted by 1; where it does not, the NLTV model
    # separates and the records differ. (The old ±1 thresholds called both states "single".)
    from gearpipe.reference import dop853_record

    mesh, pair = case(Tp=0.2)
    omegas = np.array([0.5, 1.0])
    ltv = sweep(mesh, pair, omegas, SolverOptions(), nonlinear=False, direction="ltv")
    assert list(ltv.impact) == ["none", "single"]
    for i, w in enumerate(omegas):
        ref = dop853_record(mesh, pair, w, ltv.section[i, 0] + [1.0, 0.0], 4, nonlinear=True)
        coincide = abs(ref.rms - ltv.rms[i]) < 1e-6 and abs(ref.mean - ltv.mean[i] - 1.0) < 1e-6
        assert coincide == (ltv.impact[i] == "none"), (w, ref.rms, ltv.rms[i])


def test_divergence_names_case_and_frequency_or_is_marked():
    # ka_1 = 0.5 makes the LTV model parametrically unstable near ω~ = 2 (Mathieu instability).
    mesh, pair = case(ka_1=0.5)
    grid = FrequencyGrid(1.9, 2.1, 0.1)
    fr = frequency_response(mesh, pair, grid, SolverOptions(transient_periods=100))
    assert fr.up.status == "diverged"
    # The LTV state is unbounded where its orbit is unstable, found from its multipliers
    # without integrating: a result, not a diverged integration.
    assert fr.ltv.status == "ok" and fr.ltv.unbounded.any()
    with pytest.raises(GearpipeError, match=r"case demo: the up sweep diverged at omega = 1\.9 "):
        fr.check("raise", "demo")
    marked = frequency_response(mesh, pair, grid, SolverOptions(transient_periods=100, on_divergence="mark"))
    ltv = marked.to_pandas().query("direction == 'ltv'")
    assert (ltv["status"] == "unbounded").any() and ltv.loc[ltv.status == "unbounded", "rms"].isna().all()
    assert marked.check("return", "demo") is Status.DIVERGED  # marking is not an error
    with pytest.raises(GearpipeError, match="policy must be one of raise, return"):
        marked.check("ignore", "demo")


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: FrequencyGrid(0.0, 1.0, 0.1), "start must be > 0"),
        (lambda: FrequencyGrid(1.0, 0.5, 0.1), "empty"),
        (lambda: FrequencyGrid(0.5, 1.0, float("nan")), "finite"),
        (lambda: SolverOptions(steps_per_period=8), "≥ 16"),
        (lambda: SolverOptions(record_periods=10), "2·max_period"),
        (lambda: SolverOptions(on_divergence="ignore"), "error or mark"),
    ],
)
def test_bad_options_are_errors(make, message):
    with pytest.raises(GearpipeError, match=message):
        make()


def test_unbounded_frequencies_are_where_floquet_theory_says():
    # Reference: the LTV model is linear and periodic, so its response is periodic where the
    # monodromy matrix of the homogeneous equation (DOP853, one period) has every |μ| < 1 and
    # unbounded where one exceeds 1, never quasi-periodic (issue 21: ka_1 = 0.3 had
    # quasi-periodic LTV rows at ω~ = 1.9 and 2.0875, |μ| > 1). It has no backlash, so no row
    # is a back-side impact (unbounded rows said ``double``).
    from gearpipe.stability import UNIT_CIRCLE_TOL

    mesh, pair = case(ka_1=0.3, lpa_1=0.0, lga_1=0.0)
    omegas = np.union1d(FrequencyGrid(1.8, 2.2, 0.025).values(), [1.9, 2.0875])
    result = sweep(mesh, pair, omegas, SolverOptions(), nonlinear=False)
    assert result.status == "ok"  # an unstable LTV state is a result, not a failed integration
    from gearpipe.eom import eq6a_coefficients

    for i, (w, unbounded) in enumerate(zip(omegas, result.unbounded)):

        def homogeneous(t, y):
            c = eq6a_coefficients(mesh, pair, np.array([w * t]))
            return [y[1], -c.damping[0] * y[1] - c.stiffness[0] * y[0]]

        T = 2 * np.pi / w
        M = np.column_stack([solve_ivp(homogeneous, (0, T), e, rtol=1e-11, atol=1e-13).y[:, -1] for e in np.eye(2)])
        mu = max(abs(np.linalg.eigvals(M)))
        assert unbounded == (mu > 1.0 + UNIT_CIRCLE_TOL), (w, mu)
        assert result.floquet_max[i] == pytest.approx(mu, abs=1e-5), w
        assert result.attractor[i] == ("unbounded" if unbounded else "period-one"), w
        assert result.impact[i] != "double"
        if unbounded:
            assert result.impact[i] == "single" and np.isnan(result.rms[i])
        else:
            assert result.period[i] == 1 and result.lyapunov[i] == pytest.approx(np.log(mu) / T, abs=1e-5)
    assert result.unbounded.any() and not result.unbounded.all()
    assert result.unbounded[np.searchsorted(omegas, [1.9, 2.0875])].all()


def test_ltv_state_is_its_periodic_orbit_where_a_transient_would_not_settle():
    # Reference: 30 000 periods of the kernel's own steps from the static equilibrium. Near the
    # edge of a parametric instability the LTV orbit's multiplier is 0.998, so a transient
    # decays as 0.998^n: 30 000 periods leave 1e-26 of it, the default 200 would leave 0.67
    # (and the state was called quasi-periodic). The LTV sweep starts on the orbit instead.
    from gearpipe._kernels import run_periods
    from gearpipe.integrate import Discretisation, kernel_table, step_options
    from gearpipe.stability import linear_periodic_orbit, shoot

    mesh, pair = case(Tp=0.2, lpa_1=0.18, lga_1=0.18)
    omegas = np.array([2.15, 2.1375, 2.125])  # down towards the instability (unbounded below 2.12)
    options = SolverOptions()
    result = sweep(mesh, pair, omegas, options, nonlinear=False)
    disc, none = Discretisation(mesh, pair, options.steps_per_period), np.empty(0)
    assert result.floquet_max[-1] > 0.997
    for i, w in enumerate(omegas):
        n, table = disc.at(w)
        kt, step = kernel_table(table, w), step_options(False, n, options)
        p, v, status = run_periods(pair.static_equilibrium(False), 0.0, w, kt, step, 30_000, none, none)
        assert status == 0
        np.testing.assert_allclose(
            result.section[i], np.tile([p, v], (options.record_periods, 1)), rtol=1e-9, atol=1e-9
        )
        assert (result.period[i], result.attractor[i]) == (1, "period-one")
        # The orbit it starts on is the one Newton's method finds on the same map.
        orbit = shoot(mesh, pair, w, np.zeros(2), 1, options, nonlinear=False, discretisation=disc)
        linear = linear_periodic_orbit(disc, w, options)
        assert linear.stable
        np.testing.assert_allclose(linear.state, orbit.state, rtol=1e-10, atol=1e-12)


def test_transient_ends_once_settled_with_the_record_of_the_full_transient():
    # References: the full transient (settle_tol 0), and the periodic orbit that Newton's
    # method finds from the settled state (gearpipe.stability.shoot), which the state must be
    # within settle_tol / (1 − |μ|) of.
    from gearpipe._kernels import run_periods, run_transient
    from gearpipe.integrate import Discretisation, kernel_table, record_options, step_options
    from gearpipe.stability import shoot

    mesh, pair = case(Tp=2.0)
    omegas = np.linspace(0.3, 2.4, 15)
    full, early = (sweep(mesh, pair, omegas, SolverOptions(settle_tol=tol)) for tol in (0.0, 1e-9))
    assert list(full.period) == list(early.period) and list(full.attractor) == list(early.attractor)
    for name in ("rms", "mean", "min", "max"):
        np.testing.assert_allclose(getattr(early, name), getattr(full, name), rtol=1e-7, atol=1e-9, err_msg=name)

    options = SolverOptions()
    disc = Discretisation(mesh, pair, options.steps_per_period)

    def transient(w, start, tol):
        n, table = disc.at(w)
        record = record_options(dataclasses.replace(options, settle_tol=tol))
        return run_transient(*start, w, kernel_table(table, w), step_options(True, n, options), record)

    i = 5  # from the state the sweep started this frequency with
    p, v, status, periods = transient(omegas[i], full.start[i], 1e-9)
    assert status == 0 and 10 < periods < 200
    orbit = shoot(mesh, pair, omegas[i], np.array([p, v]), 1, options)
    assert np.abs(orbit.state - [p, v]).max() < 1e-9 * (1 + abs(p)) / (1 - orbit.largest_multiplier)
    # settle_tol 0 is the full transient, step for step.
    n, table = disc.at(omegas[i])
    kt, so = kernel_table(table, omegas[i]), step_options(True, n, options)
    none = np.empty(0)
    assert (
        transient(omegas[i], full.start[i], 0.0)[:2]
        == run_periods(*full.start[i], omegas[i], kt, so, 200, none, none)[:2]
    )


def test_a_chaotic_state_gets_the_whole_transient():
    # Reference: a chaotic state never repeats (its largest Lyapunov exponent is positive,
    # test_stability), so no period m ≤ max_period can match 2m times running.
    from gearpipe._kernels import run_transient
    from gearpipe.integrate import Discretisation, kernel_table, record_options, step_options

    mesh, pair = case(Tp=0.2)
    r = sweep(mesh, pair, np.array([1.6]), SolverOptions(transient_periods=100))
    assert r.attractor[0] == "chaotic"
    options = SolverOptions()
    n, table = Discretisation(mesh, pair, options.steps_per_period).at(1.6)
    record = record_options(options)
    periods = run_transient(*r.section[0, -1], 1.6, kernel_table(table, 1.6), step_options(True, n, options), record)[3]
    assert periods == 200
