"""Accuracy of the integrator where it is hardest: the exact (spline) mesh model, steps that
cross both kinks, one discrete map for every kernel, low frequencies, Lyapunov exponents."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from conftest import case, convergence_order, powerlaw_config

from gearpipe._kernels import (
    LYAPUNOV_BLOCKS,
    LYAPUNOV_BURN_IN,
    StepOptions,
    _growth,
    lyapunov_kernel,
    monodromy_kernel,
    run_periods,
)
from gearpipe.case import Case
from gearpipe.integrate import Discretisation, coefficient_table, kernel_table
from gearpipe.options import FrequencyGrid, SolverOptions
from gearpipe.reference import dop853_lyapunov, dop853_record
from gearpipe.stability import shoot
from gearpipe.sweep import sweep

ROOT = Path(__file__).resolve().parents[1]
#: The default exact studies on the old power-law hypoid tables, which the pinned states come from.
CONFIG = powerlaw_config()
NONE = np.empty(0)


def exact_case(study, name):
    """Mesh model, Eq. (6) groups and spec of a shipped exact-model case, built as the workflow does."""
    c = Case.from_config(CONFIG, study, name, ROOT)
    return c.mesh, c.pair, c.spec


def flow(mesh, pair, omega, x, periods, n, locate_kinks=True, store=False):
    """gearpipe's map over ``periods`` at n steps per period (and the stored steps)."""
    t = coefficient_table(mesh, pair, n)
    out = (np.empty(periods * n), np.empty(periods * n)) if store else (NONE, NONE)
    p, v, _ = run_periods(
        float(x[0]), float(x[1]), omega, kernel_table(t, omega), StepOptions(1.0, n, 1e3, locate_kinks), periods, *out
    )
    return (np.array([p, v]), out[0]) if store else np.array([p, v])


@pytest.fixture(scope="module")
def t125():
    mesh, pair, spec = exact_case("exact_mean_load", "load_case-T125")
    return mesh, pair, spec, sweep(mesh, pair, spec.grid.values(), spec.solver)


@pytest.mark.parametrize("load_case, omegas", [("T125", (0.5, 1.05, 1.5, 2.25)), ("T1000", (0.75, 1.2, 2.0))])
def test_exact_model_period_one_states_match_dop853(load_case, omegas, t125):
    # Reference: DOP853 at rtol 1e-11 on the spline model itself (no table), over one period
    # from the swept orbit point (the rms of a period-one state over one period is its rms).
    # The issue's case is T125, increasing sweep, ω~ = 1.05 (single-sided impacts): before the
    # fix 0.89094914 at 256 steps/period against 0.8912551534.
    if load_case == "T125":
        mesh, pair, spec, result = t125
    else:
        mesh, pair, spec = exact_case("exact_mean_load", f"load_case-{load_case}")
        result = sweep(mesh, pair, spec.grid.values(), spec.solver)
    assert spec.solver.steps_per_period == 256  # the default
    impacts = set()
    for w in omegas:
        i = int(np.argmin(abs(result.omega - w)))
        assert result.period[i] == 1, (load_case, w)
        impacts.add(result.impact[i])
        ref = dop853_record(mesh, pair, result.omega[i], result.section[i, 0], 1)
        assert result.rms[i] == pytest.approx(ref.rms, abs=1e-5 * 0.1), (load_case, w)  # required 1e-5; measured ~1e-8
    assert load_case == "T1000" or "single" in impacts  # T1000 stays in contact at these


def test_exact_model_converges_at_fourth_order_through_impacts(t125):
    # Reference: DOP853 at rtol 1e-12 on the spline model, over two periods of the impacting
    # period-one state of T125 at ω~ = 1.05. The order is the slope of log(error) against
    # log(h). Measured 3.9; before the fix 1.6 (stencils across spline nodes).
    mesh, pair, _, result = t125
    i = int(np.argmin(abs(result.omega - 1.05)))
    w, x0 = result.omega[i], result.section[i, 0]
    assert result.impact[i] == "single"
    exact = dop853_record(mesh, pair, w, x0, 2, rtol=1e-12).final
    steps = np.array([32, 64, 128, 256])
    errors = [np.abs(flow(mesh, pair, w, x0, 2, n) - exact).max() for n in steps]
    order = convergence_order(steps, errors)
    assert order > 3.6, (order, errors)
    assert errors[-1] < 1e-7


def test_spline_nodes_lie_on_step_boundaries():
    # Reference: a geometric identity. With 64 nodes per mesh cycle, N steps put a node on
    # every boundary when N is a multiple of 64; a step count that is not gets raised to one.
    mesh, pair, _ = exact_case("exact_mean_load", "load_case-T125")
    assert len(mesh.breakpoints) == 64
    assert Discretisation(mesh, pair, 256).steps(1.0) == 256
    assert Discretisation(mesh, pair, 100).steps(1.0) == 128
    _, harmonic = case()
    assert Discretisation(case()[0], harmonic, 100).steps(1.0) == 100  # no breakpoints


# Tp~ = 0.5, ea_1 = 8 at ω~ = 2.5 with 16 steps/period: |p~'| ≈ 23, |p~'|·h ≈ 3.6 > 2, so
# some steps go from drive-side contact straight to the back side (and back).
DOUBLE = dict(Tp=0.5, ea_1=8.0)


def test_a_step_across_both_kinks_is_split_twice():
    mesh, pair = case(**DOUBLE)
    w, n = 2.5, 16
    r = sweep(
        mesh, pair, np.array([w]), SolverOptions(steps_per_period=n, record_periods=16, max_period=8, stability=False)
    )
    x0 = r.section[0, 0]
    end, p = flow(mesh, pair, w, x0, 4, n, store=True)
    side = np.where(p >= 1, 1, np.where(p <= -1, -1, 0))
    assert np.any(np.abs(np.diff(side)) == 2), "the case must have steps across both kinks"
    # State. Reference: DOP853 at rtol 1e-12. Measured 1.6e-4; 1.9e-3 before the fix.
    exact = dop853_record(mesh, pair, w, x0, 4, rtol=1e-12).final
    assert np.abs(end - exact).max() < 5e-4
    # Monodromy. Reference: central finite differences of the same discrete map. Measured
    # 3.8e-5 relative at this eps (4e-6 at eps = 1e-5: the rest is rounding in the
    # differences); 1.3e-4 with the split points held fixed in the variational equations,
    # 3.8e-2 before the in-step fix.
    t = coefficient_table(mesh, pair, n)
    x, M, status = monodromy_kernel(x0[0], x0[1], w, kernel_table(t, w), StepOptions(1.0, n, 1e3, True), 4)
    np.testing.assert_array_equal(x, end)  # the same steps
    eps = 1e-7
    fd = np.column_stack(
        [
            (flow(mesh, pair, w, x0 + eps * e, 4, n) - flow(mesh, pair, w, x0 - eps * e, 4, n)) / (2 * eps)
            for e in np.eye(2)
        ]
    )
    assert np.abs(M - fd).max() < 1e-4 * np.abs(fd).max()


def test_locate_kinks_governs_every_kernel():
    # Reference: central finite differences of the swept map and its fixed point. With
    # locate_kinks false the sweep, the multipliers, the Lyapunov exponent and the
    # continuation must all use the unsplit map (before, all but the sweep split).
    from gearpipe.continuation import continue_case

    mesh, pair = case()
    w, n = 1.0, 64
    opts = SolverOptions(steps_per_period=n, locate_kinks=False, record_periods=16, max_period=8)
    r = sweep(mesh, pair, np.array([w]), opts)
    assert r.period[0] == 1 and r.impact[0] != "none"
    orbit = shoot(mesh, pair, w, r.section[0, 0], 1, opts)
    assert np.abs(flow(mesh, pair, w, orbit.state, 1, n, locate_kinks=False) - orbit.state).max() < 1e-9
    assert np.abs(flow(mesh, pair, w, orbit.state, 1, n, locate_kinks=True) - orbit.state).max() > 1e-7
    eps = 1e-6
    fd = np.column_stack(
        [
            (
                flow(mesh, pair, w, orbit.state + eps * e, 1, n, False)
                - flow(mesh, pair, w, orbit.state - eps * e, 1, n, False)
            )
            / (2 * eps)
            for e in np.eye(2)
        ]
    )
    np.testing.assert_allclose(orbit.monodromy, fd, atol=1e-5 * np.abs(fd).max())
    assert r.floquet_max[0] == pytest.approx(orbit.largest_multiplier, rel=1e-9)
    # The Lyapunov exponent is that of the unsplit tangent map.
    t = coefficient_table(mesh, pair, n)
    x = r.section[0, 0]

    def exponent(locate_kinks):
        return lyapunov_kernel(
            x[0],
            x[1],
            w,
            kernel_table(t, w),
            StepOptions(1.0, n, 1e3, locate_kinks),
            LYAPUNOV_BURN_IN,
            16,
            LYAPUNOV_BLOCKS,
        )[0]

    # The sweep's exponent of this periodic state is the rate of the unsplit map's multiplier
    # (not the split map's), and the tangent-vector estimate, which states without a period get,
    # differs between the two maps as well.
    rate = np.log(orbit.largest_multiplier) * w / (2 * np.pi)
    split = shoot(mesh, pair, w, r.section[0, 0], 1, dataclasses.replace(opts, locate_kinks=True))
    assert r.lyapunov[0] == pytest.approx(rate, rel=1e-12) != np.log(split.largest_multiplier) * w / (2 * np.pi)
    assert exponent(False) != exponent(True)
    cont = continue_case(mesh, pair, w, orbit.state, (w - 0.01, w + 0.01), solver=opts)
    b = cont.branches[0]
    k = int(np.argmin(np.abs(np.array(b.omega) - w)))
    assert b.omega[k] == pytest.approx(w, abs=1e-12)
    np.testing.assert_allclose(b.state[k], orbit.state, atol=1e-8)


def test_growth_reads_only_the_record():
    # Reference: closed form. The rms of a sine of amplitude A over whole periods is A/√2, so
    # the growth of a two-period record with amplitudes 1 and 1.1 is 1.1. Behind the record
    # in the same memory lie periods of amplitude 10 and 100, which the old code read
    # (quarter = one period for records of 2 or 3 periods) and reported as growth 100.
    n = 64
    t = np.arange(4 * n) * 2 * np.pi / n
    amplitude = np.repeat([1.0, 1.1, 10.0, 100.0], n)
    memory = 5.0 + amplitude * np.sin(t)
    assert _growth(memory[: 2 * n], 2, n) == pytest.approx(1.1, rel=1e-12)
    assert _growth(memory[: 4 * n], 4, n) == pytest.approx(100.0, rel=1e-12)
    # A three-period record is cut into three one-period parts: 1 → 1.1 → 10; with a fall in
    # the last part it is not growing, whatever lies behind it.
    assert _growth(memory[: 3 * n], 3, n) == pytest.approx(10.0, rel=1e-12)
    falling = 5.0 + np.repeat([1.0, 1.1, 0.5, 100.0], n) * np.sin(t)
    assert _growth(falling[: 3 * n], 3, n) == 1.0
    # And a short record runs through a sweep.
    mesh, pair = case()
    r = sweep(mesh, pair, np.array([1.0]), SolverOptions(record_periods=2, max_period=1))
    assert r.status == "ok" and r.period[0] == 1


@pytest.mark.parametrize("omega", [0.004, 0.02, 0.04])
def test_low_frequency_steps_stay_stable_and_accurate(omega):
    # Reference: DOP853 at rtol 1e-10 over the recorded period. At 32 steps/period the step
    # would be 2π/(32 ω~) = 4.9 to 49, beyond RK4's stability limit (about 2.8/sqrt(max s)):
    # before, every such frequency was 'unbounded' and ω~ = 0.004 ended in ZeroDivisionError.
    mesh, pair = case(Tp=0.2)
    opts = SolverOptions(steps_per_period=32, transient_periods=3, record_periods=2, max_period=1, on_divergence="mark")
    disc = Discretisation(mesh, pair, 32)
    n = disc.steps(omega)
    assert n % 32 == 0 and 2 * np.pi / (omega * n) * disc.rate <= 2 * np.pi / 16 * (1 + 1e-12)
    r = sweep(mesh, pair, np.array([omega]), opts)
    assert r.status == "ok" and np.isfinite(r.lyapunov[0])
    ref = dop853_record(mesh, pair, omega, r.section[0, 0], 1, rtol=1e-10)
    assert r.rms[0] == pytest.approx(ref.rms, rel=1e-3)
    assert r.floquet_max[0] < 1.0


def test_lyapunov_exponent_is_burnt_in():
    # Reference: on a period-one orbit the exponent is log|μ_max|/T (μ from the monodromy
    # matrix, itself checked against finite differences in test_stability), and a DOP853
    # twin-trajectory estimate over the same window agrees. Tp~ = 0.2 at ω~ = 0.9375 has
    # μ = −0.948 with a second multiplier near it, so a tangent vector started at (1, 0)
    # needs many periods to turn: without burn-in the 64-period average was −0.00677 against
    # −0.00794.
    mesh, pair = case(Tp=0.2)
    grid = FrequencyGrid().values()
    r = sweep(mesh, pair, grid[grid <= 0.9375 + 1e-9])
    w, x0 = r.omega[-1], r.section[-1, 0]
    assert r.period[-1] == 1 and r.floquet_kind[-1] == "real-negative" and r.floquet_max[-1] > 0.9
    floquet = np.log(r.floquet_max[-1]) * w / (2 * np.pi)
    assert r.lyapunov[-1] == pytest.approx(floquet, rel=1e-12)  # a periodic state's exponent is that rate
    t = coefficient_table(mesh, pair, 256)

    def estimate(burn_in):  # the tangent-vector estimate that the states without a period get
        return lyapunov_kernel(x0[0], x0[1], w, kernel_table(t, w), StepOptions(1.0, 256, 1e3, True), burn_in, 64, 8)

    burnt = estimate(LYAPUNOV_BURN_IN)
    assert burnt[0] == pytest.approx(floquet, abs=1e-6) and burnt[1] < 1e-6
    assert abs(estimate(0)[0] - floquet) > 5e-4  # the bias the burn-in removes
    # Measured agreement 8e-7 (16 periods after 16 of burn-in: any window of a periodic orbit).
    ref = dop853_lyapunov(mesh, pair, w, x0, 16, burn_in=16, rtol=1e-12)
    assert r.lyapunov[-1] == pytest.approx(ref.exponent, abs=1e-5)


def test_chaos_is_called_only_beyond_the_exponents_error():
    # Reference: the rule of docs/numerics.md (Lyapunov exponents), for a state no periodic
    # orbit attracts. 0.05 ± 0.01 lies above lyapunov_tol = 0.01 by four standard errors
    # (chaotic); 0.05 ± 0.025 has zero inside its error bar (quasi-periodic, not chaotic);
    # 0.05 ± 0.021 is positive beyond its error bar but not above lyapunov_tol beyond it, so the
    # estimate cannot tell; −0.001 ± 1e-3 has zero
    # inside its error bar (a torus: quasi-periodic); −0.001 ± 1e-5 contracts beyond its error
    # bar, so it is periodic by definition (period-n, of a period the sweep did not reach);
    # −1e-11 ± 1e-17, RK4's own damping of an undamped oscillation, is zero within
    # ZERO_EXPONENT.
    from gearpipe.classify import ATTRACTOR_CLASSES, attractor_class

    assert attractor_class(0, 0.05, tol=0.01, error=0.01) == "chaotic"
    assert attractor_class(0, 0.05, tol=0.01, error=0.025) == "quasi-periodic"
    assert attractor_class(0, 0.05, tol=0.01, error=0.021) == "quasi-periodic-or-chaotic"
    assert attractor_class(0, -0.001, tol=0.01, error=1e-3) == "quasi-periodic"
    assert attractor_class(0, -0.001, tol=0.01, error=1e-5) == "period-n"
    assert attractor_class(0, -1e-11, tol=0.01, error=1e-17) == "quasi-periodic"
    assert attractor_class(0, 0.009, tol=0.01, error=0.001) == "quasi-periodic-or-chaotic"
    assert attractor_class(0, np.nan, tol=0.01, error=np.nan) == "quasi-periodic-or-chaotic"  # not computed
    assert attractor_class(1, 0.5, tol=0.01, error=0.0) == "period-one"  # a period decides first
    assert "quasi-periodic-or-chaotic" in ATTRACTOR_CLASSES


def test_lyapunov_exponent_of_the_issues_exact_model_state():
    # The issue's state: T125 at ξ = 0.03 (Eq. 6d, set directly; the damping study now varies
    # ζ, so its ζ = 0.03 case runs at ξ = ζ/(1+η)) at ω~ = 1.9625 (increasing sweep). Its first
    # record creeps away from the period-one orbit, whose multiplier is −1.0004 (test_stability
    # checks it against DOP853); it was called ``transient`` with the rate it leaves, +1.3e-4.
    # Followed to where it goes, it is a stable period-two orbit, whose exponent is the rate of
    # its largest multiplier, log|μ|/(2T). Reference: that multiplier from central differences
    # (offsets 1e-5: DOP853's event location leaves noise of about 1e-7 in the state) of
    # DOP853's two-period map (split at the contact switches, rtol 1e-12), measured 9e-6 off;
    # a twin-trajectory run agrees as well (−0.0148849 ± 7e-7 over 32 periods, but 2 min).
    from gearpipe.reference import dop853_monodromy

    mesh, pair, spec = exact_case("exact_mesh_damping", "load_case-T125_damping_ratio-0.03")
    pair = dataclasses.replace(pair, xi=0.03)
    grid = spec.grid.values()
    r = sweep(mesh, pair, grid[grid <= 1.9625 + 1e-9], spec.solver)
    assert r.period[-1] == 2 and r.attractor[-1] == "period-n" and not r.settled[-1]
    assert r.floquet_max[-1] < 1.0
    w, x = r.omega[-1], r.section[-1, 0]
    rate = np.log(r.floquet_max[-1]) / (2 * 2 * np.pi / w)
    assert r.lyapunov[-1] == pytest.approx(rate, abs=1e-12) and r.lyapunov[-1] < 0
    M = dop853_monodromy(mesh, pair, w, x, 2)
    reference = np.log(max(abs(np.linalg.eigvals(M)))) / (2 * 2 * np.pi / w)
    assert r.lyapunov[-1] == pytest.approx(reference, abs=3e-5)
