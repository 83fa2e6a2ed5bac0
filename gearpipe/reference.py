"""Reference integration of Eq. (6a) with scipy's adaptive DOP853, independent of gearpipe's
compiled integrator: it evaluates the mesh model at every call (no coefficient table), steps
adaptively, and integrates the mean and mean square of p~ as extra states (exact quadrature of
the continuous solution, no sampling). Slow; used by the tests and the benchmarks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from .eom import GearPairParameters, eq6a_rhs
from .mesh import MeshModel


@dataclass(frozen=True)
class ReferenceRecord:
    """rms and mean of p~ over a record, with the final state and the cost."""

    rms: float
    mean: float
    final: np.ndarray
    n_evaluations: int


def _side(y) -> int:
    """Contact side a piece starting at y enters: at p~ = ±1 the velocity decides."""
    p, v = y[0], y[1]
    if abs(p - 1.0) < 1e-9:
        return 1 if v > 0 else 0
    if abs(p + 1.0) < 1e-9:
        return -1 if v < 0 else 0
    return 1 if p >= 1.0 else (-1 if p <= -1.0 else 0)


def _event(level, direction):
    e = lambda t, y: y[0] - level  # noqa: E731
    e.terminal, e.direction = True, direction
    return e


#: Ways out of each contact side: (level, direction of the crossing).
_EXITS = {1: ((1.0, -1),), 0: ((1.0, 1), (-1.0, -1)), -1: ((-1.0, 1),)}


def _piecewise(rhs, t_span, y0, rtol, atol, samples=None):
    """solve_ivp DOP853 over ``t_span`` in pieces that end where p~ (y[0]) reaches ±1, each with
    ``rhs(side)`` of its contact side, so that no adaptive step straddles the jump of a
    two-flank right-hand side at p~ = −1 (or the kink at +1). Returns (y, evaluations). With
    ``samples``, a list holding the sample times, the dense output (t, y) at the times of each
    piece is appended to it."""
    t0, t1, y, nfev = t_span[0], t_span[1], np.asarray(y0, dtype=float), 0
    while t0 < t1:
        side = _side(y)
        events = [_event(level, d) for level, d in _EXITS[side]]
        sol = solve_ivp(
            rhs(side),
            (t0, t1),
            y,
            method="DOP853",
            rtol=rtol,
            atol=atol,
            events=events,
            dense_output=samples is not None,
        )
        nfev += sol.nfev
        if samples is not None:
            times = samples[0][(samples[0] >= t0) & (samples[0] < sol.t[-1])]
            samples.append((times, sol.sol(times)) if times.size else (times, np.zeros((len(y), 0))))
        y, t0 = sol.y[:, -1], sol.t[-1]
        if sol.status == 1:  # stopped on a switch: put p~ on it (the root is found to ~1e-15)
            y = y.copy()
            y[0] = [lv for lv, _ in _EXITS[side]][[len(e) > 0 for e in sol.t_events].index(True)]
    return y, nfev


def dop853_flow(
    mesh: MeshModel,
    pair: GearPairParameters,
    omega: float,
    state,
    periods: int,
    rtol: float = 1e-12,
    nonlinear: bool = True,
) -> np.ndarray:
    """State (p~, p~') after ``periods`` excitation periods from ``state`` at phase 0, by DOP853
    split at every contact switch (as a two-flank model needs, docs/model.md §4a)."""
    rhs = lambda side: eq6a_rhs(mesh, pair, omega, nonlinear, side)  # noqa: E731
    y, _ = _piecewise(rhs, (0.0, periods * 2 * np.pi / omega), state, rtol, rtol * 1e-2)
    return y


def dop853_monodromy(
    mesh: MeshModel, pair: GearPairParameters, omega: float, state, periods: int, eps: float = 1e-5
) -> np.ndarray:
    """Monodromy matrix of the ``periods``-period map at ``state`` by central differences of
    :func:`dop853_flow` (step ``eps``; its event location leaves about 1e-7 of noise in a state,
    so the matrix is good to about 1e-2 × 1e-7/eps)."""
    columns = [
        (
            dop853_flow(mesh, pair, omega, state + eps * e, periods)
            - dop853_flow(mesh, pair, omega, state - eps * e, periods)
        )
        / (2 * eps)
        for e in np.eye(2)
    ]
    return np.column_stack(columns)


def dop853_samples(
    mesh: MeshModel,
    pair: GearPairParameters,
    omega: float,
    state,
    periods: int,
    samples_per_period: int,
    rtol: float = 1e-12,
    nonlinear: bool = True,
) -> np.ndarray:
    """p~ and p~' at ``samples_per_period`` equally spaced times of each of ``periods``
    excitation periods from ``state`` at mesh phase 0 (the first sample), by DOP853 split at
    every contact switch and read from its dense output: an independent record, shape (2, N)."""
    rhs = lambda side: eq6a_rhs(mesh, pair, omega, nonlinear, side)  # noqa: E731
    times = np.arange(periods * samples_per_period) * (2 * np.pi / (omega * samples_per_period))
    samples = [times]
    _piecewise(rhs, (0.0, periods * 2 * np.pi / omega), state, rtol, rtol * 1e-2, samples)
    return np.concatenate([y for _, y in samples[1:]], axis=1)


def dop853_record(
    mesh: MeshModel,
    pair: GearPairParameters,
    omega: float,
    state,
    periods: int,
    rtol: float = 1e-11,
    nonlinear: bool = True,
    switching: bool = False,
) -> ReferenceRecord:
    """Integrate ``periods`` excitation periods from ``state`` at mesh phase 0 with DOP853;
    with ``switching``, split at every contact switch (needed for a two-flank model)."""
    p0 = float(state[0])

    def augmented_rhs(side=None):
        fun = eq6a_rhs(mesh, pair, omega, nonlinear, side)

        def augmented(t, y):
            dp, ddp = fun(t, y[:2])
            d = y[0] - p0  # shifted, so the variance does not cancel against the mean
            return [dp, ddp, d, d * d]

        return augmented

    length = periods * 2 * np.pi / omega
    y0 = [p0, float(state[1]), 0.0, 0.0]
    if switching:
        y, nfev = _piecewise(augmented_rhs, (0.0, length), y0, rtol, rtol * 1e-2)
    else:
        sol = solve_ivp(augmented_rhs(), (0.0, length), y0, method="DOP853", rtol=rtol, atol=rtol * 1e-2)
        y, nfev = sol.y[:, -1], sol.nfev
    mean_d = y[2] / length
    rms = float(np.sqrt(max(y[3] / length - mean_d**2, 0.0)))
    return ReferenceRecord(rms, p0 + mean_d, y[:2], int(nfev))


@dataclass(frozen=True)
class ReferenceLyapunov:
    """Largest Lyapunov exponent [per unit t~] of a twin-trajectory run, with its standard
    error from block averages."""

    exponent: float
    error: float


def dop853_lyapunov(
    mesh: MeshModel,
    pair: GearPairParameters,
    omega: float,
    state,
    periods: int,
    burn_in: int = 32,
    blocks: int = 8,
    offset: float = 1e-5,
    rtol: float = 1e-11,
) -> ReferenceLyapunov:
    """Largest Lyapunov exponent from two DOP853 trajectories ``offset`` apart (Benettin).

    Both trajectories are integrated together, one period at a time; after each period the
    second is put back at distance ``offset`` from the first along their separation, and the
    logarithm of the separation's growth is recorded. The first ``burn_in`` periods (the
    separation turning into the most expanding direction) are discarded; the exponent is the
    mean growth rate over the next ``periods``, its error the spread of ``blocks`` block
    rates over sqrt(blocks). Independent of gearpipe's tangent-vector kernel: no variational
    equations, no coefficient table, adaptive steps. ``offset`` must stay well above the
    integration error (rtol × |state|): measured, 1e-7 at rtol 1e-10 is off by 1e-4 per unit
    t~ on a periodic orbit, 1e-5 at 1e-12 by 1e-6.
    """
    fun = eq6a_rhs(mesh, pair, omega)

    def twin(t, y):
        return np.concatenate([fun(t, y[:2]), fun(t, y[2:])])

    T = 2 * np.pi / omega
    x = np.asarray(state, dtype=float)
    y = np.concatenate([x, x + [offset, 0.0]])
    logs = []
    for k in range(burn_in + periods):
        sol = solve_ivp(twin, (k * T, (k + 1) * T), y, method="DOP853", rtol=rtol, atol=rtol * 1e-3)
        a, b = sol.y[:2, -1], sol.y[2:, -1]
        d = np.linalg.norm(b - a)
        logs.append(np.log(d / offset))
        y = np.concatenate([a, a + (b - a) * (offset / d)])
    rates = np.array([blk.mean() for blk in np.array_split(np.array(logs[burn_in:]), blocks)]) / T
    return ReferenceLyapunov(float(np.mean(logs[burn_in:]) / T), float(rates.std(ddof=1) / np.sqrt(blocks)))
