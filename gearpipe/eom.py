"""Equations of motion: the dimensionless NLTV and LTV gear-pair model (docs/model.md §2).

Eq. (6a), for p~ = (δ − e)/b on dimensionless time t~ = ωn t:

    p~'' + 2ξ (λp~² + η λg~²) p~' + (λp~² + η λg~²)/(1+η) · k~ · f(p~) = Tp~ λp~ + Tg~ λg~ − e~''

with the dead zone f of Eq. (7) (NLTV) or f(p~) = p~ (LTV, Eq. 8), Tg~ = η Tp~ (6g) and
e~'' = ω~² d²e~/dθ². The spur-gear case (Eq. 18) is the same equation with λp~ = λg~ = 1, which
a mesh model with no λ harmonics gives: there is no separate code for it.

The equation is written as p~'' = q(θ) − c(θ) p~' − s(θ) f(p~), and this module computes the
phase-dependent coefficients c, s and q from a mesh model; the integrators only ever see those.
With two flanks (:class:`gearpipe.mesh.TwoFlankMesh`, docs/model.md §4a) the same formulas give
a second set from the coast flank, used in back-side contact (p~ ≤ −1, NLTV only).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .mesh import MeshModel, MeshValues, flanks


def restoring_force(p, gap):
    """Restoring function f(p~): the dead zone of Eq. (7) for ``gap`` = 1, f(p~) = p~ for 0.

    Eq. (7) reads f = p~ − 1 (p~ ≥ 1), 0 (|p~| < 1), p~ + 1 (p~ ≤ −1), i.e. p~ minus its clip
    to [−1, 1]; ``gap`` = 0 removes the backlash (LTV, Eq. 8). Plain numpy on scalars or
    arrays; :mod:`gearpipe._kernels` compiles this same function for the integrator (a compiled
    function numba caches on disk, where a numba ufunc would be recompiled in every process).
    """
    return p - gap * np.minimum(np.maximum(p, -1.0), 1.0)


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
    coast : Eq6aCoefficients or None
        The same coefficients from the coast flank, for back-side contact (p~ ≤ −1); None when
        the coast flank is the drive flank.
    """

    theta: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    load: np.ndarray
    d2e: np.ndarray
    coast: Eq6aCoefficients | None = None

    @property
    def back(self) -> Eq6aCoefficients:
        """Coefficients of back-side contact: the coast flank's, or these."""
        return self if self.coast is None else self.coast

    def side(self, p: float, nonlinear: bool = True) -> Eq6aCoefficients:
        """Coefficients in force at p~: the coast flank's in back-side contact (NLTV only)."""
        return self.back if (nonlinear and p <= -1.0) else self

    def excitation(self, omega: float) -> np.ndarray:
        """Right-hand side q(θ) = Tp~ λp~ + Tg~ λg~ − ω~² d²e~/dθ² at frequency ``omega``."""
        return self.load - omega**2 * self.d2e


def _flank_coefficients(m: MeshValues, pair: GearPairParameters, coast=None) -> Eq6aCoefficients:
    """Eq. (6a) coefficients from the mesh parameters ``m`` of one flank (either flank)."""
    inertia = m.lambda_p**2 + pair.eta * m.lambda_g**2
    return Eq6aCoefficients(
        theta=m.theta,
        damping=2.0 * pair.xi * inertia,
        stiffness=inertia / (1.0 + pair.eta) * m.k,
        load=pair.Tp * m.lambda_p + pair.Tg * m.lambda_g,
        d2e=m.d2e,
        coast=coast,
    )


def eq6a_coefficients(mesh: MeshModel, pair: GearPairParameters, theta: np.ndarray) -> Eq6aCoefficients:
    """Sample the coefficients of Eq. (6a) for ``mesh`` and ``pair`` at mesh phases ``theta``
    (with those of the coast flank when ``mesh`` has two, docs/model.md §4a)."""
    theta = np.asarray(theta, dtype=float)
    drive, coast = flanks(mesh)
    back = None if coast is drive else _flank_coefficients(coast.evaluate(theta), pair)
    return _flank_coefficients(drive.evaluate(theta), pair, back)


def eq6a_rhs(mesh: MeshModel, pair: GearPairParameters, omega: float, nonlinear: bool = True, side: int | None = None):
    """Right-hand side ``fun(t, y)`` of Eq. (6a) as a first-order system y = (p~, p~').

    Evaluates the mesh model at θ = ω~ t~ on every call: slow, but independent of the
    tabulated coefficients the compiled integrator uses, so it serves as the reference for
    ``scipy.integrate.solve_ivp``. With two flanks the right-hand side jumps at p~ = −1
    (docs/model.md §4a): integrate across it with an event there, and give ``side`` (the
    contact side 1, 0 or −1 whose coefficients apply) to each piece; by default it is that of p~.
    """

    def fun(t, y):
        c = eq6a_coefficients(mesh, pair, np.array([omega * t]))
        c = c.side(y[0], nonlinear) if side is None else c.side(-1.0 if side == -1 else 1.0, nonlinear)
        f = restoring_force(y[0], 1.0 if nonlinear else 0.0)
        return np.array([y[1], c.excitation(omega)[0] - c.damping[0] * y[1] - c.stiffness[0] * f])

    return fun
