"""Equations of motion: the dimensionless NLTV and LTV gear-pair model (docs/model.md §2).

Eq. (6a), for p~ = (δ − e)/b on dimensionless time t~ = ωn t:

    p~'' + 2ξ (λp~² + η λg~²) p~' + (λp~² + η λg~²)/(1+η) · k~ · f(p~) = Tp~ λp~ + Tg~ λg~ − e~''

with the dead zone f of Eq. (7) (NLTV) or f(p~) = p~ (LTV, Eq. 8), Tg~ = η Tp~ (6g) and
e~'' = ω~² d²e~/dθ². The spur-gear case (Eq. 18) is the same equation with λp~ = λg~ = 1, which
a mesh model with no λ harmonics gives: there is no separate code for it.

The equation is written as p~'' = q(θ) − c(θ) p~' − s(θ) f(p~), and this module computes the
phase-dependent coefficients c, s and q from a mesh model; the integrators only ever see those.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from .mesh import MeshModel


@numba.vectorize(["float64(float64, float64)"], cache=True)
def restoring_force(p, gap):
    """Restoring function f(p~): the dead zone of Eq. (7) for ``gap`` = 1, f(p~) = p~ for 0.

    Eq. (7) reads f = p~ − 1 (p~ ≥ 1), 0 (|p~| < 1), p~ + 1 (p~ ≤ −1), i.e. p~ minus its clip
    to [−1, 1]; ``gap`` = 0 removes the backlash (LTV, Eq. 8). A numba ufunc, so the compiled
    integrator and numpy code share this one definition.
    """
    return p - gap * min(max(p, -1.0), 1.0)


def dead_zone(p):
    """Dead-zone function f(p~) of Eq. (7); p~ in units of b, total backlash 2."""
    return restoring_force(p, 1.0)


@dataclass(frozen=True)
class GearPairParameters:
    """Dimensionless gear-pair groups of Eq. (6).

    Attributes
    ----------
    Tp : float
        Mean pinion load Tp~ (6f).
    xi : float
        Mesh damping parameter ξ (6d); with λ~ = 1 the damping ratio of the mesh is ξ(1+η).
    eta : float
        System parameter η = λgm² I_p / (λpm² I_g) (6e).
    """

    Tp: float
    xi: float
    eta: float

    @property
    def Tg(self) -> float:
        """Gear load Tg~ = η Tp~ (6g)."""
        return self.eta * self.Tp

    def static_equilibrium(self, nonlinear: bool = True) -> float:
        """Static p~ of the mean system: 1 + Tp~(1+η) with backlash, Tp~(1+η) without."""
        return (1.0 if nonlinear else 0.0) + self.Tp * (1.0 + self.eta)


@dataclass(frozen=True)
class Eq6aCoefficients:
    """Phase-dependent coefficients of Eq. (6a), p~'' = q − c p~' − s f(p~).

    Attributes
    ----------
    theta : ndarray
        Mesh phases [rad] at which the coefficients are sampled.
    damping : ndarray
        c = 2ξ (λp~² + η λg~²).
    stiffness : ndarray
        s = (λp~² + η λg~²)/(1+η) · k~.
    load : ndarray
        Tp~ λp~ + Tg~ λg~.
    d2e : ndarray
        d²e~/dθ²; the right-hand side is q = load − ω~² d2e.
    """

    theta: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    load: np.ndarray
    d2e: np.ndarray

    def excitation(self, omega: float) -> np.ndarray:
        """Right-hand side q(θ) = Tp~ λp~ + Tg~ λg~ − ω~² d²e~/dθ² at frequency ``omega``."""
        return self.load - omega**2 * self.d2e


def eq6a_coefficients(mesh: MeshModel, pair: GearPairParameters, theta: np.ndarray) -> Eq6aCoefficients:
    """Sample the coefficients of Eq. (6a) for ``mesh`` and ``pair`` at mesh phases ``theta``."""
    m = mesh.evaluate(np.asarray(theta, dtype=float))
    inertia = m.lambda_p**2 + pair.eta * m.lambda_g**2
    return Eq6aCoefficients(
        theta=m.theta,
        damping=2.0 * pair.xi * inertia,
        stiffness=inertia / (1.0 + pair.eta) * m.k,
        load=pair.Tp * m.lambda_p + pair.Tg * m.lambda_g,
        d2e=m.d2e,
    )


def eq6a_rhs(mesh: MeshModel, pair: GearPairParameters, omega: float, nonlinear: bool = True):
    """Right-hand side ``fun(t, y)`` of Eq. (6a) as a first-order system y = (p~, p~').

    Evaluates the mesh model at θ = ω~ t~ on every call: slow, but independent of the
    tabulated coefficients the compiled integrator uses, so it serves as the reference for
    ``scipy.integrate.solve_ivp``.
    """

    def fun(t, y):
        c = eq6a_coefficients(mesh, pair, np.array([omega * t]))
        f = restoring_force(y[0], 1.0 if nonlinear else 0.0)
        return np.array([y[1], c.excitation(omega)[0] - c.damping[0] * y[1] - c.stiffness[0] * f])

    return fun
