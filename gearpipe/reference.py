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
