"""ns per RK4 step of gearpipe's sweep kernel against a plain numba RK4 of Eq. (17), same process.

The baseline harmonic case (docs/model.md §3: Tp~ = 2, ξ = 0.03, ea_1 = 0.5, ka_1 = 0.05,
λpa_1 = λga_1 = 0.01, η = 0.75), an increasing and a decreasing sweep of the default grid at
the default steps per period, every transient in full (``settle_tol`` 0: 264 periods at every
frequency), without stability: the work is then a known number of RK4 steps.

* gearpipe: :func:`gearpipe._kernels.sweep_kernel` on the coefficient table, as
  :func:`gearpipe.sweep.sweep` calls it (statistics only, no record copied out), its steps split
  at p~ = ±1 where they cross a kink (counted below); and, to show what the splitting costs, the
  same kernel with ``locate_kinks`` off (another map, the same number of steps).
* plain RK4: the obvious alternative, written here: Eq. (17) (the fundamental-harmonic model,
  Eq. (6a) with one harmonic per parameter) with the dead zone, its coefficients formed at each
  stage from cos/sin of the mesh phase advanced by a rotation per half step (cos and sin from
  libm at each stage phase are about 4x slower, ``--cos``), no table, no interpolation, no kink splitting; the same
  grid, steps, periods, record and statistics. And the same with the coefficients formed once per
  frequency at the stage phases and read by index ("tabulated": the loop of a plain RK4 at its
  leanest).

Both run in one process, interleaved, medians of several repeats (the machine is shared):
compare the ratio, not the absolute figures. Run:  python benchmarks/bench_kernel.py [--cos]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numba
import numpy as np

from gearpipe._kernels import run_periods, sweep_kernel
from gearpipe.case import Case
from gearpipe.config import load_config
from gearpipe.integrate import Discretisation, kernel_table, record_options, step_options, sweep_table
from gearpipe.options import SolverOptions

REPEAT = 7


@numba.njit(inline="always")
def _coefficients(cs, sn, w, g):
    """Damping, stiffness and right-hand side of Eq. (17) at the mesh phase θ with cos θ = cs,
    sin θ = sn; ``g`` holds the groups and cos/sin of the harmonics' phases."""
    tp, tg, xi, eta, lpa, cp, sp, lga, cg, sg, ka, ck, sk, ea, ce, se = g
    lp = 1.0 + lpa * (cs * cp - sn * sp)
    lg = 1.0 + lga * (cs * cg - sn * sg)
    inertia = lp * lp + eta * lg * lg
    s = inertia / (1.0 + eta) * (1.0 + ka * (cs * ck - sn * sk))
    return 2.0 * xi * inertia, s, tp * lp + tg * lg + w * w * ea * (cs * ce - sn * se)


@numba.njit(inline="always")
def _dead_zone(p):
    return p - min(max(p, -1.0), 1.0)


@numba.njit(inline="always")
def _rk4(p, v, h, c0, s0, q0, c1, s1, q1, c2, s2, q2):
    """One classical RK4 step of p'' + c p' + s f(p) = q with the coefficients at the step's
    start (0), middle (1) and end (2)."""
    a1 = q0 - c0 * v - s0 * _dead_zone(p)
    p2, v2 = p + 0.5 * h * v, v + 0.5 * h * a1
    a2 = q1 - c1 * v2 - s1 * _dead_zone(p2)
    p3, v3 = p + 0.5 * h * v2, v + 0.5 * h * a2
    a3 = q1 - c1 * v3 - s1 * _dead_zone(p3)
    p4, v4 = p + h * v3, v + h * a3
    a4 = q2 - c2 * v4 - s2 * _dead_zone(p4)
    return p + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4), v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)


@numba.njit
def plain_sweep(omegas, n_steps, n_transient, n_record, p0, v0, g):
    """Plain RK4 of Eq. (17) over ``omegas`` in order, each frequency from the state the previous
    one reached: n_transient + n_record periods of n_steps steps; rms of p~ over the record."""
    rms = np.empty(omegas.size)
    buf = np.empty(n_record * n_steps)
    cr, sr = math.cos(np.pi / n_steps), math.sin(np.pi / n_steps)  # the phase's half step
    p, v = p0, v0
    for iw in range(omegas.size):
        w = omegas[iw]
        h = 2.0 * np.pi / (w * n_steps)
        m = 0
        for k in range(n_transient + n_record):
            cs, sn = 1.0, 0.0
            c0, s0, q0 = _coefficients(cs, sn, w, g)
            for _ in range(n_steps):
                if k >= n_transient:
                    buf[m] = p
                    m += 1
                cs, sn = cs * cr - sn * sr, sn * cr + cs * sr
                c1, s1, q1 = _coefficients(cs, sn, w, g)
                cs, sn = cs * cr - sn * sr, sn * cr + cs * sr
                c2, s2, q2 = _coefficients(cs, sn, w, g)
                p, v = _rk4(p, v, h, c0, s0, q0, c1, s1, q1, c2, s2, q2)
                c0, s0, q0 = c2, s2, q2
        rms[iw] = np.std(buf)
    return rms, np.array([p, v])


@numba.njit
def plain_sweep_tabulated(omegas, n_steps, n_transient, n_record, p0, v0, g):
    """:func:`plain_sweep` with the coefficients of each frequency formed once, at the 2·n_steps + 1
    stage phases of a period (the last the first again, so no index wraps), and read by index."""
    rms = np.empty(omegas.size)
    buf = np.empty(n_record * n_steps)
    c, s, q = np.empty(2 * n_steps + 1), np.empty(2 * n_steps + 1), np.empty(2 * n_steps + 1)
    p, v = p0, v0
    for iw in range(omegas.size):
        w = omegas[iw]
        h = 2.0 * np.pi / (w * n_steps)
        for i in range(2 * n_steps + 1):
            theta = np.pi * i / n_steps
            c[i], s[i], q[i] = _coefficients(math.cos(theta), math.sin(theta), w, g)
        m = 0
        for k in range(n_transient + n_record):
            for j in range(n_steps):
                if k >= n_transient:
                    buf[m] = p
                    m += 1
                i = 2 * j
                p, v = _rk4(p, v, h, c[i], s[i], q[i], c[i + 1], s[i + 1], q[i + 1], c[i + 2], s[i + 2], q[i + 2])
        rms[iw] = np.std(buf)
    return rms, np.array([p, v])


@numba.njit
def plain_sweep_cos(omegas, n_steps, n_transient, n_record, p0, v0, g):
    """:func:`plain_sweep` with cos and sin of the mesh phase from libm at every stage."""
    rms = np.empty(omegas.size)
    buf = np.empty(n_record * n_steps)
    p, v = p0, v0
    for iw in range(omegas.size):
        w = omegas[iw]
        h = 2.0 * np.pi / (w * n_steps)
        m = 0
        for k in range(n_transient + n_record):
            for j in range(n_steps):
                if k >= n_transient:
                    buf[m] = p
                    m += 1
                t0 = np.pi * 2 * j / n_steps
                c0, s0, q0 = _coefficients(math.cos(t0), math.sin(t0), w, g)
                t1 = np.pi * (2 * j + 1) / n_steps
                c1, s1, q1 = _coefficients(math.cos(t1), math.sin(t1), w, g)
                t2 = np.pi * (2 * j + 2) / n_steps
                c2, s2, q2 = _coefficients(math.cos(t2), math.sin(t2), w, g)
                p, v = _rk4(p, v, h, c0, s0, q0, c1, s1, q1, c2, s2, q2)
        rms[iw] = np.std(buf)
    return rms, np.array([p, v])


def _side(p):
    """Contact state: 1 drive side (p~ ≥ 1), 0 separated, -1 back side (p~ ≤ -1)."""
    return np.where(p >= 1.0, 1, np.where(p <= -1.0, -1, 0))


def split_steps(omegas, table, step, periods, p0, v0):
    """Steps of the sweep of ``omegas`` from (p0, v0) whose ends lie in different contact states
    (the steps gearpipe splits), and the state reached, along the kernel's map."""
    n = step.n_steps
    out_p, out_v = np.empty(periods * n), np.empty(periods * n)
    p, v, count = p0, v0, 0
    for w in omegas:
        p, v, _ = run_periods(p, v, w, kernel_table(table, w), step, np.int64(periods), out_p, out_v)
        side = _side(np.append(out_p, p))  # at the start of every step, and at the end of the last
        count += int(np.count_nonzero(side[1:] != side[:-1]))
    return count, (p, v)


def groups(case) -> tuple:
    """The constants of Eq. (17) for :func:`plain_sweep` from the baseline case."""
    mesh, pair = case.mesh, case.pair
    (lp,), (lg,), (k,), (e,) = mesh.lambda_p, mesh.lambda_g, mesh.k, mesh.e
    assert mesh.mean_lambda_p == mesh.mean_lambda_g == mesh.mean_k == 1.0
    trig = [f(x.phase) for x in (lp, lg, k, e) for f in (math.cos, math.sin)]
    return (
        pair.Tp,
        pair.Tg,
        pair.xi,
        pair.eta,
        lp.amplitude,
        *trig[0:2],
        lg.amplitude,
        *trig[2:4],
        k.amplitude,
        *trig[4:6],
        e.amplitude,
        *trig[6:8],
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cos", action="store_true", help="also time the plain RK4 with libm cos at every stage")
    args = parser.parse_args()

    case = Case.from_config(load_config("config/config.yaml"), "mean_load", "Tp-2")  # the baseline
    options = SolverOptions(**{**vars(case.spec.solver), "stability": False, "settle_tol": 0.0})
    omegas = case.spec.grid.values()
    disc = Discretisation(case.mesh, case.pair, options.steps_per_period)
    (n,) = {disc.steps(w) for w in omegas}  # one step count over the grid (no low-frequency raise)
    table = disc.table(n)
    up, down = sweep_table(table, omegas), sweep_table(table, omegas[::-1])
    step, record = step_options(True, n, options), record_options(options)
    none = np.empty((0, 2, 0))
    p0 = case.pair.static_equilibrium()
    periods = options.transient_periods + options.record_periods
    steps = 2 * omegas.size * periods * n
    g = groups(case)

    def kernel(step=step):
        a = sweep_kernel(omegas, up, step, record, p0, 0.0, none)
        b = sweep_kernel(omegas[::-1], down, step, record, a.final[0], a.final[1], none)
        return a, b

    unsplit = step_options(True, n, SolverOptions(**{**vars(options), "locate_kinks": False}))

    def plain(fn=plain_sweep):
        def run():
            rms_up, final = fn(omegas, n, options.transient_periods, options.record_periods, p0, 0.0, g)
            rms_down, _ = fn(omegas[::-1], n, options.transient_periods, options.record_periods, *final, g)
            return rms_up, rms_down

        return run

    a, b = kernel()  # compiles
    rms_up, rms_down = plain()()
    # Every frequency integrated its transient and record once (no record extended: growth
    # within max_growth at the first record), so both did the same number of steps.
    assert all(np.all(x.growth <= options.max_growth) and not x.diverged.any() for x in (a, b))

    runs = {
        "gearpipe kernel": kernel,
        "plain RK4": plain(),
        "plain RK4, tabulated": plain(plain_sweep_tabulated),
        "gearpipe, kinks not split": lambda: kernel(unsplit),
    }
    runs["plain RK4, tabulated"]()
    if args.cos:
        runs["plain RK4, libm cos"] = plain(plain_sweep_cos)
        runs["plain RK4, libm cos"]()
    times = {name: [] for name in runs}
    for _ in range(REPEAT):
        for name, fn in runs.items():
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    ns = {name: statistics.median(t) / steps * 1e9 for name, t in times.items()}
    spread = {name: (min(t) / steps * 1e9, max(t) / steps * 1e9) for name, t in times.items()}

    print(
        f"baseline case, up + down sweep of {omegas.size} frequencies x {periods} periods x {n} steps "
        f"(every transient in full): {steps / 1e6:.1f} M RK4 steps; medians of {REPEAT}, interleaved"
    )
    for name in runs:
        lo, hi = spread[name]
        print(f"  {name:26s} {ns[name]:6.1f} ns/step (range {lo:.1f}-{hi:.1f})")
    for name in runs:
        if name.startswith("plain"):
            print(f"  ratio gearpipe kernel / {name}: {ns['gearpipe kernel'] / ns[name]:.2f}")
    split_up, end_up = split_steps(omegas, table, step, periods, p0, 0.0)
    split_down, end_down = split_steps(omegas[::-1], table, step, periods, *end_up)
    assert np.array_equal(end_up, a.final) and np.array_equal(end_down, b.final)  # the same steps
    split = split_up + split_down
    print(f"  gearpipe's split steps (across p~ = ±1): {split} of {steps} ({split / steps:.2%}), included")
    tab_up, tab_down = plain(plain_sweep_tabulated)()
    assert np.allclose(tab_up, rms_up, rtol=1e-9, atol=0) and np.allclose(tab_down, rms_down, rtol=1e-9, atol=0)
    worst = max(np.max(abs(x.rms - r) / r) for x, r in ((a, rms_up), (b, rms_down)))
    print(f"  rms, gearpipe against the plain RK4: worst relative difference over the grid {worst:.1e}")


if __name__ == "__main__":
    main()
