"""Stability of periodic steady states: shooting, monodromy matrices and Floquet multipliers.

A period-n state of Eq. (6a) is a fixed point x* of the period-nT map P^n (T = 2π/ω~). The
monodromy matrix M = dP^n/dx at x* comes from the variational equations integrated alongside
the state in compiled code (:func:`gearpipe.integrate.monodromy_kernel`); its eigenvalues are
the Floquet multipliers. The state is stable when all have modulus below 1; a real multiplier
leaving through +1 is a fold, through −1 a period doubling, a complex pair a Neimark–Sacker
point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .eom import Eq6aCoefficients, GearPairParameters
from .integrate import OK, Discretisation, kernel_table, monodromy_kernel
from .mesh import MeshModel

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
    status : str
        ``converged``, ``not-converged`` or ``diverged``.
    iterations : int
        Newton iterations taken.
    """

    state: np.ndarray
    period: int
    monodromy: np.ndarray
    multipliers: np.ndarray
    status: str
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
        return self.status == "converged" and self.largest_multiplier < 1.0


def _flow(table: Eq6aCoefficients, omega: float, state, periods: int, n_steps: int, gap: float, limit: float,
          locate_kinks: bool):  # fmt: skip
    x, M, status = monodromy_kernel(float(state[0]), float(state[1]), omega, kernel_table(table, omega), gap, n_steps,
                                    periods, limit, locate_kinks)  # fmt: skip
    return x, M, status


def shoot(
    mesh: MeshModel,
    pair: GearPairParameters,
    omega: float,
    guess,
    period: int = 1,
    *,
    nonlinear: bool = True,
    steps_per_period: int = 256,
    tol: float = 1e-10,
    max_iterations: int = 20,
    limit: float = 1e3,
    table: Eq6aCoefficients | None = None,
    locate_kinks: bool = True,
) -> PeriodicOrbit:
    """Newton's method on P^n(x) − x = 0 from ``guess``, with the monodromy matrix as Jacobian.

    The map is that of the sweep: the steps per period of
    :class:`gearpipe.integrate.Discretisation` at ``omega`` (or ``steps_per_period`` steps
    on a given ``table`` of that many), with ``locate_kinks`` as in :class:`SolverOptions`.
    """
    if table is None:
        steps_per_period, table = Discretisation(mesh, pair, steps_per_period).at(omega)
    gap = 1.0 if nonlinear else 0.0
    x = np.asarray(guess, dtype=float).copy()
    status, it = "not-converged", 0
    for it in range(1, max_iterations + 1):
        end, M, ok = _flow(table, omega, x, period, steps_per_period, gap, limit, locate_kinks)
        if ok != OK:
            status = "diverged"
            break
        residual = end - x
        step = np.linalg.solve(M - np.eye(2), -residual)
        x = x + step
        if np.linalg.norm(step) <= tol * (1.0 + np.linalg.norm(x)):
            status = "converged"
            break
    end, M, ok = _flow(table, omega, x, period, steps_per_period, gap, limit, locate_kinks)
    mu = np.linalg.eigvals(M)
    mu = mu[np.argsort(-np.abs(mu))]
    return PeriodicOrbit(x, period, M, mu, status if ok == OK else "diverged", it)


def section_multipliers(
    mesh: MeshModel,
    pair: GearPairParameters,
    omegas: np.ndarray,
    sections: np.ndarray,
    periods: np.ndarray,
    *,
    nonlinear: bool = True,
    steps_per_period: int = 256,
    limit: float = 1e3,
    locate_kinks: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Largest Floquet multiplier modulus and its kind for each swept period-n state.

    Each state with period n ≥ 1 is refined by shooting from its first Poincaré point; states
    without a period, or whose shooting does not converge, get NaN and "".
    """
    disc = Discretisation(mesh, pair, steps_per_period)
    largest = np.full(len(omegas), np.nan)
    kind = np.full(len(omegas), "", dtype=object)
    for i, (w, n) in enumerate(zip(omegas, periods)):
        if n < 1:
            continue
        steps, table = disc.at(float(w))
        orbit = shoot(mesh, pair, float(w), sections[i, 0], int(n), nonlinear=nonlinear, steps_per_period=steps,
                      limit=limit, table=table, max_iterations=8, locate_kinks=locate_kinks)  # fmt: skip
        if orbit.status == "converged":
            largest[i], kind[i] = orbit.largest_multiplier, orbit.kind
    return largest, kind
