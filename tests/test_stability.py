"""Shooting, monodromy matrices and Floquet multipliers (issue: stability and bifurcations)."""

import numpy as np
import pytest

from gearpipe.integrate import coefficient_table, monodromy_kernel
from gearpipe.stability import UNIT_CIRCLE_TOL, shoot
from gearpipe.sweep import FrequencyGrid, SolverOptions, sweep

from conftest import case, exact_case

GRID = FrequencyGrid().values()


@pytest.mark.parametrize("Tp, omega, impact", [(2.0, 1.0, "single"), (0.2, 0.7, "double"), (0.2, 1.0, "single")])
def test_monodromy_matches_finite_differences_across_impacting_orbits(Tp, omega, impact):
    # Reference: central finite differences of the period-n map, and Liouville's formula
    # det M = exp(∫ trace J dt) = exp(−∫ c dt), which holds through the kinks.
    mesh, pair = case(Tp=Tp)
    swept = sweep(mesh, pair, GRID)
    i = int(np.argmin(abs(GRID - omega)))
    assert swept.impact[i] == impact
    n = int(swept.period[i])
    orbit = shoot(mesh, pair, GRID[i], swept.section[i, 0], n)
    assert orbit.status == "converged"
    np.testing.assert_allclose(orbit.state, swept.section[i, 0], atol=1e-6)
    table = coefficient_table(mesh, pair, 256)
    q = table.excitation(GRID[i])

    def period_map(x):
        return monodromy_kernel(x[0], x[1], GRID[i], table.damping, table.stiffness, q, 1.0, 256, n, 1e3)[0]

    eps = 1e-6
    fd = np.column_stack([(period_map(orbit.state + eps * e) - period_map(orbit.state - eps * e)) / (2 * eps)
                          for e in np.eye(2)])  # fmt: skip
    np.testing.assert_allclose(orbit.monodromy, fd, atol=1e-5 * np.abs(fd).max())
    T = 2 * np.pi / GRID[i]
    assert np.linalg.det(orbit.monodromy) == pytest.approx(np.exp(-table.damping.mean() * n * T), rel=1e-6)


def test_multipliers_of_the_linear_oscillator_are_closed_form():
    # Constant coefficients, no separation: p'' + 2ζ p' + p = forcing with ζ = ξ(1+η); the
    # multipliers over one period T are exp((−ζ ± i sqrt(1−ζ²)) T).
    mesh, pair = case(ka_1=0.0, lpa_1=0.0, lga_1=0.0, ea_1=0.1)
    omegas = np.array([0.5, 1.3])
    result = sweep(mesh, pair, omegas, SolverOptions())
    zeta = pair.xi * (1 + pair.eta)
    np.testing.assert_allclose(result.floquet_max, np.exp(-zeta * 2 * np.pi / omegas), rtol=1e-6)  # RK4, 256 steps/period
    assert list(result.floquet_kind) == ["complex", "complex"]


def test_every_swept_periodic_state_is_attracting():
    # A sweep only settles on attracting states: all their multipliers lie inside the unit circle.
    mesh, pair = case(Tp=0.2)
    result = sweep(mesh, pair, GRID)
    periodic = np.isin(result.attractor, ["period-one", "period-n"])
    assert periodic.sum() > 100
    assert np.all(result.floquet_max[periodic] <= 1.0 + UNIT_CIRCLE_TOL)
    assert np.isnan(result.floquet_max[result.period == 0]).all()
    assert "real-negative" in set(result.floquet_kind)  # near the period doublings


@pytest.fixture(scope="module")
def exact_light_load():
    """The T125 sample load case (exact mesh model) swept up over the default grid."""
    mesh, pair = exact_case("T125")
    return mesh, pair, sweep(mesh, pair, GRID)


def test_every_periodic_state_of_an_exact_model_sweep_has_its_multipliers(exact_light_load):
    # Near grazing orbits Newton with the variational Jacobian does not converge (it gave NaN
    # at ω~ = 2.0875). Reference for the multipliers found instead: Liouville's formula
    # |μ1 μ2| = exp(−∫c dt), so a complex pair has |μ| = exp(−c̄ nT/2).
    mesh, pair, result = exact_light_load
    periodic = np.isin(result.attractor, ["period-one", "period-n"])
    assert np.isfinite(result.floquet_max[periodic]).all()
    assert np.all(result.floquet_max[periodic] <= 1.0 + UNIT_CIRCLE_TOL)
    i = int(np.argmin(abs(GRID - 2.0875)))
    assert result.period[i] == 2 and result.floquet_kind[i] == "complex"
    c = coefficient_table(mesh, pair, 256).damping.mean()
    assert result.floquet_max[i] == pytest.approx(np.exp(-c * 2 * np.pi / GRID[i]), rel=1e-6)


def test_a_record_leaving_an_unstable_orbit_is_marked_transient():
    # Exact model, T125 at ξ = 0.03, increasing sweep. At ω~ = 1.9625 the record stays in
    # contact (p~ > 1), where Eq. (6a) is linear: its period-one orbit is unstable exactly when
    # the homogeneous equation has a multiplier outside the unit circle. Reference: that
    # monodromy from DOP853 (rtol 1e-11), μ ≈ −1.0004. The record creeps away from the orbit
    # (by 0.04 % a period) and must not be reported as a steady period-n state.
    from scipy.integrate import solve_ivp

    from gearpipe.eom import eq6a_coefficients

    mesh, pair = exact_case("T125", xi=0.03)
    grid = FrequencyGrid(1.9, 2.0, 0.0125).values()
    result = sweep(mesh, pair, grid)
    i = int(np.argmin(abs(grid - 1.9625)))
    w = grid[i]
    assert result.min[i] > 1.0

    def homogeneous(t, y):
        c = eq6a_coefficients(mesh, pair, np.array([w * t]))
        return [y[1], -c.damping[0] * y[1] - c.stiffness[0] * y[0]]

    T = 2 * np.pi / w
    M = np.column_stack([solve_ivp(homogeneous, (0, T), e, method="DOP853", rtol=1e-11, atol=1e-13).y[:, -1]
                         for e in np.eye(2)])  # fmt: skip
    mu = np.linalg.eigvals(M)
    assert max(abs(mu)) > 1.0 + 2 * UNIT_CIRCLE_TOL
    assert result.attractor[i] == "transient"
    assert result.floquet_max[i] == pytest.approx(max(abs(mu)) ** result.period[i], abs=1e-5)
    periodic = np.isin(result.attractor, ["period-one", "period-n"])
    assert np.all(result.floquet_max[periodic] <= 1.0 + UNIT_CIRCLE_TOL)
    # Below, the orbit is stable and the record converges to it slowly: with more transient it is
    # period-one (it was a decaying period-two-looking record at ω~ = 1.9375).
    assert list(result.attractor[:i]) == ["period-one"] * i


def twin_divergence_rate(mesh, pair, omega, state, periods=60, offset=1e-8):
    """Growth rate of the distance of two DOP853 trajectories started ``offset`` apart."""
    from scipy.integrate import solve_ivp

    from gearpipe.eom import eq6a_rhs

    t = np.arange(periods + 1) * 2 * np.pi / omega
    run = lambda x: solve_ivp(eq6a_rhs(mesh, pair, omega), (0, t[-1]), x, method="DOP853", rtol=1e-12, atol=1e-13,  # noqa: E731
                              t_eval=t).y  # fmt: skip
    sep = np.linalg.norm(run(state) - run(state + np.array([offset, 0.0])), axis=0)
    keep = sep < 1e-3  # before the separation saturates at the attractor's size
    return np.polyfit(t[keep], np.log(sep[keep]), 1)[0]


@pytest.fixture(scope="module")
def light_load_sweep():
    mesh, pair = case(Tp=0.2)
    return mesh, pair, sweep(mesh, pair, GRID)


@pytest.mark.parametrize("omega, expected", [(1.6, "chaotic"), (1.2, "quasi-periodic")])
def test_lyapunov_exponent_tells_chaos_from_quasi_periodicity(light_load_sweep, omega, expected):
    # Reference: the divergence of two DOP853 trajectories (rtol 1e-12) started 1e-8 apart.
    mesh, pair, result = light_load_sweep
    i = int(np.argmin(abs(GRID - omega)))
    assert result.period[i] == 0 and result.attractor[i] == expected
    rate = twin_divergence_rate(mesh, pair, GRID[i], result.section[i, 0])
    if expected == "chaotic":
        assert result.lyapunov[i] > 0.05
        assert result.lyapunov[i] == pytest.approx(rate, rel=0.3)
    else:
        assert abs(result.lyapunov[i]) < 0.005 and abs(rate) < 0.005


def test_lyapunov_exponent_of_periodic_states_is_the_floquet_rate():
    # Reference: on a period-n orbit the largest exponent is log|μ_max| / (nT).
    mesh, pair = case(Tp=0.2)
    omegas = np.array([0.5, 1.0, 2.0])
    result = sweep(mesh, pair, omegas, SolverOptions(transient_periods=400, record_periods=256),
                   initial=(pair.static_equilibrium(), 0.0))  # fmt: skip
    assert list(result.period) == [1, 2, 1]
    floquet = np.log(result.floquet_max) / (result.period * 2 * np.pi / omegas)
    np.testing.assert_allclose(result.lyapunov, floquet, atol=3e-3)
    assert np.all(result.lyapunov < -0.01)


@pytest.mark.parametrize("Tp", [2.0, 0.2])
def test_sweep_jumps_sit_at_folds_and_stable_states_on_stable_branches(Tp):
    # Reference: the continued branches. A jump of a sweep is where its branch ends in a fold,
    # so it must lie within one grid step of a fold; a stable swept period-one state must lie
    # on a stable part of the period-one branch.
    from gearpipe.continuation import continue_case

    mesh, pair = case(Tp=Tp)
    up = sweep(mesh, pair, GRID)
    down = sweep(mesh, pair, GRID[::-1], initial=tuple(up.final), direction="down")
    result = continue_case(mesh, pair, GRID[0], up.section[0, 0], (GRID[0], GRID[-1]))
    folds = np.array(result.folds)
    step = GRID[1] - GRID[0]
    jumps = 0
    for s in (up, down):
        for i in range(len(s.omega) - 1):
            a, b = s.rms[i], s.rms[i + 1]
            if s.period[i] == 1 and abs(b - a) > 0.3 * max(a, b):
                jumps += 1
                assert np.min(np.abs(folds - s.omega[i])) <= step, (s.direction, s.omega[i], folds)
    assert jumps >= 2
    main = result.branches[0]
    w, x = np.array(main.omega), np.array(main.state)
    stable = np.abs(np.array(main.multipliers)).max(axis=1) < 1
    for s in (up, down):
        for i in np.flatnonzero(s.period == 1):
            seg = np.flatnonzero((np.minimum(w[:-1], w[1:]) <= s.omega[i]) & (s.omega[i] <= np.maximum(w[:-1], w[1:])))
            f = (s.omega[i] - w[seg]) / (w[seg + 1] - w[seg])
            on = np.linalg.norm(x[seg] + f[:, None] * (x[seg + 1] - x[seg]) - s.section[i, 0], axis=1)
            k = int(np.argmin(on))
            assert on[k] < 0.05 * (1 + np.linalg.norm(s.section[i, 0])), (s.direction, s.omega[i])
            assert stable[seg[k]] or stable[seg[k] + 1], (s.direction, s.omega[i])
