"""Compiled kernels of the fixed-step integrator (private: use :mod:`gearpipe.integrate`).

The method is described in :mod:`gearpipe.integrate`. Arguments come in named tuples (numba
compiles them as structs): the coefficients (:data:`KernelTable`, :data:`SweepTable`, built by
:func:`gearpipe.integrate.kernel_table` and :func:`gearpipe.integrate.sweep_table`), the
discrete map (:data:`StepOptions`) and the sweep's record settings (:data:`RecordOptions`).
The sweep kernel returns its arrays by name (:data:`SweepOutput`).

To add a result array to the sweep: add its name to :data:`SweepOutput` (per-frequency arrays
have the frequency as their first axis), allocate and fill it in :func:`sweep_kernel` and pass
it to the constructor there; :func:`gearpipe.sweep.sweep` carries every per-frequency field
through its reruns by name, and the new array is then ``record[name]`` there.
"""

from __future__ import annotations

import sys
from collections import namedtuple

import numba
import numpy as np

from . import eom
from .status import KERNEL_DIVERGED as DIVERGED
from .status import KERNEL_OK as OK


def _load_array_math_without_blas_probe() -> None:
    """Load numba's array-math implementations with its BLAS probe failing at once.

    The probe imports scipy.linalg (0.15 to 0.25 s of every job's start-up, a third of its first
    kernel call) only to tell whether ``np.correlate`` and ``np.convolve`` may call BLAS; no
    kernel here uses them, or any other BLAS routine, so their results do not depend on it.
    scipy.linalg stays importable for the rest of the process (the entry is removed again).
    """
    if "scipy.linalg" in sys.modules or "numba.np.arraymath" in sys.modules:
        return  # already paid for, or already decided
    sys.modules["scipy.linalg"] = None  # an import of it now raises ImportError
    try:
        import numba.np.arraymath  # noqa: F401
    except ImportError:  # another numba layout: it probes as it always did
        pass
    finally:
        del sys.modules["scipy.linalg"]


_load_array_math_without_blas_probe()

#: Extra transients a frequency gets while its recorded rms keeps growing.
MAX_EXTENSIONS = 3
#: Periods a tangent vector is integrated before the Lyapunov average starts, so that it has
#: turned into the most expanding direction (a start at (1, 0) biases short averages).
LYAPUNOV_BURN_IN = 32
#: Blocks of the Lyapunov average whose spread gives its standard error.
LYAPUNOV_BLOCKS = 8
#: f(p~) of Eq. (7)/(8), compiled from the one definition in :mod:`gearpipe.eom`.
restoring_force = numba.njit(cache=True, inline="always")(eom.restoring_force)


#: Coefficients of Eq. (6a) at one frequency as the kernels take them: damping c, stiffness s
#: and excitation q on the ``nodes`` table nodes of the drive flank, followed by those of
#: back-side contact (index + ``nodes``). One array per coefficient keeps the loops' live
#: values as few as with one flank. ``flanks`` is 1 when back-side contact takes the drive
#: flank's coefficients (both halves the same), 2 when the coast flank has its own: with 1 the
#: unsplit steps read the drive half only and pick no side.
KernelTable = namedtuple("KernelTable", ["damping", "stiffness", "q", "nodes", "flanks"])
#: The same for a run of frequencies: ``excitation[i]`` is q at the i-th.
SweepTable = namedtuple("SweepTable", ["damping", "stiffness", "excitation", "nodes", "flanks"])
#: The discrete map: ``gap`` 1 (NLTV dead zone) or 0 (LTV), ``n_steps`` RK4 steps per period,
#: |p~| or |p~'| above ``limit`` diverges, ``locate_kinks`` splits steps at p~ = ±1.
StepOptions = namedtuple("StepOptions", ["gap", "n_steps", "limit", "locate_kinks"])
#: A sweep's record at each frequency: ``transient`` periods discarded, ``periods`` recorded;
#: a record whose rms grows by more than ``max_growth`` is extended; after a divergence the
#: sweep stops, or with ``restart`` goes on from its initial state.
#: The transient ends early once the state has ``settled``: its points once per period repeat
#: with some period m ≤ ``settle_period`` to ``settle_tol`` (relative to 1 + |x|) twice over;
#: ``settle_tol`` 0 keeps every transient at its full length.
RecordOptions = namedtuple(
    "RecordOptions", ["transient", "periods", "max_growth", "restart", "settle_tol", "settle_period"]
)
#: What :func:`sweep_kernel` returns; every field but ``final`` has the frequency as first axis.
SweepOutput = namedtuple(
    "SweepOutput", ["rms", "mean", "min", "max", "growth", "section", "start", "diverged", "final"]
)


@numba.njit(cache=True, inline="always")
def _state(p):
    """Contact state: 1 drive side, 0 separated, -1 back side."""
    if p >= 1.0:
        return 1
    if p <= -1.0:
        return -1
    return 0


@numba.njit(cache=True, inline="always")
def _end_node(i0, nodes):
    """Table node at the end of the step from node ``i0``: i0 + 2, or 0 after the last step
    ((i0 + 2) mod ``nodes`` without a division, which costs tens of cycles on every stage)."""
    return i0 + 2 if i0 + 2 < nodes else 0


@numba.njit(cache=True, inline="always")
def _within(table, i0, i2, u, offset):
    """Coefficient at ``u`` half-steps into the step from table node ``i0`` to ``i2`` (its end,
    :func:`_end_node`; 0 ≤ u ≤ 2), of the flank whose values start at ``offset`` in ``table``.

    The quadratic through the values at the step's start, middle and end: it uses no node
    outside the step, so a kink of the mesh model at a step boundary does not reach in.
    """
    a = table[offset + i0]
    b = table[offset + i0 + 1]
    c = table[offset + i2]
    return 0.5 * (u - 1.0) * (u - 2.0) * a - u * (u - 2.0) * b + 0.5 * u * (u - 1.0) * c


@numba.njit(cache=True, inline="always")
def _slope(p, gap):
    """f'(p~): 0 inside the dead zone, 1 in contact (and everywhere for the LTV model)."""
    return 1.0 if (gap == 0.0 or p >= 1.0 or p <= -1.0) else 0.0


@numba.njit(cache=True, inline="always")
def _node(t, i, p, gap):
    """Damping, stiffness and excitation at table node ``i`` on the contact side of p~."""
    # Both flanks are loaded and one is picked: the loads then do not wait for p~ (a load from
    # an index that depends on p~ puts its latency on the RK stages' critical path).
    j = i + t.nodes
    back = gap != 0.0 and p <= -1.0
    c = t.damping[j] if back else t.damping[i]
    s = t.stiffness[j] if back else t.stiffness[i]
    q = t.q[j] if back else t.q[i]
    return c, s, q


#: ``side`` argument of the piecewise kernels: take the contact side from p~ at each stage.
FROM_STATE = 2


@numba.njit(cache=True, inline="always")
def _rates(p, v, a, b, c, d, i0, i2, u, t, gap, side):
    """Rates of the state (p, v) and of Φ = [[a, b], [c, d]], dΦ/dt = J Φ with
    J = [[0, 1], [−s f', −c]]. Coefficients and f' are those of contact side ``side`` (1, 0, −1:
    a piece of a split step) or, for FROM_STATE, of the side of p."""
    if side == FROM_STATE:
        side = _state(p) if gap != 0.0 else 1
    off = t.nodes if side == -1 else 0
    cc = _within(t.damping, i0, i2, u, off)
    s = _within(t.stiffness, i0, i2, u, off)
    k = s * (0.0 if side == 0 else 1.0)
    return (
        v,
        _within(t.q, i0, i2, u, off) - cc * v - s * restoring_force(p, gap),
        c,
        d,
        -k * a - cc * c,
        -k * b - cc * d,
    )


@numba.njit(cache=True)
def _piece(y, i0, u0, dt, per_time, t, gap, side):
    """One RK4 step of length ``dt`` of y = (p, v, a, b, c, d) from ``u0`` half-steps into the
    step from table node ``i0`` (``per_time`` half-steps per unit t~). Tuples, no allocation."""
    um = u0 + 0.5 * dt * per_time
    u1 = u0 + dt * per_time
    i2 = _end_node(i0, t.nodes)
    k1 = _rates(y[0], y[1], y[2], y[3], y[4], y[5], i0, i2, u0, t, gap, side)
    h2 = 0.5 * dt
    k2 = _rates(
        y[0] + h2 * k1[0],
        y[1] + h2 * k1[1],
        y[2] + h2 * k1[2],
        y[3] + h2 * k1[3],
        y[4] + h2 * k1[4],
        y[5] + h2 * k1[5],
        i0,
        i2,
        um,
        t,
        gap,
        side,
    )
    k3 = _rates(
        y[0] + h2 * k2[0],
        y[1] + h2 * k2[1],
        y[2] + h2 * k2[2],
        y[3] + h2 * k2[3],
        y[4] + h2 * k2[4],
        y[5] + h2 * k2[5],
        i0,
        i2,
        um,
        t,
        gap,
        side,
    )
    k4 = _rates(
        y[0] + dt * k3[0],
        y[1] + dt * k3[1],
        y[2] + dt * k3[2],
        y[3] + dt * k3[3],
        y[4] + dt * k3[4],
        y[5] + dt * k3[5],
        i0,
        i2,
        u1,
        t,
        gap,
        side,
    )
    w = dt / 6.0
    return (
        y[0] + w * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        y[1] + w * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        y[2] + w * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
        y[3] + w * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
        y[4] + w * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]),
        y[5] + w * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5]),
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
        g = (
            (2 * t3 - 3 * t2 + 1) * p0
            + (t3 - 2 * t2 + tau) * h * v0
            + (-2 * t3 + 3 * t2) * p1
            + (t3 - t2) * h * v1
            - level
        )
        dg = (
            (6 * t2 - 6 * tau) * p0
            + (3 * t2 - 4 * tau + 1) * h * v0
            + (-6 * t2 + 6 * tau) * p1
            + (3 * t2 - 2 * tau) * h * v1
        )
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


#: What the unsplit steps of :func:`run_periods` are compiled for, one loop each (constants, so
#: that no stage tests what is fixed for the whole run): the LTV model (f(p~) = p~), the dead
#: zone with one flank, and the dead zone with the coast flank's own coefficients.
LINEAR, ONE_FLANK, TWO_FLANKS = 0, 1, 2


@numba.njit(cache=True, inline="always")
def _acceleration(p, v, t, i, kind):
    """p~'' = q − c p~' − s f(p~) at table node ``i``, with the coefficients of the contact side
    of p~ (``kind`` as for :data:`LINEAR`): the value of ``restoring_force`` and :func:`_node`,
    operation for operation, so the map is the same to the last bit.

    With two flanks both accelerations are formed and one is picked: the pick then waits for
    p~ alone, where picking the coefficients first puts a compare and a load between p~ and each
    stage (the compiler makes a pick of loaded values a pick of addresses).
    """
    if kind == LINEAR:
        a = t.q[i] - t.damping[i] * v - t.stiffness[i] * (p + 0.0)  # p − 0·clip(p): −0.0 gives +0.0
    else:
        f = p - min(max(p, -1.0), 1.0)  # Eq. (7): one max and one min, no NaN branches
        a = t.q[i] - t.damping[i] * v - t.stiffness[i] * f
        if kind == TWO_FLANKS:
            j = i + t.nodes
            back = t.q[j] - t.damping[j] * v - t.stiffness[j] * f
            a = back if p <= -1.0 else a
    return a


@numba.njit(cache=True, inline="always")
def _rk4_on_nodes(p, v, i0, i1, i2, h, t, kind):
    """One RK4 step of length ``h`` whose stages fall on table nodes i0, i1 (midpoint), i2;
    each stage takes the coefficients of its own contact side."""
    a1 = _acceleration(p, v, t, i0, kind)
    v2 = v + 0.5 * h * a1
    p2 = p + 0.5 * h * v
    a2 = _acceleration(p2, v2, t, i1, kind)
    v3 = v + 0.5 * h * a2
    p3 = p + 0.5 * h * v2
    a3 = _acceleration(p3, v3, t, i1, kind)
    v4 = v + h * a3
    p4 = p + h * v3
    a4 = _acceleration(p4, v4, t, i2, kind)
    # A single return: several return points in an inlined function cost a factor 2 here.
    return p + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4), v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)


@numba.njit(cache=True, inline="always")
def _crossed(p, pn):
    """True when a step from p~ to pn changes contact state (crosses p~ = 1 or −1)."""
    return (p >= 1.0) != (pn >= 1.0) or (p <= -1.0) != (pn <= -1.0)


#: Pieces a split step is cut into at most: drive side, gap, back side, and a way back.
MAX_PIECES = 4


@numba.njit(cache=True, inline="always")
def _jump(y, i0, u, t, gap, before, after):
    """Jump Δa of p~'' at state y, ``u`` half-steps into the step, from contact side ``before``
    to ``after``: nonzero only across p~ = −1 when the flanks differ (docs/model.md §4a)."""
    i2 = _end_node(i0, t.nodes)
    return (
        _rates(y[0], y[1], 0.0, 0.0, 0.0, 0.0, i0, i2, u, t, gap, after)[1]
        - _rates(y[0], y[1], 0.0, 0.0, 0.0, 0.0, i0, i2, u, t, gap, before)[1]
    )


@numba.njit(cache=True)
def _split(y, yn, i0, h, t, gap):
    """Redo the step of length h from table node ``i0`` that went from y to yn (6-tuples
    (p, v, Φ)) across p~ = ±1, in pieces split at every kink crossed.

    Each piece lies on one side of a kink and uses the coefficients and f' of that side. The
    A crossing is located on the cubic Hermite interpolant of a step on the side being left.
    For the first crossing that is the unsplit step; where the field jumps, a step straddling
    the jump is only first-order accurate, so that step is redone on the side being left.

    Callers use the state only: the monodromy and Lyapunov kernels take the Jacobian of a
    split step from :func:`_split_jacobian`, which lets the split points move with the state
    as they do in the map and so holds the saltation at p~ = −1 of the two-flank model.
    """
    per_time = 2.0 / h  # the table index advances by 2 per step
    side = _state(y[0])
    u = 0.0
    rest = h
    first = True
    for _ in range(MAX_PIECES - 1):
        end = _state(yn[0])
        if end == side:
            break
        level = float(side if side != 0 else end)  # leaving contact, or entering it
        if first and level == -1.0 and _jump(y, i0, u, t, gap, side, end if side == 0 else 0) != 0.0:
            yn = _piece(y, i0, u, rest, per_time, t, gap, side)
            end = _state(yn[0])
            if end == side:
                break
            level = float(side if side != 0 else end)
        first = False
        g0 = y[0] - level
        tau = 0.0 if (g0 < 0.0) == (yn[0] - level < 0.0) else _crossing_fraction(y[0], y[1], yn[0], yn[1], rest, level)
        y = _piece(y, i0, u, tau * rest, per_time, t, gap, side)
        u += tau * rest * per_time
        rest -= tau * rest
        side = 0 if side != 0 else end
        yn = _piece(y, i0, u, rest, per_time, t, gap, side)
    return yn


@numba.njit(cache=True)
def _step_state(p, v, i0, h, t, gap):
    """State after the step of length h from table node ``i0``, split at the kinks it crosses
    (the step of :func:`run_periods` with kinks located, both flanks)."""
    y = (p, v, 0.0, 0.0, 0.0, 0.0)
    yn = _piece(y, i0, 0.0, h, 2.0 / h, t, gap, np.int64(FROM_STATE))
    if _crossed(p, yn[0]):
        yn = _split(y, yn, i0, h, t, gap)
    return yn[0], yn[1]


@numba.njit(cache=True)
def _split_jacobian(p, v, i0, h, t, gap):
    """Jacobian (J00, J01, J10, J11) of a split step's state map, by central differences.

    The split points move with the state: the variational equations integrated piece by piece
    at fixed split points miss that dependence (it cost 1.5e-5 in M on a grazing period-two
    orbit of the exact model, 1.3e-4 on steps across both kinks). Differencing the step itself
    gives the derivative of the same discrete map; split steps are few, so the four extra
    steps cost little. Where the flanks differ, the difference quotient of the two-flank step
    holds the saltation at p~ = −1 as well, so no saltation matrix is applied on top.
    """
    dp = 1e-6 * (1.0 + abs(p))
    dv = 1e-6 * (1.0 + abs(v))
    pa, va = _step_state(p + dp, v, i0, h, t, gap)
    pb, vb = _step_state(p - dp, v, i0, h, t, gap)
    pc, vc = _step_state(p, v + dv, i0, h, t, gap)
    pd, vd = _step_state(p, v - dv, i0, h, t, gap)
    return ((pa - pb) / (2.0 * dp), (pc - pd) / (2.0 * dv), (va - vb) / (2.0 * dp), (vc - vd) / (2.0 * dv))


@numba.njit(cache=True, inline="always")
def _periods(p, v, h, t, gap, n_steps, n_periods, limit, split, kind, out_p, out_v):
    """The loop of :func:`run_periods` for one ``kind`` of unsplit step (:data:`LINEAR`)."""
    store = out_p.size > 0
    m = 0
    status = OK
    for _ in range(n_periods):
        for j in range(n_steps):
            if store:
                out_p[m] = p
                out_v[m] = v
                m += 1
            i0 = 2 * j
            i2 = i0 + 2 if j + 1 < n_steps else 0
            pn, vn = _rk4_on_nodes(p, v, i0, i0 + 1, i2, h, t, kind)
            if split and _crossed(p, pn):
                y = _split((p, v, 0.0, 0.0, 0.0, 0.0), (pn, vn, 0.0, 0.0, 0.0, 0.0), i0, h, t, gap)
                pn, vn = y[0], y[1]
            p = pn
            v = vn
        if not (abs(p) <= limit and abs(v) <= limit):  # also catches NaN
            status = DIVERGED
            break
    return p, v, status


@numba.njit(cache=True)
def run_periods(p, v, omega, t, step, n_periods, out_p, out_v):
    """Integrate ``n_periods`` excitation periods from (p, v) at phase 0 with the map ``step``
    (:data:`StepOptions`).

    When ``out_p``/``out_v`` have n_periods·n_steps entries, the state at the start of every
    step is stored there. Returns (p, v, status).
    """
    gap, n_steps, limit = step.gap, step.n_steps, step.limit
    h = 2.0 * np.pi / (omega * n_steps)
    split = gap != 0.0 and step.locate_kinks
    if gap == 0.0:
        p, v, status = _periods(p, v, h, t, gap, n_steps, n_periods, limit, split, LINEAR, out_p, out_v)
    elif t.flanks == 1:
        p, v, status = _periods(p, v, h, t, gap, n_steps, n_periods, limit, split, ONE_FLANK, out_p, out_v)
    else:
        p, v, status = _periods(p, v, h, t, gap, n_steps, n_periods, limit, split, TWO_FLANKS, out_p, out_v)
    return p, v, status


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
def run_transient(p, v, omega, t, step, record):
    """The transient at one frequency: ``record.transient`` periods from (p, v), or fewer once
    the state has settled (see :data:`RecordOptions`). A period-m state has settled when each of
    its last 2m points once per period is within ``record.settle_tol`` of the point m periods
    before it; the check costs a few operations a period against the period's RK4 steps.
    Returns (p, v, status, periods integrated)."""
    none = np.empty(0)
    tol, n_max = record.settle_tol, record.settle_period
    if not tol > 0.0:
        p, v, status = run_periods(p, v, omega, t, step, record.transient, none, none)
        return p, v, status, record.transient
    ring = np.empty((n_max + 1, 2))  # the last n_max + 1 points, by period modulo n_max + 1
    matches = np.zeros(n_max + 1, dtype=np.int64)  # consecutive repeats with each period m
    for k in range(record.transient):
        p, v, status = run_periods(p, v, omega, t, step, np.int64(1), none, none)
        if status != OK:
            return p, v, status, k + 1
        ring[k % (n_max + 1), 0] = p
        ring[k % (n_max + 1), 1] = v
        scale = tol * (1.0 + max(abs(p), abs(v)))
        for m in range(1, min(n_max, k) + 1):
            q = ring[(k - m) % (n_max + 1)]
            if abs(p - q[0]) <= scale and abs(v - q[1]) <= scale:
                matches[m] += 1
                if matches[m] >= 2 * m:
                    return p, v, OK, k + 1
            else:
                matches[m] = 0
    return p, v, OK, record.transient


@numba.njit(cache=True)
def _growth(p, n_record, n_steps):
    """rms of the last part of the record over that of the first, when the rms grows from part
    to part (as a response growing without bound does); 1 otherwise, so that the irregular rms
    of a chaotic record is not taken for growth. The record of ``n_record`` periods is cut into
    min(4, n_record) parts of whole periods, all inside it."""
    parts = min(4, n_record)
    size = (n_record // parts) * n_steps
    previous = _record_stats(p, np.int64(0), size)[0]
    first = previous
    for k in range(1, parts):
        current = _record_stats(p, k * size, (k + 1) * size)[0]
        if not current > previous:
            return 1.0
        previous = current
    return previous / first


@numba.njit(cache=True)
def sweep_kernel(omegas, st, step, record, p0, v0, states):
    """Sweep ``omegas`` in order, each frequency starting from the state the previous one reached.

    ``st`` is a :data:`SweepTable`: ``st.excitation[i]`` is the tabulated right-hand side q of
    Eq. (6a) at ``omegas[i]``; ``step`` the map (:data:`StepOptions`), ``record`` the record
    (:data:`RecordOptions`). A record whose rms still grows by more than ``record.max_growth``
    is followed by another transient and record, up to MAX_EXTENSIONS times. When the response
    diverges at a frequency, the sweep stops there, or with ``record.restart`` goes on from
    (p0, v0) at the next frequency. When ``states`` has n_omega rows (shape
    (n_omega, 2, periods·n_steps)), the accepted record of each frequency, p~ and p~' at the
    start of every step, is copied into it (for the order content, docs/nvh.md); pass an array
    of no rows to keep only the statistics.

    Returns
    -------
    SweepOutput
        ``rms`` (mean removed), ``mean``, ``min``, ``max`` of p~ over the recorded periods and
        ``growth`` of the rms over the record (see ``_growth``), NaN where it diverged;
        ``section`` (n_omega, periods, 2): Poincaré points (p~, p~') at the start of each
        recorded period; ``start`` (n_omega, 2): state at the start of each frequency (before its
        transient); ``diverged``: true where the response diverged; ``final`` (2,): state
        reached at the end of the last frequency.
    """
    nw = omegas.size
    n_steps, n_record, n_transient = step.n_steps, record.periods, record.transient
    rms = np.full(nw, np.nan)
    mean = np.full(nw, np.nan)
    lo = np.full(nw, np.nan)
    hi = np.full(nw, np.nan)
    growths = np.full(nw, np.nan)
    section = np.full((nw, n_record, 2), np.nan)
    start = np.full((nw, 2), np.nan)
    buf_p = np.empty(n_record * n_steps)
    buf_v = np.empty(n_record * n_steps)
    none = np.empty(0)
    diverged = np.zeros(nw, dtype=np.bool_)
    p, v = p0, v0
    for iw in range(nw):
        w = omegas[iw]
        t = KernelTable(st.damping, st.stiffness, st.excitation[iw], st.nodes, st.flanks)
        start[iw, 0] = p
        start[iw, 1] = v
        p, v, status, _ = run_transient(p, v, w, t, step, record)
        growth = 1.0
        for attempt in range(MAX_EXTENSIONS + 1):
            if status != OK:
                break
            if attempt > 0:  # still growing: a slow transient or an instability; integrate on
                p, v, status = run_periods(p, v, w, t, step, n_transient, none, none)
                if status != OK:
                    break
            p, v, status = run_periods(p, v, w, t, step, n_record, buf_p, buf_v)
            if status == OK:
                growth = _growth(buf_p, n_record, n_steps)
                if growth <= record.max_growth:
                    break
        if status != OK:
            diverged[iw] = True
            if not record.restart:
                break
            p, v = p0, v0
            continue
        stats = _record_stats(buf_p, np.int64(0), buf_p.size)
        rms[iw], mean[iw], lo[iw], hi[iw] = stats[0], stats[1], stats[2], stats[3]
        growths[iw] = growth
        if states.shape[0] > 0:
            for j in range(buf_p.size):  # not a slice assignment: its shape check compiles string code (~2 s)
                states[iw, 0, j] = buf_p[j]
                states[iw, 1, j] = buf_v[j]
        for r in range(n_record):
            section[iw, r, 0] = buf_p[r * n_steps]
            section[iw, r, 1] = buf_v[r * n_steps]
    return SweepOutput(rms, mean, lo, hi, growths, section, start, diverged, np.array([p, v]))


@numba.njit(cache=True)
def monodromy_kernel(p, v, omega, t, step, n_periods):
    """Integrate ``n_periods`` periods from (p, v) with the variational equations alongside.

    The same steps as :func:`run_periods` with the same ``step``, so Φ is the
    derivative of the same discrete map: the RK4 step of the variational equations where a step
    is not split, the Jacobian of the step from :func:`_split_jacobian` where it is.
    Returns (state (2,), Φ (2, 2), status), Φ the derivative of the final state by the initial one.
    """
    gap, n_steps, limit = step.gap, step.n_steps, step.limit
    h = 2.0 * np.pi / (omega * n_steps)
    per_time = 2.0 / h
    split = gap != 0.0 and step.locate_kinks
    y = (p, v, 1.0, 0.0, 0.0, 1.0)
    for _ in range(n_periods):
        for j in range(n_steps):
            i0 = 2 * j
            yn = _piece(y, i0, 0.0, h, per_time, t, gap, np.int64(FROM_STATE))
            if split and _crossed(y[0], yn[0]):
                s = _split((y[0], y[1], 0.0, 0.0, 0.0, 0.0), yn, i0, h, t, gap)  # state only: Φ from the Jacobian
                j00, j01, j10, j11 = _split_jacobian(y[0], y[1], i0, h, t, gap)
                yn = (
                    s[0],
                    s[1],
                    j00 * y[2] + j01 * y[4],
                    j00 * y[3] + j01 * y[5],
                    j10 * y[2] + j11 * y[4],
                    j10 * y[3] + j11 * y[5],
                )
            y = yn
        if not (abs(y[0]) <= limit and abs(y[1]) <= limit):
            break
    state = np.array([y[0], y[1]])
    phi = np.array([[y[2], y[3]], [y[4], y[5]]])
    return state, phi, OK if (abs(y[0]) <= limit and abs(y[1]) <= limit) else DIVERGED


@numba.njit(cache=True, inline="always")
def _tangent_rk4_on_nodes(p, v, wp, wv, i0, i1, i2, h, t, gap):
    """RK4 step of the state and one tangent vector (wp, wv) on table nodes; f' and the
    coefficients of the contact side taken at each stage's p."""
    c, s, q = _node(t, i0, p, gap)
    a1 = q - c * v - s * restoring_force(p, gap)
    b1 = -c * wv - s * _slope(p, gap) * wp
    p2, v2, wp2, wv2 = p + 0.5 * h * v, v + 0.5 * h * a1, wp + 0.5 * h * wv, wv + 0.5 * h * b1
    c, s, q = _node(t, i1, p2, gap)
    a2 = q - c * v2 - s * restoring_force(p2, gap)
    b2 = -c * wv2 - s * _slope(p2, gap) * wp2
    p3, v3, wp3, wv3 = p + 0.5 * h * v2, v + 0.5 * h * a2, wp + 0.5 * h * wv2, wv + 0.5 * h * b2
    c, s, q = _node(t, i1, p3, gap)
    a3 = q - c * v3 - s * restoring_force(p3, gap)
    b3 = -c * wv3 - s * _slope(p3, gap) * wp3
    p4, v4, wp4, wv4 = p + h * v3, v + h * a3, wp + h * wv3, wv + h * b3
    c, s, q = _node(t, i2, p4, gap)
    a4 = q - c * v4 - s * restoring_force(p4, gap)
    b4 = -c * wv4 - s * _slope(p4, gap) * wp4
    return (
        p + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4),
        v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
        wp + h / 6.0 * (wv + 2.0 * wv2 + 2.0 * wv3 + wv4),
        wv + h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4),
    )


@numba.njit(cache=True)
def lyapunov_kernel(p, v, omega, t, step, n_burn, n_periods, n_blocks):
    """Largest Lyapunov exponent [per unit t~] from (p, v) at phase 0, and its standard error.

    A tangent vector, started at (1, 0), is integrated alongside the state and renormalised
    once per period. The first ``n_burn`` periods turn it into the most expanding direction
    and are discarded; the exponent is the mean logarithmic growth rate over the next
    ``n_periods``, and its standard error the spread of the rates of ``n_blocks`` consecutive
    blocks of them over sqrt(n_blocks) (NaN with fewer than two blocks). Steps are those of
    :func:`run_periods` with the same ``step`` (its ``limit`` unused). Returns (NaN, NaN) if the
    state or the tangent vector leaves the floating-point range.
    """
    gap, n_steps = step.gap, step.n_steps
    h = 2.0 * np.pi / (omega * n_steps)
    split = gap != 0.0 and step.locate_kinks
    blocks = max(1, min(n_blocks, n_periods))
    sums = np.zeros(blocks)
    counts = np.zeros(blocks)
    wp, wv = 1.0, 0.0
    for k in range(n_burn + n_periods):
        for j in range(n_steps):
            i0 = 2 * j
            i2 = i0 + 2 if j + 1 < n_steps else 0
            pn, vn, wpn, wvn = _tangent_rk4_on_nodes(p, v, wp, wv, i0, i0 + 1, i2, h, t, gap)
            if split and _crossed(p, pn):  # the tangent vector through the split step's Jacobian
                y = _split((p, v, 0.0, 0.0, 0.0, 0.0), (pn, vn, 0.0, 0.0, 0.0, 0.0), i0, h, t, gap)
                j00, j01, j10, j11 = _split_jacobian(p, v, i0, h, t, gap)
                pn, vn, wpn, wvn = y[0], y[1], j00 * wp + j01 * wv, j10 * wp + j11 * wv
            p, v, wp, wv = pn, vn, wpn, wvn
        norm = np.sqrt(wp * wp + wv * wv)
        if not (0.0 < norm < np.inf and abs(p) < np.inf and abs(v) < np.inf):
            return np.nan, np.nan
        wp /= norm
        wv /= norm
        if k >= n_burn:
            b = (k - n_burn) * blocks // n_periods
            sums[b] += np.log(norm)
            counts[b] += 1.0
    period = 2.0 * np.pi / omega
    exponent = sums.sum() / (n_periods * period)
    if blocks < 2:
        return exponent, np.nan
    rates = sums / (counts * period)
    spread = np.sqrt(np.sum((rates - rates.mean()) ** 2) / (blocks - 1))
    return exponent, spread / np.sqrt(blocks)
