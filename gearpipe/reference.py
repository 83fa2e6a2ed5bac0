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


def dop853_record(
    mesh: MeshModel,
    pair: GearPairParameters,
    omega: float,
    state,
    periods: int,
    rtol: float = 1e-11,
    nonlinear: bool = True,
) -> ReferenceRecord:
    """Integrate ``periods`` excitation periods from ``state`` at mesh phase 0 with DOP853."""
    fun = eq6a_rhs(mesh, pair, omega, nonlinear)
    p0 = float(state[0])

    def augmented(t, y):
        dp, ddp = fun(t, y[:2])
        d = y[0] - p0  # shifted, so the variance does not cancel against the mean
        return [dp, ddp, d, d * d]

    length = periods * 2 * np.pi / omega
    sol = solve_ivp(augmented, (0.0, length), [p0, float(state[1]), 0.0, 0.0], method="DOP853", rtol=rtol,
                    atol=rtol * 1e-2)  # fmt: skip
    mean_d = sol.y[2, -1] / length
    rms = float(np.sqrt(max(sol.y[3, -1] / length - mean_d**2, 0.0)))
    return ReferenceRecord(rms, p0 + mean_d, sol.y[:2, -1], int(sol.nfev))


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
