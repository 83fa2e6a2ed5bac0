"""Speed and accuracy of gearpipe's sweep against scipy's solve_ivp (DOP853), same process.

Prints, for the baseline harmonic case (docs/model.md §6):
  1. the time of one increasing plus decreasing sweep of the default grid with gearpipe
     (median of several runs) and its RK4 steps per second, without and with the Floquet
     multipliers and Lyapunov exponents;
  2. the time of the continuation of the periodic branches of two cases over the default grid;
  3. the rms error of gearpipe (by steps per period) and of solve_ivp DOP853 (by rtol) against
     DOP853 at rtol 1e-11 on a few frequencies; then, at matched accuracy (1e-4, the accuracy
     asked of gearpipe, and tighter), the time of each, DOP853 timed on those frequencies and
     extrapolated to the grid, and their ratio;
  4. a convergence table: rms error against steps per period, with and without splitting RK
     steps at the dead-zone kinks, and for the exact (spline) mesh model of the T125 sample
     load case (its impacting period-one state at ω~ = 1.05 of the increasing sweep);
  5. the time of an increasing plus decreasing sweep of that exact-model case.

Run:  python benchmarks/bench_sweep.py          (a few minutes)
"""

from __future__ import annotations

import statistics
import time

import numpy as np
from timing import median_time

from gearpipe.case import Case
from gearpipe.config import load_config
from gearpipe.options import FrequencyGrid, SolverOptions
from gearpipe.reference import dop853_record
from gearpipe.sweep import sweep

FREQUENCIES = (0.5, 1.0, 1.5)  # 1.0 has single-sided impacts
RTOLS = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)


def exact_case(load_case="T125"):
    """Mesh model, groups and spec of an exact_mean_load case, built as the workflow does."""
    case = Case.from_config(load_config("config/config.yaml"), "exact_mean_load", f"load_case-{load_case}")
    return case.mesh, case.pair, case.spec


def main():
    case = Case.from_config(load_config("config/config.yaml"), "mean_load", "Tp-2")  # the baseline
    mesh, pair, options = case.mesh, case.pair, case.spec.solver
    omegas = FrequencyGrid().values()
    periods = options.transient_periods + options.record_periods

    def up_and_down():
        up = sweep(mesh, pair, omegas, options)
        return up, sweep(mesh, pair, omegas[::-1], options, initial=tuple(up.final), direction="down")

    up, _ = up_and_down()  # compiles
    t_gp = median_time(up_and_down)
    steps = 2 * len(omegas) * periods * options.steps_per_period
    plain = SolverOptions(**{**vars(options), "stability": False})
    full = SolverOptions(**{**vars(plain), "settle_tol": 0.0})

    def plain_sweeps(o):
        return lambda: (sweep(mesh, pair, omegas, o), sweep(mesh, pair, omegas[::-1], o))

    t_full, t_plain = median_time(plain_sweeps(full)), median_time(plain_sweeps(plain))
    print(
        f"gearpipe: up + down sweep of {len(omegas)} frequencies, {periods} periods x "
        f"{options.steps_per_period} steps each (every transient in full, settle_tol 0): {t_full:.3f} s (median "
        f"of 5); {steps / t_full / 1e6:.1f} M RK4 steps/s"
    )
    print(
        f"  transients ending once settled (settle_tol {options.settle_tol:g}): {t_plain:.3f} s "
        f"({t_plain / t_full:.2f}x)"
    )
    print(f"  and with Floquet multipliers and Lyapunov exponents (the default): {t_gp:.3f} s ({t_gp / t_full:.2f}x)")

    from gearpipe.continuation import continue_case

    for tp in (2.0, 0.2):
        c = Case.from_config(load_config("config/config.yaml"), "mean_load", f"Tp-{tp:g}")
        m, pr = c.mesh, c.pair
        first = sweep(m, pr, omegas[:1], c.spec.solver)
        t_c = median_time(
            lambda: continue_case(m, pr, omegas[0], first.section[0, 0], (omegas[0], omegas[-1])), repeat=3
        )
        res = continue_case(m, pr, omegas[0], first.section[0, 0], (omegas[0], omegas[-1]))
        print(
            f"continuation of case Tp~ = {tp:g} over the default grid: {t_c:.2f} s (median of 3), "
            f"{len(res.branches)} branches, {sum(len(b.omega) for b in res.branches)} points"
        )

    # Reference: DOP853 at rtol 1e-11 over the recorded window of each chosen frequency.
    index = [int(np.argmin(abs(omegas - w))) for w in FREQUENCIES]
    refs = [
        dop853_record(mesh, pair, omegas[i], up.section[i, 0], options.record_periods, rtol=1e-11).rms for i in index
    ]

    def worst(rms):
        return max(abs(r - ref) / ref for r, ref in zip(rms, refs))

    # gearpipe's error by steps per period (whole sweeps, so each point is reached as in use).
    gp = {}
    for n in (16, 32, 64, 128, 256):
        o = SolverOptions(steps_per_period=n, stability=False)  # rms only, like the reference
        r = sweep(mesh, pair, omegas, o)
        t = median_time(lambda: (sweep(mesh, pair, omegas, o), sweep(mesh, pair, omegas[::-1], o)), repeat=3)
        gp[n] = (worst(r.rms[index]), t)
    # DOP853's error by rtol, from the same starting states.
    dop = {
        r: worst(
            [dop853_record(mesh, pair, omegas[i], up.section[i, 0], options.record_periods, rtol=r).rms for i in index]
        )
        for r in RTOLS
    }

    print(f"\nrms error against DOP853 at rtol 1e-11, worst of omega = {FREQUENCIES}:")
    print("  gearpipe steps/period: " + ", ".join(f"{n}: {e:.1e}" for n, (e, _) in gp.items()))
    print("  DOP853 rtol:           " + ", ".join(f"{r:.0e}: {e:.1e}" for r, e in dop.items()))

    print("\nAt matched accuracy (each method at its cheapest setting that reaches the target):")
    print("  target   gearpipe setting, up+down time   DOP853 rtol, up+down time (extrapolated)   ratio")
    for target in (1e-4, 1e-6, 1e-7):
        n = next((n for n, (e, _) in gp.items() if e <= target), None)
        rtol = next((r for r, e in dop.items() if e <= target), None)
        if n is None or rtol is None:
            continue
        t = []
        for i in index:
            t0 = time.perf_counter()
            dop853_record(mesh, pair, omegas[i], up.start[i], periods, rtol=rtol)
            t.append(time.perf_counter() - t0)
        t_dop = statistics.median(t) * 2 * len(omegas)
        print(
            f"  {target:.0e}   {n:4d} steps/period, {gp[n][1]:7.3f} s        "
            f"rtol {rtol:.0e}, {t_dop:7.0f} s ({statistics.median(t):.2f} s/frequency)   {t_dop / gp[n][1]:6.0f}x"
        )

    from gearpipe.integrate import Discretisation

    # The exact model's state: its increasing sweep up to 1.05 at the default steps.
    emesh, epair, espec = exact_case()
    egrid = espec.grid.values()
    eup = sweep(emesh, epair, egrid[egrid <= 1.05 + 1e-9], espec.solver)
    estart, ew = tuple(eup.section[-1, 0]), np.array([eup.omega[-1]])

    def erun(n):
        return sweep(
            emesh,
            epair,
            ew,
            SolverOptions(steps_per_period=n, transient_periods=300, on_divergence="mark"),
            initial=estart,
        ).rms[0]

    print("\nConvergence of the rms, 300 periods: harmonic baseline at omega = 1.0 (single-sided impacts) from static")
    print(
        "equilibrium; exact model T125 at omega = 1.05 (single-sided) "
        "from its swept state; each against 4096 steps/period."
    )
    print(
        "Steps used in brackets: at omega = 1.0, 16 steps would be fewer than 16 per free oscillation (raised to 32);"
    )
    print("the exact model's 64 spline nodes must lie on step boundaries (fewer than 64 steps are raised to 64).")
    print("  steps/period   harmonic, kinks split (default)   harmonic, not split   exact model, kinks split")
    start = (pair.static_equilibrium(), 0.0)
    one = np.array([1.0])
    run = lambda n, split: sweep(
        mesh,
        pair,
        one,
        SolverOptions(steps_per_period=n, transient_periods=300, locate_kinks=split),  # noqa: E731
        initial=start,
    ).rms[0]
    exact, eexact = run(4096, True), erun(4096)
    for n in (16, 32, 64, 128, 256, 512):
        used, eused = Discretisation(mesh, pair, n).steps(1.0), Discretisation(emesh, epair, n).steps(float(ew[0]))
        print(
            f"  {n:12d}   {abs(run(n, True) - exact) / exact:25.1e} ({used:3d}) "
            f"  {abs(run(n, False) - exact) / exact:19.1e}   "
            f"{abs(erun(n) - eexact) / eexact:18.1e} ({eused:3d})"
        )
    ref = dop853_record(emesh, epair, ew[0], eup.section[-1, 0], 2).rms
    print(
        f"  exact model, default 256 steps/period, rms against DOP853 (rtol 1e-11) over the orbit: "
        f"{abs(eup.rms[-1] - ref):.1e} (rms {eup.rms[-1]:.10f})"
    )

    def exact_up_and_down():
        u = sweep(emesh, epair, egrid, espec.solver)
        return sweep(emesh, epair, egrid[::-1], espec.solver, initial=tuple(u.final), direction="down")

    t_exact = median_time(exact_up_and_down, repeat=3)
    print(
        f"\nexact model T125: up + down sweep of {len(egrid)} frequencies with stability: {t_exact:.3f} s (median of 3)"
    )


if __name__ == "__main__":
    main()
