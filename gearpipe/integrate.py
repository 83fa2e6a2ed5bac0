"""Compiled fixed-step integrator for Eq. (6a) on tabulated coefficients.

The integrator takes a whole number of classical Runge–Kutta (RK4) steps per excitation
period, so the RK stages fall on the same 2·n_steps mesh phases in every period. The
coefficients of Eq. (6a) are therefore tabulated once per case (:func:`coefficient_table`)
and the compiled loop does no trigonometry and never calls back into Python; any mesh model
works, because the loop only sees the table.

The dead zone makes the right-hand side continuous with a jump in its slope at p~ = ±1. A
step across such a kink loses two orders of RK4 accuracy, so a step whose end points lie in
different contact states is redone as two steps split at the crossing (located on the cubic
Hermite interpolant of the step), with the coefficients between table nodes taken from a
periodic four-point Lagrange interpolant of the table. That keeps the method fourth order
through impacts (see the convergence table of ``benchmarks/bench_sweep.py``).
"""

from __future__ import annotations

import numba
import numpy as np

from .eom import Eq6aCoefficients, GearPairParameters, eq6a_coefficients, restoring_force
from .mesh import HarmonicMeshModel, MeshModel

#: Status codes returned by the compiled kernels.
OK, DIVERGED = 0, 1
#: Extra transients a frequency gets while its recorded rms keeps growing.
MAX_EXTENSIONS = 3


def coefficient_table(mesh: MeshModel, pair: GearPairParameters, n_steps: int) -> Eq6aCoefficients:
    """Coefficients of Eq. (6a) at the 2·n_steps RK stage phases θ_k = π k / n_steps."""
    if isinstance(mesh, HarmonicMeshModel):  # a harmonic the table cannot resolve would alias silently
        mesh.check_resolution(n_steps)
    c = eq6a_coefficients(mesh, pair, np.pi * np.arange(2 * n_steps) / n_steps)
    return Eq6aCoefficients(*(np.ascontiguousarray(a, dtype=np.float64) for a in (c.theta, c.damping, c.stiffness, c.load, c.d2e)))


@numba.njit(cache=True, inline="always")
def _state(p):
    """Contact state: 1 drive side, 0 separated, -1 back side."""
    if p >= 1.0:
        return 1
    if p <= -1.0:
        return -1
    return 0


@numba.njit(cache=True, inline="always")
def _lagrange(table, x):
    """Periodic four-point Lagrange interpolation of ``table`` at fractional index ``x``."""
    n = table.size
    i = int(np.floor(x))
    u = x - i
    a = table[(i - 1) % n]
    b = table[i % n]
    c = table[(i + 1) % n]
    d = table[(i + 2) % n]
    return (
        -u * (u - 1.0) * (u - 2.0) / 6.0 * a
        + (u + 1.0) * (u - 1.0) * (u - 2.0) / 2.0 * b
        - (u + 1.0) * u * (u - 2.0) / 2.0 * c
        + (u + 1.0) * u * (u - 1.0) / 6.0 * d
    )


@numba.njit(cache=True, inline="always")
def _accel_at(x, p, v, damping, stiffness, q, gap):
    """p~'' at fractional table index ``x`` (between nodes)."""
    return _lagrange(q, x) - _lagrange(damping, x) * v - _lagrange(stiffness, x) * restoring_force(p, gap)


@numba.njit(cache=True)
def _rk4_between(p, v, x0, dt, half_index_per_time, damping, stiffness, q, gap):
    """One RK4 step of length ``dt`` from fractional table index ``x0``."""
    xm = x0 + 0.5 * dt * half_index_per_time
    x1 = x0 + dt * half_index_per_time
    a1 = _accel_at(x0, p, v, damping, stiffness, q, gap)
    a2 = _accel_at(xm, p + 0.5 * dt * v, v + 0.5 * dt * a1, damping, stiffness, q, gap)
    v2 = v + 0.5 * dt * a1
    a3 = _accel_at(xm, p + 0.5 * dt * v2, v + 0.5 * dt * a2, damping, stiffness, q, gap)
    v3 = v + 0.5 * dt * a2
    a4 = _accel_at(x1, p + dt * v3, v + dt * a3, damping, stiffness, q, gap)
    v4 = v + dt * a3
    return (
        p + dt / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4),
        v + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
    )


@numba.njit(cache=True)
def _crossing_fraction(p0, v0, p1, v1, h, level):
    """Fraction τ in (0, 1) of a step where the cubic Hermite interpolant of p~ meets ``level``."""
    # Hermite cubic in τ: p(τ) = p0 h00 + h v0 h10 + p1 h01 + h v1 h11; solve by safeguarded Newton.
    lo, hi = 0.0, 1.0
    g0 = p0 - level
    tau = g0 / (g0 - (p1 - level))
    for _ in range(30):
        t2 = tau * tau
        t3 = t2 * tau
        g = (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + tau) * h * v0 + (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * h * v1 - level
        dg = (6 * t2 - 6 * tau) * p0 + (3 * t2 - 4 * tau + 1) * h * v0 + (-6 * t2 + 6 * tau) * p1 + (3 * t2 - 2 * tau) * h * v1
        if (g < 0.0) == (g0 < 0.0):
            lo = tau
        else:
            hi = tau
        step = g / dg if dg != 0.0 else 0.0
        new = tau - step
        if not (lo < new < hi):
            new = 0.5 * (lo + hi)
        if abs(new - tau) < 1e-14:
            return new
        tau = new
    return tau


@numba.njit(cache=True, inline="always")
def _rk4_on_nodes(p, v, i0, i1, i2, h, damping, stiffness, q, gap):
    """One RK4 step of length ``h`` whose stages fall on table nodes i0, i1 (midpoint), i2."""
    a1 = q[i0] - damping[i0] * v - stiffness[i0] * restoring_force(p, gap)
    v2 = v + 0.5 * h * a1
    a2 = q[i1] - damping[i1] * v2 - stiffness[i1] * restoring_force(p + 0.5 * h * v, gap)
    v3 = v + 0.5 * h * a2
    a3 = q[i1] - damping[i1] * v3 - stiffness[i1] * restoring_force(p + 0.5 * h * v2, gap)
    v4 = v + h * a3
    a4 = q[i2] - damping[i2] * v4 - stiffness[i2] * restoring_force(p + h * v3, gap)
    # A single return: several return points in an inlined function cost a factor 2 here.
    return p + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4), v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)


@numba.njit(cache=True, inline="always")
def _crossed(p, pn):
    """True when a step from p~ to pn changes contact state (crosses p~ = 1 or −1)."""
    return (p >= 1.0) != (pn >= 1.0) or (p <= -1.0) != (pn <= -1.0)


@numba.njit(cache=True)
def _kink(p, v, pn, vn, h):
    """First kink crossed by a step from (p, v) to (pn, vn) of length h.

    Returns the fraction τ of the step where it is crossed, and f'(p~) on the parts before
    and after it (1 in contact, 0 in the gap).
    """
    s0 = _state(p)
    s1 = _state(pn)
    level = float(s0 if s0 != 0 else s1)
    tau = _crossing_fraction(p, v, pn, vn, h, level)
    before = 0.0 if s0 == 0 else 1.0
    after = 0.0 if (s0 != 0 and (s1 == 0 or s1 == -s0)) else 1.0
    return tau, before, after


@numba.njit(cache=True)
def _split_step(p, v, pn, vn, i0, h, damping, stiffness, q, gap):
    """Redo the step from table node ``i0`` that went from (p, v) to (pn, vn) across p~ = ±1."""
    tau = _kink(p, v, pn, vn, h)[0]
    per_time = 2.0 / h  # the table index advances by 2 per step
    pa, va = _rk4_between(p, v, float(i0), tau * h, per_time, damping, stiffness, q, gap)
    return _rk4_between(pa, va, i0 + 2.0 * tau, (1.0 - tau) * h, per_time, damping, stiffness, q, gap)


@numba.njit(cache=True)
def run_periods(p, v, omega, damping, stiffness, q, gap, n_steps, n_periods, out_p, out_v, limit, locate_kinks):
    """Integrate ``n_periods`` excitation periods from (p, v) at phase 0.

    When ``out_p``/``out_v`` have n_periods·n_steps entries, the state at the start of every
    step is stored there. Returns (p, v, status).
    """
    h = 2.0 * np.pi / (omega * n_steps)
    store = out_p.size > 0
    m = 0
    split = gap != 0.0 and locate_kinks
    for _ in range(n_periods):
        for j in range(n_steps):
            if store:
                out_p[m] = p
                out_v[m] = v
                m += 1
            i0 = 2 * j
            i2 = i0 + 2 if j + 1 < n_steps else 0
            pn, vn = _rk4_on_nodes(p, v, i0, i0 + 1, i2, h, damping, stiffness, q, gap)
            if split and _crossed(p, pn):
                pn, vn = _split_step(p, v, pn, vn, i0, h, damping, stiffness, q, gap)
            p = pn
            v = vn
        if not (abs(p) <= limit and abs(v) <= limit):  # also catches NaN
            return p, v, DIVERGED
    return p, v, OK


@numba.njit(cache=True)
def _record_stats(p, start, stop):
    """rms (mean removed), mean, min and max of p[start:stop]."""
    ref = p[start]  # shift, so the variance does not cancel against a large mean
    s1 = 0.0
    s2 = 0.0
    lo = ref
    hi = ref
    for m in range(start, stop):
        d = p[m] - ref
        s1 += d
        s2 += d * d
        lo = min(lo, p[m])
        hi = max(hi, p[m])
    n = stop - start
    mean_d = s1 / n
    return np.array([np.sqrt(max(s2 / n - mean_d * mean_d, 0.0)), ref + mean_d, lo, hi])


@numba.njit(cache=True)
def _growth(p, n_record, n_steps):
    """rms of the last quarter of the record over that of the first, when the rms grows from
    quarter to quarter (as a response growing without bound does); 1 otherwise, so that the
    irregular rms of a chaotic record is not taken for growth."""
    quarter = max(n_record // 4, 1) * n_steps
    previous = _record_stats(p, 0, quarter)[0]
    first = previous
    for k in range(1, 4):
        current = _record_stats(p, k * quarter, (k + 1) * quarter)[0]
        if not current > previous:
            return 1.0
        previous = current
    return previous / first


@numba.njit(cache=True)
def sweep_kernel(omegas, damping, stiffness, excitation, gap, p0, v0, n_steps, n_transient, n_record,
                 limit, locate_kinks, restart, max_growth):
    """Sweep ``omegas`` in order, each frequency starting from the state the previous one reached.

    ``excitation[i]`` is the tabulated right-hand side q of Eq. (6a) at ``omegas[i]``. A record
    whose rms still grows by more than ``max_growth`` is followed by another transient and
    record, up to MAX_EXTENSIONS times. When the response diverges at a frequency, the sweep
    stops there, or with ``restart`` goes on from (p0, v0) at the next frequency.

    Returns
    -------
    stats : (n_omega, 5) array
        rms (mean removed), mean, min and max of p~ over the recorded periods, and the growth
        of the rms over the record (see ``_growth``).
    section : (n_omega, n_record, 2) array
        Poincaré points (p~, p~') at the start of each recorded period.
    start : (n_omega, 2) array
        State at the start of each frequency (before its transient).
    final : (2,) array
        State reached at the end of the last frequency.
    diverged : (n_omega,) bool array
        True where the response diverged (its statistics are NaN).
    """
    nw = omegas.size
    stats = np.full((nw, 5), np.nan)
    section = np.full((nw, n_record, 2), np.nan)
    start = np.full((nw, 2), np.nan)
    buf_p = np.empty(n_record * n_steps)
    buf_v = np.empty(n_record * n_steps)
    none = np.empty(0)
    diverged = np.zeros(nw, dtype=np.bool_)
    p, v = p0, v0
    for iw in range(nw):
        w = omegas[iw]
        q = excitation[iw]
        start[iw, 0] = p
        start[iw, 1] = v
        p, v, status = run_periods(p, v, w, damping, stiffness, q, gap, n_steps, n_transient, none, none,
                                   limit, locate_kinks)
        growth = 1.0
        for attempt in range(MAX_EXTENSIONS + 1):
            if status != OK:
                break
            if attempt > 0:  # still growing: a slow transient or an instability; integrate on
                p, v, status = run_periods(p, v, w, damping, stiffness, q, gap, n_steps, n_transient, none, none,
                                           limit, locate_kinks)
                if status != OK:
                    break
            p, v, status = run_periods(p, v, w, damping, stiffness, q, gap, n_steps, n_record, buf_p, buf_v,
                                       limit, locate_kinks)
            if status == OK:
                growth = _growth(buf_p, n_record, n_steps)
                if growth <= max_growth:
                    break
        if status != OK:
            diverged[iw] = True
            if not restart:
                break
            p, v = p0, v0
            continue
        stats[iw, :4] = _record_stats(buf_p, 0, buf_p.size)
        stats[iw, 4] = growth
        for r in range(n_record):
            section[iw, r, 0] = buf_p[r * n_steps]
            section[iw, r, 1] = buf_v[r * n_steps]
    return stats, section, start, np.array([p, v]), diverged


@numba.njit(cache=True, inline="always")
def _slope(p, gap):
    """f'(p~): 0 inside the dead zone, 1 in contact (and everywhere for the LTV model)."""
    return 1.0 if (gap == 0.0 or p >= 1.0 or p <= -1.0) else 0.0


@numba.njit(cache=True, inline="always")
def _variational_rates(x, y, damping, stiffness, q, gap, slope):
    """Rates of y = (p, v, a, b, c, d): the state and Φ = [[a, b], [c, d]] with dΦ/dt = J Φ,
    J = [[0, 1], [−s f'(p), −c]]; f' is ``slope`` when it is 0 or 1, else taken at p."""
    cc = _lagrange(damping, x)
    s = _lagrange(stiffness, x)
    k = s * (slope if slope >= 0.0 else _slope(y[0], gap))
    out = np.empty(6)
    out[0] = y[1]
    out[1] = _lagrange(q, x) - cc * y[1] - s * restoring_force(y[0], gap)
    out[2] = y[4]
    out[3] = y[5]
    out[4] = -k * y[2] - cc * y[4]
    out[5] = -k * y[3] - cc * y[5]
    return out


@numba.njit(cache=True)
def _variational_rk4(y, x0, dt, per_time, damping, stiffness, q, gap, slope):
    """One RK4 step of the state and its variational equations from fractional table index x0.

    ``slope`` (0 or 1) fixes f' for a sub-step that lies on one side of a kink; −1 takes it at p.
    """
    xm = x0 + 0.5 * dt * per_time
    x1 = x0 + dt * per_time
    k1 = _variational_rates(x0, y, damping, stiffness, q, gap, slope)
    y2 = y + 0.5 * dt * k1
    k2 = _variational_rates(xm, y2, damping, stiffness, q, gap, slope)
    y3 = y + 0.5 * dt * k2
    k3 = _variational_rates(xm, y3, damping, stiffness, q, gap, slope)
    y4 = y + dt * k3
    k4 = _variational_rates(x1, y4, damping, stiffness, q, gap, slope)
    return y + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


@numba.njit(cache=True)
def _split_variational(y, yn, x0, h, per_time, damping, stiffness, q, gap):
    """Redo a variational step from y (at table index x0) whose state reached yn across a kink.

    Each part lies on one side of the kink, so it uses f' of that side.
    """
    tau, before, after = _kink(y[0], y[1], yn[0], yn[1], h)
    ya = _variational_rk4(y, x0, tau * h, per_time, damping, stiffness, q, gap, before)
    return _variational_rk4(ya, x0 + 2.0 * tau, (1.0 - tau) * h, per_time, damping, stiffness, q, gap, after)


@numba.njit(cache=True)
def monodromy_kernel(p, v, omega, damping, stiffness, q, gap, n_steps, n_periods, limit):
    """Integrate ``n_periods`` periods from (p, v) with the variational equations alongside.

    The same steps as :func:`run_periods`, including the split at p~ = ±1; the vector field is
    continuous there, so the Jacobian is simply switched (the saltation matrix is identity).
    Returns (state (2,), Φ (2, 2), status), Φ the derivative of the final state by the initial one.
    """
    h = 2.0 * np.pi / (omega * n_steps)
    per_time = 2.0 / h
    y = np.array([p, v, 1.0, 0.0, 0.0, 1.0])
    for _ in range(n_periods):
        for j in range(n_steps):
            x0 = 2.0 * j
            yn = _variational_rk4(y, x0, h, per_time, damping, stiffness, q, gap, -1.0)
            if gap != 0.0 and _crossed(y[0], yn[0]):
                yn = _split_variational(y, yn, x0, h, per_time, damping, stiffness, q, gap)
            y = yn
        if not (abs(y[0]) <= limit and abs(y[1]) <= limit):
            return y[:2].copy(), y[2:].copy().reshape(2, 2), DIVERGED
    return y[:2].copy(), y[2:].copy().reshape(2, 2), OK


@numba.njit(cache=True, inline="always")
def _tangent_rk4_on_nodes(p, v, wp, wv, i0, i1, i2, h, damping, stiffness, q, gap):
    """RK4 step of the state and one tangent vector (wp, wv) on table nodes; f' taken at p."""
    a1 = q[i0] - damping[i0] * v - stiffness[i0] * restoring_force(p, gap)
    b1 = -damping[i0] * wv - stiffness[i0] * _slope(p, gap) * wp
    p2, v2, wp2, wv2 = p + 0.5 * h * v, v + 0.5 * h * a1, wp + 0.5 * h * wv, wv + 0.5 * h * b1
    a2 = q[i1] - damping[i1] * v2 - stiffness[i1] * restoring_force(p2, gap)
    b2 = -damping[i1] * wv2 - stiffness[i1] * _slope(p2, gap) * wp2
    p3, v3, wp3, wv3 = p + 0.5 * h * v2, v + 0.5 * h * a2, wp + 0.5 * h * wv2, wv + 0.5 * h * b2
    a3 = q[i1] - damping[i1] * v3 - stiffness[i1] * restoring_force(p3, gap)
    b3 = -damping[i1] * wv3 - stiffness[i1] * _slope(p3, gap) * wp3
    p4, v4, wp4, wv4 = p + h * v3, v + h * a3, wp + h * wv3, wv + h * b3
    a4 = q[i2] - damping[i2] * v4 - stiffness[i2] * restoring_force(p4, gap)
    b4 = -damping[i2] * wv4 - stiffness[i2] * _slope(p4, gap) * wp4
    return (p + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4), v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
            wp + h / 6.0 * (wv + 2.0 * wv2 + 2.0 * wv3 + wv4), wv + h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4))  # fmt: skip


@numba.njit(cache=True)
def lyapunov_kernel(p, v, omega, damping, stiffness, q, gap, n_steps, n_periods):
    """Largest Lyapunov exponent [per unit t~] over ``n_periods`` from (p, v) at phase 0.

    A tangent vector is integrated alongside the state and renormalised once per period; the
    exponent is the mean logarithmic growth rate. Steps across a kink are split as in
    :func:`run_periods`, with f' of each side.
    """
    h = 2.0 * np.pi / (omega * n_steps)
    per_time = 2.0 / h
    wp, wv = 1.0, 0.0
    total = 0.0
    y = np.empty(6)
    yn = np.empty(6)
    for _ in range(n_periods):
        for j in range(n_steps):
            i0 = 2 * j
            i2 = i0 + 2 if j + 1 < n_steps else 0
            pn, vn, wpn, wvn = _tangent_rk4_on_nodes(p, v, wp, wv, i0, i0 + 1, i2, h, damping, stiffness, q, gap)
            if gap != 0.0 and _crossed(p, pn):
                # The tangent vector rides in the first column of Φ.
                y[0], y[1], y[2], y[3], y[4], y[5] = p, v, wp, 0.0, wv, 0.0
                yn[0], yn[1] = pn, vn
                yb = _split_variational(y, yn, float(i0), h, per_time, damping, stiffness, q, gap)
                pn, vn, wpn, wvn = yb[0], yb[1], yb[2], yb[4]
            p, v, wp, wv = pn, vn, wpn, wvn
        norm = np.sqrt(wp * wp + wv * wv)
        total += np.log(norm)
        wp /= norm
        wv /= norm
    return total / (n_periods * 2.0 * np.pi / omega)
