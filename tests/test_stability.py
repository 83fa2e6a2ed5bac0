"""Shooting, monodromy matrices and Floquet multipliers (issue: stability and bifurcations)."""

import numpy as np
import pytest
from conftest import case, exact_case

from gearpipe._kernels import LYAPUNOV_BURN_IN, StepOptions, lyapunov_kernel, monodromy_kernel, run_periods
from gearpipe.integrate import Discretisation, coefficient_table, kernel_table
from gearpipe.options import FrequencyGrid, SolverOptions
from gearpipe.stability import UNIT_CIRCLE_TOL, shoot
from gearpipe.sweep import sweep

GRID = FrequencyGrid().values()


@pytest.mark.parametrize("Tp, omega, impact", [(2.0, 1.0, "single"), (0.2, 0.7, "double"), (0.2, 1.0, "single")])
def test_monodromy_matches_finite_differences_across_impacting_orbits(Tp, omega, impact, up_sweep):
    # Reference: central finite differences of the period-n map, and Liouville's formula
    # det M = exp(∫ trace J dt) = exp(−∫ c dt), which holds through the kinks.
    mesh, pair, swept = up_sweep(Tp)
    i = int(np.argmin(abs(GRID - omega)))
    assert swept.impact[i] == impact
    n = int(swept.period[i])
    orbit = shoot(mesh, pair, GRID[i], swept.section[i, 0], n)
    assert orbit.status == "converged"
    np.testing.assert_allclose(orbit.state, swept.section[i, 0], atol=1e-6)
    table = coefficient_table(mesh, pair, 256)

    def period_map(x):
        return monodromy_kernel(x[0], x[1], GRID[i], kernel_table(table, GRID[i]), StepOptions(1.0, 256, 1e3, True), n)[
            0
        ]

    eps = 1e-6
    fd = np.column_stack(
        [(period_map(orbit.state + eps * e) - period_map(orbit.state - eps * e)) / (2 * eps) for e in np.eye(2)]
    )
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
    np.testing.assert_allclose(
        result.floquet_max, np.exp(-zeta * 2 * np.pi / omegas), rtol=1e-6
    )  # RK4, 256 steps/period
    assert list(result.floquet_kind) == ["complex", "complex"]


def test_every_swept_periodic_state_is_attracting(up_sweep):
    # A sweep only settles on attracting states: all their multipliers lie inside the unit circle.
    mesh, pair, result = up_sweep(0.2)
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


def test_monodromy_of_a_grazing_exact_model_orbit_matches_finite_differences(exact_light_load):
    # The period-two orbit at ω~ = 2.0875 leaves contact briefly (min p~ ≈ 0.95), so the steps
    # where p~ crosses 1 are split, at points that move with the state. Reference: central
    # finite differences of the period-2 map of run_periods (the sweep's map, state only).
    # With the split points held fixed M was off by 1.5e-5 (0.24 before the one-sided in-step
    # coefficients).
    mesh, pair, result = exact_light_load
    i = int(np.argmin(abs(GRID - 2.0875)))
    w = GRID[i]
    assert result.period[i] == 2 and 0.9 < result.min[i] < 1.0
    n, table = Discretisation(mesh, pair, 256).at(w)
    orbit = shoot(mesh, pair, w, result.section[i, 0], 2)
    assert orbit.status == "converged"
    kt, none = kernel_table(table, w), np.empty(0)

    def period_map(x):
        return np.array(run_periods(x[0], x[1], w, kt, StepOptions(1.0, n, 1e3, True), 2, none, none)[:2])

    eps = 1e-6
    fd = np.column_stack(
        [(period_map(orbit.state + eps * e) - period_map(orbit.state - eps * e)) / (2 * eps) for e in np.eye(2)]
    )
    np.testing.assert_allclose(orbit.monodromy, fd, atol=1e-7 * np.abs(fd).max())
    assert np.linalg.det(orbit.monodromy) == pytest.approx(np.exp(-table.damping.mean() * 2 * 2 * np.pi / w), rel=1e-6)


def test_a_record_on_an_unstable_orbit_is_followed_to_where_it_goes():
    # Exact model, T125 at ξ = 0.03, increasing sweep. At ω~ = 1.9625 the record stays in
    # contact (p~ > 1), where Eq. (6a) is linear: its period-one orbit is unstable exactly when
    # the homogeneous equation has a multiplier outside the unit circle. Reference: that
    # monodromy from DOP853 (rtol 1e-11), μ ≈ −1.0004. The record creeps away from the orbit
    # (by 0.04 % a period); it was left "transient". It must be classified by where it goes:
    # a stable impacting period-two orbit. Reference for that orbit: DOP853 (split at the
    # contact switches) closes it after two periods and not after one.
    from scipy.integrate import solve_ivp

    from gearpipe.eom import eq6a_coefficients
    from gearpipe.reference import dop853_flow

    mesh, pair = exact_case("T125", xi=0.03)
    grid = FrequencyGrid(1.9, 2.0, 0.0125).values()
    result = sweep(mesh, pair, grid)
    i = int(np.argmin(abs(grid - 1.9625)))
    w = grid[i]

    def homogeneous(t, y):
        c = eq6a_coefficients(mesh, pair, np.array([w * t]))
        return [y[1], -c.damping[0] * y[1] - c.stiffness[0] * y[0]]

    T = 2 * np.pi / w
    M = np.column_stack(
        [solve_ivp(homogeneous, (0, T), e, method="DOP853", rtol=1e-11, atol=1e-13).y[:, -1] for e in np.eye(2)]
    )
    mu = np.linalg.eigvals(M)
    assert max(abs(mu)) > 1.0 + 2 * UNIT_CIRCLE_TOL
    assert "transient" not in set(result.attractor)
    assert result.attractor[i] == "period-n" and result.period[i] == 2 and not result.settled[i]
    assert result.min[i] < 1.0 and result.floquet_max[i] < 1.0  # it separates, on a stable orbit
    x = result.section[i, 0]
    scale = 1.0 + np.abs(x).max()
    assert np.linalg.norm(dop853_flow(mesh, pair, w, x, 2) - x) < 1e-6 * scale
    assert np.linalg.norm(dop853_flow(mesh, pair, w, x, 1) - x) > 1e-2 * scale
    periodic = np.isin(result.attractor, ["period-one", "period-n"])
    assert np.all(result.floquet_max[periodic] <= 1.0 + UNIT_CIRCLE_TOL)
    # Below, the orbit is stable and the record converges to it slowly: it is period-one.
    assert list(result.attractor[:i]) == ["period-one"] * i


@pytest.fixture(scope="module")
def light_load_sweep(up_sweep):
    return up_sweep(0.2)


def test_a_chaotic_state_keeps_a_positive_exponent_by_twin_trajectories(light_load_sweep):
    # Reference: two DOP853 trajectories 1e-5 apart, renormalised every period (Benettin),
    # over the same burn-in and window from the same state (gearpipe.reference): no tangent
    # vector, no coefficient table. On a chaotic state the two runs follow different
    # trajectories of the attractor, so they agree within their standard errors (measured
    # 0.072 ± 0.012 and 0.087 ± 0.012), not digit for digit; both are positive beyond
    # lyapunov_tol and their error bars.
    from gearpipe.reference import dop853_lyapunov

    mesh, pair, result = light_load_sweep
    i = int(np.argmin(abs(GRID - 1.6)))
    assert result.period[i] == 0 and result.attractor[i] == "chaotic"
    ref = dop853_lyapunov(mesh, pair, GRID[i], result.section[i, 0], 64, rtol=1e-10)
    error = np.hypot(result.lyapunov_error[i], ref.error)
    assert result.lyapunov[i] == pytest.approx(ref.exponent, abs=3 * error)
    for exponent, err in ((result.lyapunov[i], result.lyapunov_error[i]), (ref.exponent, ref.error)):
        assert exponent - 2 * err > SolverOptions().lyapunov_tol


def test_a_state_once_called_quasi_periodic_is_the_period_two_orbit_it_approaches(light_load_sweep):
    # Tp~ = 0.2 at ω~ = 1.2 was quasi-periodic with an exponent within 0.005 of zero: its record
    # was still approaching a period-two orbit (issue 21). Reference for the orbit: DOP853
    # (split at the contact switches) closes it after two periods and not after one; its
    # monodromy by central differences of DOP853 has the sweep's largest multiplier, inside the
    # unit circle, and the sweep's exponent is its rate.
    from gearpipe.reference import dop853_flow, dop853_monodromy

    mesh, pair, result = light_load_sweep
    i = int(np.argmin(abs(GRID - 1.2)))
    w, x = GRID[i], result.section[i, 0]
    assert result.attractor[i] == "period-n" and result.period[i] == 2
    scale = 1.0 + np.abs(x).max()
    assert np.linalg.norm(dop853_flow(mesh, pair, w, x, 2) - x) < 1e-6 * scale
    assert np.linalg.norm(dop853_flow(mesh, pair, w, x, 1) - x) > 1e-2 * scale
    mu = max(abs(np.linalg.eigvals(dop853_monodromy(mesh, pair, w, x, 2))))
    # measured 3e-7 apart (the differences' noise); the exponent, −9.04e-4, 3e-8
    assert result.floquet_max[i] < 1.0 and result.floquet_max[i] == pytest.approx(mu, abs=1e-5)
    assert result.lyapunov[i] == pytest.approx(np.log(mu) * w / (4 * np.pi), abs=1e-6)


def test_lyapunov_exponent_of_periodic_states_is_the_floquet_rate():
    # Reference: on a period-n orbit the largest exponent is log|μ_max| / (nT).
    mesh, pair = case(Tp=0.2)
    omegas = np.array([0.5, 1.0, 2.0])
    result = sweep(
        mesh,
        pair,
        omegas,
        SolverOptions(transient_periods=400, record_periods=256),
        initial=(pair.static_equilibrium(), 0.0),
    )
    assert list(result.period) == [1, 2, 1]
    floquet = np.log(result.floquet_max) / (result.period * 2 * np.pi / omegas)
    # The sweep takes a periodic state's exponent from its multiplier ...
    np.testing.assert_allclose(result.lyapunov, floquet, rtol=1e-12)
    assert np.all(result.lyapunov_error == 0.0) and np.all(result.lyapunov < -0.01)
    # ... and the tangent-vector estimate, which the states without a period get, agrees with it.
    table = coefficient_table(mesh, pair, 256)
    for i, w in enumerate(omegas):
        x = result.section[i, 0]
        estimate, error = lyapunov_kernel(
            x[0], x[1], w, kernel_table(table, w), StepOptions(1.0, 256, 1e3, True), LYAPUNOV_BURN_IN, 256, 8
        )
        assert estimate == pytest.approx(floquet[i], abs=3e-3) and error < 3e-3


@pytest.mark.parametrize("Tp", [2.0, 0.2])
def test_sweep_jumps_sit_at_folds_and_stable_states_on_stable_branches(Tp, up_sweep):
    # Reference: the continued branches. A jump of a sweep is where its branch ends in a fold,
    # so it must lie within one grid step of a fold; a stable swept period-one state must lie
    # on a stable part of the period-one branch.
    from gearpipe.continuation import continue_case

    mesh, pair, up = up_sweep(Tp)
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


def dop853_monodromy(mesh, pair, omega, state, periods=1, eps=1e-6):
    """Central finite differences of the period map integrated by DOP853 (rtol 1e-11)."""
    from scipy.integrate import solve_ivp

    from gearpipe.eom import eq6a_rhs

    T = periods * 2 * np.pi / omega
    flow = lambda x: solve_ivp(
        eq6a_rhs(mesh, pair, omega),
        (0, T),
        x,
        method="DOP853",
        rtol=1e-11,  # noqa: E731
        atol=1e-13,
    ).y[:, -1]
    return np.column_stack([(flow(state + eps * e) - flow(state - eps * e)) / (2 * eps) for e in np.eye(2)])


@pytest.fixture(scope="module")
def light_load_branches():
    """Continuation of the mean-load case Tp~ = 0.1 over the default grid, and its up sweep."""
    from gearpipe.continuation import continue_case

    mesh, pair = case(Tp=0.1)
    up = sweep(mesh, pair, GRID, SolverOptions(stability=False))
    return mesh, pair, up, continue_case(mesh, pair, GRID[0], up.section[0, 0], (GRID[0], GRID[-1]))


def test_bifurcations_are_located_on_their_test_functions(light_load_branches):
    # Each mark sits at the zero of its test function (found by bisection), not at the next
    # point after it: a fold has a multiplier at +1, a period doubling one at −1. References:
    # the monodromy of DOP853 flows (central differences) at the located period doubling, and
    # the up sweep, whose period changes from 1 to 2 within one grid step of it.
    mesh, pair, up, result = light_load_branches
    table = result.to_pandas()
    marks = table[(table["bifurcation"] != "") & ~table["corner"]]
    assert {"fold", "period-doubling"} <= set(marks["bifurcation"])
    for (bi, point), row in marks.set_index(["branch", "point"]).iterrows():
        mu = result.branches[bi].multipliers[point]
        target = 1.0 if row["bifurcation"] == "fold" else -1.0
        assert np.min(np.abs(mu - target)) < 1e-6, (row["bifurcation"], row["omega"], mu)
    main = table[table["branch"] == 0]
    pd_rows = main[main["bifurcation"] == "period-doubling"]
    first = pd_rows.loc[pd_rows["omega"].idxmin()]
    fd = dop853_monodromy(mesh, pair, first["omega"], np.array([first["p"], first["dp"]]))
    assert np.min(np.abs(np.linalg.eigvals(fd) + 1)) < 1e-4
    step = GRID[1] - GRID[0]
    change = np.flatnonzero((up.period[:-1] == 1) & (up.period[1:] == 2))
    assert np.min(np.abs(up.omega[change] + step / 2 - first["omega"])) <= step


def test_branches_end_on_the_grid_with_a_status(light_load_branches):
    mesh, pair, up, result = light_load_branches
    table = result.to_pandas()
    from gearpipe.continuation import END_STATUSES

    assert table["omega"].between(GRID[0], GRID[-1]).all()
    main = table[table["branch"] == 0]
    assert main["omega"].min() == pytest.approx(GRID[0], abs=1e-12) and main["omega"].max() == pytest.approx(
        GRID[-1], abs=1e-12
    )
    assert (main["start_status"] == "grid-end").all() and (main["end_status"] == "grid-end").all()
    doubled = table[table["branch"] > 0]
    assert len(doubled) and (doubled["start_status"] == "period-doubling").all()
    assert set(table["end_status"]) <= set(END_STATUSES)


def test_period_two_branch_of_a_linear_stretch_has_no_rounding_folds():
    # Exact model T125: where an orbit stays in contact Eq. (6a) is linear, so at a frequency
    # where its multiplier is exactly −1 a whole segment of period-two orbits sits at one ω
    # with a multiplier exactly +1. Reference: the monodromy of the homogeneous linear equation
    # (DOP853) has a multiplier −1 at the located period doublings. Rounding along the segment
    # must give neither folds nor flips of the stable flag.
    from scipy.integrate import solve_ivp

    from gearpipe.continuation import continue_case
    from gearpipe.eom import eq6a_coefficients

    mesh, pair = exact_case("T125")
    lo, hi = 1.89, 2.12
    start = sweep(mesh, pair, np.array([lo]), SolverOptions(stability=False))
    table = continue_case(mesh, pair, lo, start.section[0, 0], (lo, hi)).to_pandas()
    main = table[table["branch"] == 0]
    doublings = main.loc[main["bifurcation"] == "period-doubling", "omega"].to_numpy()
    assert len(doublings) == 2 and (main.loc[main["bifurcation"] == "period-doubling", "min"] > 1).all()
    for w in doublings:

        def homogeneous(t, y):
            c = eq6a_coefficients(mesh, pair, np.array([w * t]))
            return [y[1], -c.damping[0] * y[1] - c.stiffness[0] * y[0]]

        M = np.column_stack(
            [
                solve_ivp(homogeneous, (0, 2 * np.pi / w), e, method="DOP853", rtol=1e-11, atol=1e-13).y[:, -1]
                for e in np.eye(2)
            ]
        )
        assert np.min(np.abs(np.linalg.eigvals(M) + 1)) < 1e-5
        segment = table[(table["period"] == 2) & (abs(table["omega"] - w) < 1e-7)]
        assert len(segment) >= 5  # the vertical segment is followed
        assert segment["stable"].nunique() == 1
        assert (segment["bifurcation"] == "fold").sum() <= 1


def test_already_followed_uses_the_step_of_the_options_in_use():
    # Reference: the distance between the start of a branch and a branch followed before
    # (0.03), against half the largest step of the options used.
    from gearpipe.continuation import Branch, _already_followed
    from gearpipe.options import ContinuationOptions

    old = Branch(2, omega=[1.0, 1.1], state=[np.zeros(2), np.zeros(2)])
    child = Branch(2, omega=[1.0], state=[np.array([0.03, 0.0])])
    assert not _already_followed(child, [old], ContinuationOptions(ds=0.01, ds_max=0.01))
    assert _already_followed(child, [old], ContinuationOptions(ds_max=0.1))


def test_shooting_reports_a_singular_newton_system():
    # No load, no damping, no kinematic error: the rest state in the dead zone is a free mass,
    # whose period map is x ↦ (p + T v, v) (closed form), with M − I singular.
    mesh, pair = case(Tp=0.0, xi=0.0, ea_1=0.0)
    orbit = shoot(mesh, pair, 1.0, (0.0, 0.0))
    assert orbit.status == "singular" and not orbit.stable
    np.testing.assert_allclose(orbit.monodromy, [[1.0, 2 * np.pi], [0.0, 1.0]], atol=1e-12)


def test_a_period_two_branch_growing_without_bound_ends_unbounded():
    # Exact model T200: the period-two branches born at the two period doublings near ω~ = 2
    # grow in amplitude without bound (double-sided impacts ever larger). They end, with status
    # unbounded, once |(p~, p~')| passes max_amplitude (they used to run to max_points).
    # Reference: DOP853 returns the last, large orbit to itself after two periods, not one.
    from gearpipe.continuation import continue_case
    from gearpipe.options import ContinuationOptions

    mesh, pair = exact_case("T200")
    lo, hi = 1.6, 2.15
    start = sweep(mesh, pair, np.array([lo]), SolverOptions(stability=False))
    options = ContinuationOptions(max_amplitude=20.0)
    result = continue_case(mesh, pair, lo, start.section[0, 0], (lo, hi), options)
    doubled = [b for b in result.branches if b.period == 2]
    assert len(doubled) == 2 and all(b.status == "unbounded" for b in doubled)
    for b in doubled:
        x, w = b.state[-1], b.omega[-1]
        assert 20.0 < np.linalg.norm(x) < 40.0 and lo <= w <= hi
        T = 2 * np.pi / w
        # (to the error of 256 RK4 steps per period at this amplitude: 1e-5 relative)
        assert np.linalg.norm(solve_ivp_flow(mesh, pair, w, x, 2 * T) - x) < 1e-4 * np.linalg.norm(x)
        assert np.linalg.norm(solve_ivp_flow(mesh, pair, w, x, T) - x) > 0.1 * np.linalg.norm(x)  # not period one


def solve_ivp_flow(mesh, pair, omega, x, duration):
    from scipy.integrate import solve_ivp

    from gearpipe.eom import eq6a_rhs

    return solve_ivp(eq6a_rhs(mesh, pair, omega), (0, duration), x, method="DOP853", rtol=1e-12, atol=1e-12).y[:, -1]


@pytest.mark.parametrize("on_divergence", ["mark", "error"])
def test_lazy_resweep_after_a_redo_equals_sweeping_the_rest_at_once(monkeypatch, on_divergence):
    # References: (1) the settler's first form, which after each redo swept all the remaining
    # frequencies again at once (RESWEEP_CHUNK larger than the grid): sweeping them a few at a
    # time, only up to the next redo, must give the same states to the last bit (one machine,
    # one process); (2) the chain of the sweep: every record that was not extended is what the
    # kernel alone integrates from the state at its start. Light damping and a short transient
    # make the settler redo many records.
    import gearpipe.sweep as sweep_module

    mesh, pair = case(Tp=2.0, xi=0.01)
    omegas = np.linspace(0.6, 2.4, 37)
    options = SolverOptions(
        steps_per_period=64, transient_periods=4, record_periods=16, max_period=4, on_divergence=on_divergence
    )
    extended = set()
    original = sweep_module._Settler._redo

    def counted(self, first, last, state):
        if not np.array_equal(state, self.start[first]):  # integrating on from where a record ended
            extended.add(first)
        return original(self, first, last, state)

    monkeypatch.setattr(sweep_module._Settler, "_redo", counted)
    results = {}
    for chunk in (10**6, 1, 5):  # all at once (the reference); one at a time; 1, 2, 4, 5, 5, ...
        monkeypatch.setattr(sweep_module, "RESWEEP_FIRST", chunk if chunk > 5 else 1)
        monkeypatch.setattr(sweep_module, "RESWEEP_CHUNK", chunk)
        extended.clear()
        results[chunk] = r = sweep(mesh, pair, omegas, options)
        assert len(extended) >= 4  # the settler did redo records
        plain = SolverOptions(**{**vars(options), "stability": False})
        for i in sorted(set(np.flatnonzero(np.isfinite(r.rms))) - extended):
            alone = sweep(mesh, pair, omegas[i : i + 1], plain, initial=tuple(r.start[i]))
            assert alone.rms[0] == r.rms[i] and np.array_equal(alone.section[0], r.section[i]), (chunk, i)
    for chunk in (1, 5):
        a, b = results[10**6], results[chunk]
        for name in ("rms", "mean", "min", "max", "section", "start", "final", "floquet_max", "lyapunov"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
        assert list(a.attractor) == list(b.attractor) and list(a.period) == list(b.period)


def test_a_record_approaching_its_orbit_from_alternate_sides_is_period_one():
    # Reference: the period-one orbit by shooting (Newton), whose multiplier is −0.948: a record
    # that approaches it from alternate sides has points 2d apart at a distance d from it. Started
    # on its eigenvector so that d ends between half the period tolerance and the whole, the
    # record once passed the settler (d within the tolerance) while its points, 2d apart, did
    # not match after one period: it was called period two, with the square of the multiplier.
    mesh, pair = case(Tp=0.2)
    w = 0.9375
    grid = FrequencyGrid().values()
    swept = sweep(mesh, pair, grid[grid <= w + 1e-9])
    orbit = shoot(mesh, pair, w, swept.section[-1, 0], 1)
    mu, vectors = np.linalg.eig(orbit.monodromy)
    k = int(np.argmin(mu.real))
    assert mu[k].real == pytest.approx(-0.948, abs=2e-3) and abs(mu[k].imag) < 1e-12
    transient = 40
    d = 0.75e-5 / abs(mu[k].real) ** transient  # at the record's start: 0.75 of the tolerance 1e-5
    start = orbit.state + d * vectors[:, k].real / np.linalg.norm(vectors[:, k].real)
    options = SolverOptions(transient_periods=transient, settle_tol=0.0)
    r = sweep(mesh, pair, np.array([w]), options, initial=tuple(start))
    assert r.period[0] == 1 and r.attractor[0] == "period-one"
    assert r.floquet_max[0] == pytest.approx(abs(mu[k]), rel=1e-6)
    assert not r.settled[0]  # restarted on the period-one orbit (minimal_period), not extended
