"""Labels that do not depend on the transient's length (issue 21, part A).

A record that has not settled is classified by the orbit it approaches, or by where it goes
when it sits on an unstable one; only a record that no periodic orbit attracts is
quasi-periodic or chaotic, decided by its Lyapunov exponent and error bar. The references are
independent of the sweep: DOP853 flows, shooting, and closed forms.
"""

import numpy as np
import pytest
from conftest import BASELINE, case

from gearpipe.options import FrequencyGrid, SolverOptions
from gearpipe.reference import dop853_flow
from gearpipe.stability import approached_orbit, candidate_periods, shoot
from gearpipe.sweep import sweep

#: Tp~ = 0.1 (baseline otherwise): its period-one branch period-doubles at ω~ = 1.80505 (the
#: continuation of the default run); just below it the period-one orbit has a multiplier
#: slightly beyond −1 and the period-two orbit born there one slightly below +1, so a record
#: started next to the period-one orbit takes hundreds of periods to settle.
PD_CASE = dict(Tp=0.1)
PD_OMEGA = 1.8035


@pytest.fixture(scope="module")
def near_doubling():
    mesh, pair = case(**PD_CASE)
    parent = shoot(mesh, pair, PD_OMEGA, [0.9947, 1.0565], 1)
    return mesh, pair, parent


def test_the_built_case_sits_just_past_a_period_doubling(near_doubling):
    # Reference: shooting with the variational monodromy (test_stability checks it against
    # finite differences). Period one: μ just beyond −1; period two: stable, μ just below 1.
    mesh, pair, parent = near_doubling
    assert parent.status == "converged"
    assert -1.02 < parent.multipliers[0].real < -1.0 and abs(parent.multipliers[0].imag) < 1e-12
    # Without the settler, a record 50 periods after the start is not periodic to tolerance.
    plain = sweep(mesh, pair, np.array([PD_OMEGA]), SolverOptions(transient_periods=50, stability=False),
                  initial=tuple(parent.state + [1e-4, 0.0]))  # fmt: skip
    assert plain.period[0] == 0


@pytest.mark.parametrize("transient", [50, 100, 200, 300, 400])
def test_a_slowly_settling_period_two_state_is_period_two_at_any_transient(near_doubling, transient):
    # Reference: DOP853 (split at the contact switches) closes the reported orbit after two
    # periods and not after one; its multiplier (shooting) is the one reported, inside the
    # unit circle, and near +1 (slow settling).
    mesh, pair, parent = near_doubling
    options = SolverOptions(transient_periods=transient, settle_tol=0.0)  # every transient in full
    r = sweep(mesh, pair, np.array([PD_OMEGA]), options, initial=tuple(parent.state + [1e-4, 0.0]))
    assert r.attractor[0] == "period-n" and r.period[0] == 2
    x = r.section[0, 0]
    scale = 1.0 + np.abs(x).max()
    # (DOP853's event location leaves about 1e-7 of noise in a state)
    assert np.linalg.norm(dop853_flow(mesh, pair, PD_OMEGA, x, 2) - x) < 1e-6 * scale
    assert np.linalg.norm(dop853_flow(mesh, pair, PD_OMEGA, x, 1) - x) > 1e-3 * scale
    orbit = shoot(mesh, pair, PD_OMEGA, x, 2)
    assert 0.9 < orbit.largest_multiplier < 1.0
    assert r.floquet_max[0] == pytest.approx(orbit.largest_multiplier, abs=1e-8)
    assert r.floquet_kind[0] == "real-positive"


def test_the_approached_orbit_is_found_from_a_record_that_has_not_settled(near_doubling):
    # Reference: the period-two orbit by shooting from a settled record (400 periods further
    # on). A record of 64 periods, 600 periods after the start, is not periodic to tolerance,
    # yet its deviations from that orbit follow the orbit's monodromy matrix: it is found, and
    # attracting. (Before, the record is still leaving the period-one orbit, which the search
    # finds instead, not attracting.)
    mesh, pair, parent = near_doubling
    plain = SolverOptions(transient_periods=600, stability=False, settle_tol=0.0)
    r = sweep(mesh, pair, np.array([PD_OMEGA]), plain, initial=tuple(parent.state + [1e-4, 0.0]))
    assert r.period[0] == 0 and 2 in candidate_periods(r.section[0], 32)
    approach = approached_orbit(mesh, pair, PD_OMEGA, r.section[0])
    assert approach is not None and approach.attracting and approach.orbit.period == 2
    later = sweep(mesh, pair, np.array([PD_OMEGA]), SolverOptions(transient_periods=400), initial=tuple(r.final))
    reference = shoot(mesh, pair, PD_OMEGA, later.section[0, 0], 2)
    points = [reference.state, dop853_flow(mesh, pair, PD_OMEGA, reference.state, 1)]  # its two points
    assert min(np.linalg.norm(approach.orbit.state - q) for q in points) < 1e-6


def test_a_torus_is_quasi_periodic():
    # Reference: closed form. Undamped (ξ = 0), time-invariant mesh (no stiffness or rotation
    # radius variation) and a heavy load (always in contact): Eq. (6a) is p~'' + p~ = Tp~(1+η)
    # + ω~² ea_1 cos(ω~ t~ + φ), whose Poincaré map rotates the free oscillation about the forced
    # orbit by 2π/ω~ each period. At ω~ = golden ratio that rotation is irrational: the section
    # points lie on an ellipse (circle) about the forced state, none repeating: a torus. No
    # orbit attracts it (the forced orbit's multipliers are on the unit circle, to RK4's own
    # damping), and its exponent is zero.
    mesh, pair = case(Tp=2.0, xi=0.0, ka_1=0.0, lpa_1=0.0, lga_1=0.0)
    w = (1 + 5**0.5) / 2
    r = sweep(mesh, pair, np.array([w]))
    assert r.period[0] == 0 and r.attractor[0] == "quasi-periodic"
    assert r.min[0] > 1.0  # in contact throughout: the linear oscillator above
    forced = shoot(mesh, pair, w, r.section[0, 0], 1)
    radius = np.linalg.norm(r.section[0] - forced.state, axis=1)
    assert np.ptp(radius) < 1e-6 * radius.mean() and radius.mean() > 0.1  # a circle about it
    assert abs(abs(forced.multipliers[0]) - 1.0) < 1e-8
    assert abs(r.lyapunov[0]) <= max(2 * r.lyapunov_error[0], 1e-5)


def test_a_detail_agrees_with_its_sweep():
    # Reference: the sweep's own classification. A detail starts from the sweep's first
    # Poincaré point at its frequency, on the sweep's map, so it repeats the sweep's record and
    # reports the sweep's class, for a settled state, a restarted one and a chaotic one; with
    # other solver options it says why it differs.
    import dataclasses

    from gearpipe.case import Case
    from gearpipe.config import CaseSpec

    grid = FrequencyGrid(1.15, 1.3, 0.025)
    spec = CaseSpec("demo", "Tp-0.1", {**BASELINE, "Tp": 0.1}, {"Tp": 0.1}, grid)
    c = Case.from_spec(spec)
    response = c.frequency_response()
    sweep_table, poincare = response.to_pandas(), response.poincare_to_pandas()
    omegas = grid.values()
    details = c.details(poincare, "up", omegas, sweep=sweep_table)
    up = response.up
    for d, attractor, period in zip(details.details, up.attractor, up.period):
        assert d.sweep.agrees, d.sweep.describe()
        assert d.attractor == attractor and d.period == period
    assert "chaotic" in set(up.attractor) and not up.settled.all()
    other = dataclasses.replace(spec, solver=SolverOptions(steps_per_period=512))
    differs = Case.from_spec(other).details(poincare, "up", omegas[:1], sweep=sweep_table).details[0]
    assert not differs.sweep.agrees and "other solver options" in differs.sweep.reason
