"""Stability of periodic steady states: shooting, monodromy matrices and Floquet multipliers.

A period-n state of Eq. (6a) is a fixed point x* of the period-nT map P^n (T = 2π/ω~). The
monodromy matrix M = dP^n/dx at x* comes from the variational equations integrated alongside
the state in compiled code (:func:`gearpipe._kernels.monodromy_kernel`); its eigenvalues are
the Floquet multipliers. The state is stable when all have modulus below 1; a real multiplier
leaving through +1 is a fold, through −1 a period doubling, a complex pair a Neimark–Sacker
point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._kernels import monodromy_kernel
from .eom import GearPairParameters
from .integrate import Discretisation, kernel_table, step_options
from .mesh import MeshModel
from .options import SolverOptions
from .status import Status

#: A multiplier counts as outside the unit circle when its modulus exceeds 1 by more than this:
#: well above the error of the computed multipliers of a converged orbit, and still far below
#: a growth the recorded periods could show (64 periods at 1 + 1e-4 grow by 0.6 %).
UNIT_CIRCLE_TOL = 1e-4


def multiplier_kind(mu: complex, tol: float = 1e-9) -> str:
    """``real-positive``, ``real-negative`` or ``complex``."""
    if abs(mu.imag) > tol * max(1.0, abs(mu)):
        return "complex"
    return "real-positive" if mu.real >= 0 else "real-negative"


@dataclass(frozen=True)
class PeriodicOrbit:
    """A periodic steady state found by shooting.

    Attributes
    ----------
    state : (2,) ndarray
        (p~, p~') on the orbit at mesh phase 0.
    period : int
        n: the orbit repeats after n excitation periods.
    monodromy : (2, 2) ndarray
        Derivative of the period-n map at ``state``.
    multipliers : (2,) complex ndarray
        Eigenvalues of ``monodromy``, largest modulus first.
    status : Status
        ``converged``, ``not-converged``, ``diverged`` or ``singular``.
    iterations : int
        Newton iterations taken.
    """

    state: np.ndarray
    period: int
    monodromy: np.ndarray
    multipliers: np.ndarray
    status: Status
    iterations: int

    @property
    def largest_multiplier(self) -> float:
        return float(abs(self.multipliers[0]))

    @property
    def kind(self) -> str:
        """Kind of the largest-modulus multiplier."""
        return multiplier_kind(complex(self.multipliers[0]))

    @property
    def stable(self) -> bool:
        """Converged with every multiplier inside the unit circle (to ``UNIT_CIRCLE_TOL``)."""
        return self.status is Status.CONVERGED and self.largest_multiplier <= 1.0 + UNIT_CIRCLE_TOL


def _period_map(disc: Discretisation, omega: float, periods: int, nonlinear: bool, options: SolverOptions):
    """The sweep's map over ``periods`` periods at ``omega``: a function of the state that
    returns the end state, the monodromy matrix and the status (the map's tables built once)."""
    n, table = disc.at(omega)
    kt, step = kernel_table(table, omega), step_options(nonlinear, n, options)

    def flow(state):
        x, M, code = monodromy_kernel(float(state[0]), float(state[1]), omega, kt, step, periods)
        return x, M, Status.from_kernel(code)

    return flow


def linear_periodic_state(disc: Discretisation, omega: float, options: SolverOptions) -> np.ndarray:
    """The state (p~, p~') at phase 0 of the periodic orbit of the LTV equation at ``omega``, on
    the sweep's map, where that orbit is stable; NaN where it is not.

    The map of one period of a linear equation is affine, P(x) = M x + P(0) (M the monodromy
    matrix), so the orbit is x* = (I − M)⁻¹ P(0): one period with the variational equations,
    where a transient would take tens or hundreds of periods to come as close.
    """
    offset, M, status = _period_map(disc, omega, 1, False, options)(np.zeros(2))
    if status is not Status.OK or not np.all(np.isfinite(M)) or not np.abs(np.linalg.eigvals(M)).max() < 1.0:
        return np.full(2, np.nan)
    return np.linalg.solve(np.eye(2) - M, offset)


def _fd_jacobian(flow, x, end):
    """Forward differences of the period-n map ``flow`` at x (``end`` its image): a Newton
    Jacobian that does not rely on the variational equations."""
    J = np.empty((2, 2))
    for k in range(2):
        dx = 1e-7 * (1.0 + abs(x[k]))
        y = x.copy()
        y[k] += dx
        moved, _, status = flow(y)
        if status is not Status.OK:
            return None
        J[:, k] = (moved - end) / dx
    return J


def _newton(flow, x, options: SolverOptions, finite_differences: bool):
    """Newton on P^n(x) − x for the period-n map ``flow``; returns (x, status, iterations)."""
    for it in range(1, options.newton_max_iterations + 1):
        end, M, status = flow(x)
        if status is not Status.OK:
            return x, Status.DIVERGED, it
        if finite_differences:
            M = _fd_jacobian(flow, x, end)
            if M is None:
                return x, Status.DIVERGED, it
        try:
            step = np.linalg.solve(M - np.eye(2), -(end - x))
        except np.linalg.LinAlgError:  # a multiplier exactly 1: a fold of the period-n map
            return x, Status.SINGULAR, it
        if not np.all(np.isfinite(step)):
            return x, Status.SINGULAR, it
        x = x + step
        if np.linalg.norm(step) <= options.newton_tol * (1.0 + np.linalg.norm(x)):
            return x, Status.CONVERGED, it
    return x, Status.NOT_CONVERGED, options.newton_max_iterations


def shoot(
    mesh: MeshModel,
    pair: GearPairParameters,
    omega: float,
    guess,
    period: int = 1,
    options: SolverOptions = SolverOptions(),
    *,
    nonlinear: bool = True,
    discretisation: Discretisation | None = None,
) -> PeriodicOrbit:
    """Newton's method on P^n(x) − x = 0 from ``guess``, with the monodromy matrix as Jacobian.

    The map is that of the sweep with ``options`` (:class:`SolverOptions`: its steps per period
    by :class:`gearpipe.integrate.Discretisation`, ``locate_kinks`` and ``divergence_limit``;
    ``discretisation`` the case's, built when not given); Newton stops at ``newton_tol`` or
    after ``newton_max_iterations``. Where it does not converge, it is rerun from ``guess``
    with a finite-difference Jacobian of the period-n map. The status is ``converged``,
    ``not-converged``, ``diverged`` or ``singular`` (M − I singular: a multiplier exactly 1,
    at a fold).
    """
    disc = discretisation or Discretisation(mesh, pair, options.steps_per_period)
    start = np.asarray(guess, dtype=float).copy()
    flow = _period_map(disc, omega, period, nonlinear, options)
    x, status, it = _newton(flow, start, options, False)
    if status is Status.NOT_CONVERGED:
        x2, status2, it2 = _newton(flow, start, options, True)
        if status2 is Status.CONVERGED:
            x, status, it = x2, status2, it + it2
    end, M, ok = flow(x)
    if ok is not Status.OK or not np.all(np.isfinite(M)):
        return PeriodicOrbit(x, period, M, np.full(2, np.nan, dtype=complex), Status.DIVERGED, it)
    mu = np.linalg.eigvals(M)
    mu = mu[np.argsort(-np.abs(mu))]
    return PeriodicOrbit(x, period, M, mu, status, it)
