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

from ._kernels import LYAPUNOV_BLOCKS, LYAPUNOV_BURN_IN, lyapunov_kernel, monodromy_kernel, run_periods
from .eom import GearPairParameters
from .integrate import Discretisation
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
    kt, step = disc.kernel_arguments(omega, nonlinear, options)

    def flow(state):
        x, M, code = monodromy_kernel(float(state[0]), float(state[1]), omega, kt, step, periods)
        return x, M, Status.from_kernel(code)

    return flow


def linear_periodic_orbit(disc: Discretisation, omega: float, options: SolverOptions) -> PeriodicOrbit:
    """The periodic orbit of the LTV equation at ``omega`` on the sweep's map: its state
    (p~, p~') at phase 0, monodromy matrix and multipliers.

    The map of one period of a linear equation is affine, P(x) = M x + P(0) (M the monodromy
    matrix), so the orbit is x* = (I − M)⁻¹ P(0): one period with the variational equations,
    where a transient would take tens or hundreds of periods to come as close. A forced linear
    periodic equation has this one periodic state, attracting every start where it is stable
    (all |μ| < 1) and none where a multiplier lies outside the unit circle (the response
    grows without bound): it is never quasi-periodic. The status is ``converged``, or
    ``singular`` where M has a multiplier 1 (no orbit), ``diverged`` where the period failed.
    """
    offset, M, status = _period_map(disc, omega, 1, False, options)(np.zeros(2))
    nan = np.full(2, np.nan)
    if status is not Status.OK or not np.all(np.isfinite(M)):
        return PeriodicOrbit(nan, 1, M, nan.astype(complex), Status.DIVERGED, 1)
    mu = np.linalg.eigvals(M)
    mu = mu[np.argsort(-np.abs(mu))]
    try:
        x = np.linalg.solve(np.eye(2) - M, offset)
    except np.linalg.LinAlgError:
        return PeriodicOrbit(nan, 1, M, mu, Status.SINGULAR, 1)
    return PeriodicOrbit(x, 1, M, mu, Status.CONVERGED if np.all(np.isfinite(x)) else Status.SINGULAR, 1)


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


#: A record is near an orbit of period n when its last n steps of n periods each (one per orbit
#: point) all moved less than this, relative to 1 + the section's extent.
APPROACH_NEAR = 0.05
#: Periods n tried at most when looking for the orbit a record approaches, smallest step first.
APPROACH_CANDIDATES = 4
#: A record follows the linearisation of an orbit's period-n map when each of its deviations
#: from the orbit is M times the previous one to this fraction of the previous one.
LINEAR_RESIDUAL = 0.1
#: Fewest period-n steps over which a record must follow an unstable orbit's linearisation to
#: count as sitting on it (and so be let leave it).
SITTING_STEPS = 3
#: Smallest contraction of the deviation over the record that counts as an observed approach:
#: with |μ|^J ≥ 1 − this over the J period-n steps of the record, the orbit attracts too slowly
#: to tell from a torus around it (an undamped linear oscillator's free motion, say).
OBSERVABLE_APPROACH = 1e-3


@dataclass(frozen=True)
class Approach:
    """The periodic orbit a record without a period is nearest to (:func:`approached_orbit`).

    Attributes
    ----------
    orbit : PeriodicOrbit
        Found by shooting from the record's last Poincaré point; ``orbit.state`` is the orbit's
        point nearest to it.
    distance : float
        The record's last deviation from the orbit, relative to 1 + the section's extent.
    linear : bool
        The record's deviations from the orbit evolve by its monodromy matrix M
        (:func:`follows_linearisation`): the record is in the orbit's linear neighbourhood,
        approaching it if the orbit is stable, leaving it if not.
    sitting : bool
        ``linear`` over at least ``SITTING_STEPS`` period-n steps: the record has stayed in the
        orbit's linear neighbourhood throughout (a chaotic record passes near many unstable
        orbits, but follows none for long).
    attracting : bool
        The orbit is stable and the record approaches it: ``linear``, with an observable
        contraction |μ|^J over the record's J period-n steps (at least
        ``OBSERVABLE_APPROACH``), so that it approaches at the rate its multiplier predicts;
        or, for an impacting orbit whose linear neighbourhood is small, closer at every step
        (:func:`converges_to`).
    """

    orbit: PeriodicOrbit
    distance: float
    linear: bool
    attracting: bool
    sitting: bool = False


def _deviations(section: np.ndarray, orbit: PeriodicOrbit) -> np.ndarray:
    """Deviations from ``orbit`` of the section points in phase with the last one, in time
    order (every n-th point back from the last)."""
    x = np.asarray(section, dtype=float)
    return x[len(x) - 1 :: -orbit.period][::-1] - orbit.state


def follows_linearisation(section: np.ndarray, orbit: PeriodicOrbit) -> bool:
    """True when the record's deviations e_j from ``orbit`` (every n-th section point back from
    the last) evolve by its monodromy matrix, e_{j+1} = M e_j to ``LINEAR_RESIDUAL`` |e_j|.

    This tells a record in the orbit's linear neighbourhood, approaching or leaving it at the
    rate its multipliers predict, from one on another attractor nearby, which does not follow
    M from step to step.
    """
    e = _deviations(section, orbit)
    if len(e) < 2 or orbit.status is not Status.CONVERGED or not np.all(np.isfinite(orbit.monodromy)):
        return False
    residual = np.linalg.norm(e[1:] - e[:-1] @ orbit.monodromy.T, axis=1)
    return bool(np.all(residual <= LINEAR_RESIDUAL * np.linalg.norm(e[:-1], axis=1)))


def converges_to(section: np.ndarray, orbit: PeriodicOrbit, near: float) -> bool:
    """True when the record's distance from ``orbit`` (every n-th section point back from the
    last) shrinks at every one of at least ``SITTING_STEPS`` period-n steps, to a last distance
    below ``near`` and a tenth of the first: a record converging on an impacting orbit, whose
    period map is only piecewise smooth, leaves the orbit's linear neighbourhood (where
    :func:`follows_linearisation` applies) only at distances far below the period tolerance."""
    d = np.linalg.norm(_deviations(section, orbit), axis=1)
    if len(d) <= SITTING_STEPS or not orbit.stable:
        return False
    return bool(np.all(np.diff(d) < 0.0) and d[-1] < near and d[-1] < 0.1 * d[0])


def _observably_attracting(section: np.ndarray, orbit: PeriodicOrbit) -> bool:
    """The orbit is stable and contracts by at least ``OBSERVABLE_APPROACH`` over the record's
    period-n steps: a torus around a weakly stable orbit (an undamped oscillator's free motion)
    also follows M, but does not approach it within any record."""
    steps = len(_deviations(section, orbit)) - 1
    mu = orbit.largest_multiplier
    return bool(orbit.stable and mu < 1.0 and mu**steps <= 1.0 - OBSERVABLE_APPROACH)


def candidate_periods(section: np.ndarray, max_period: int, near: float = APPROACH_NEAR) -> list[int]:
    """Periods n ≤ ``max_period`` whose orbit a record may be approaching or leaving, most
    likely first.

    For each n, the largest of the last n steps x[k+n] − x[k] of the section (one per point of
    a period-n orbit): a record near such an orbit has them small, since its points then change
    little from one visit of the orbit point to the next. Those below ``near`` (relative to
    1 + the section's extent) come first, smallest step first, at most
    ``APPROACH_CANDIDATES``; then the divisors of those not yet listed: a record near an orbit
    of period m is also near a fixed point of the period-km map, and one leaving a period-one
    orbit through a multiplier near −1 has a small step only for n = 2.
    """
    x = np.asarray(section, dtype=float)
    if len(x) < 2 or not np.all(np.isfinite(x)):
        return []
    scale = 1.0 + float(np.max(np.ptp(x, axis=0)))
    steps = {}
    for n in range(1, min(max_period, len(x) // 2) + 1):
        tail = x[len(x) - 2 * n :]
        steps[n] = float(np.max(np.linalg.norm(tail[n:] - tail[:n], axis=1))) / scale
    ranked = [n for _, n in sorted((s, n) for n, s in steps.items() if s < near)][:APPROACH_CANDIDATES]
    divisors = sorted({d for n in ranked for d in range(1, n) if n % d == 0} - set(ranked))
    return ranked + divisors


def approached_orbit(
    mesh: MeshModel,
    pair: GearPairParameters,
    omega: float,
    section: np.ndarray,
    options: SolverOptions = SolverOptions(),
    *,
    nonlinear: bool = True,
    discretisation: Discretisation | None = None,
) -> Approach | None:
    """The periodic orbit a record without a Poincaré period is approaching, or None.

    For each of the record's :func:`candidate_periods`, shoot for a period-n orbit from its
    last Poincaré point (``section``: the record's points once per period, in time order). The
    first orbit found that the record approaches as its linearisation predicts is returned
    (``attracting`` true); if none does, one the record sits on (an unstable orbit it is
    leaving), else the nearest converged orbit, or None when shooting found none.
    """
    x = np.asarray(section, dtype=float)
    disc = discretisation or Discretisation(mesh, pair, options.steps_per_period)
    scale = 1.0 + float(np.max(np.ptp(x, axis=0))) if len(x) else 1.0
    nearest = None
    for n in candidate_periods(x, options.max_period):
        orbit = shoot(mesh, pair, omega, x[-1], n, options, nonlinear=nonlinear, discretisation=disc)
        if orbit.status is not Status.CONVERGED:
            continue
        distance = float(np.linalg.norm(x[-1] - orbit.state)) / scale
        linear = follows_linearisation(x, orbit)
        sitting = linear and len(_deviations(x, orbit)) > SITTING_STEPS
        attracting = (linear and _observably_attracting(x, orbit)) or converges_to(x, orbit, APPROACH_NEAR * scale)
        approach = Approach(orbit, distance, linear, attracting, sitting)
        if approach.attracting:
            return approach
        if nearest is None or (approach.sitting, -distance) > (nearest.sitting, -nearest.distance):
            nearest = approach
    return nearest


def unstable_direction(orbit: PeriodicOrbit) -> np.ndarray:
    """Unit vector along the eigenvector of the largest multiplier of ``orbit`` (its real part
    for a complex pair): the direction in which a state near an unstable orbit leaves it."""
    values, vectors = np.linalg.eig(orbit.monodromy)
    v = np.real(vectors[:, int(np.argmax(np.abs(values)))])
    if not np.linalg.norm(v) > 0:
        v = np.imag(vectors[:, int(np.argmax(np.abs(values)))])
    return v / np.linalg.norm(v)


#: A state next to an unstable orbit is pushed off it along its unstable direction by at least
#: this (relative to 1 + |x*|), and integrated until the multiplier has grown its deviation to
#: ``LEAVE_DISTANCE``, or by ``LEAVE_GROWTH`` if it is already that far (an orbit in the
#: linear regime of Eq. (6a), all in contact, is left only once the teeth separate): it is then
#: classified by where it goes.
LEAVE_PUSH = 1e-3
LEAVE_DISTANCE = 0.1
LEAVE_GROWTH = 10.0
#: Periods at most that leaving an unstable orbit may take (|μ| = 1 + UNIT_CIRCLE_TOL takes
#: 4.6e4 periods from LEAVE_PUSH to LEAVE_DISTANCE).
LEAVE_MAX_PERIODS = 100_000


def leave_orbit(
    disc: Discretisation, omega: float, orbit: PeriodicOrbit, state, nonlinear: bool, options: SolverOptions
) -> np.ndarray:
    """The state a trajectory next to the unstable ``orbit`` reaches once it has left it.

    ``state`` is where the record ended, in phase with ``orbit.state``. Its deviation from the
    orbit is taken along the orbit's unstable direction (:func:`unstable_direction`, on the
    side the deviation already has), at least ``LEAVE_PUSH``, and integrated for as many
    periods as the largest multiplier needs to grow it to ``LEAVE_DISTANCE`` (a whole number of
    orbit periods, at most ``LEAVE_MAX_PERIODS``). Returns the state at phase 0 (NaN if the
    response diverged).
    """
    x_star = np.asarray(orbit.state, dtype=float)
    scale = 1.0 + float(np.linalg.norm(x_star))
    v = unstable_direction(orbit)
    deviation = np.asarray(state, dtype=float) - x_star
    side = 1.0 if float(deviation @ v) >= 0.0 else -1.0
    size = max(float(np.linalg.norm(deviation)), LEAVE_PUSH * scale)
    mu = max(orbit.largest_multiplier, 1.0 + UNIT_CIRCLE_TOL)
    growths = np.log(max(LEAVE_DISTANCE * scale / size, LEAVE_GROWTH)) / np.log(mu)
    periods = int(min(LEAVE_MAX_PERIODS, orbit.period * max(1, int(np.ceil(growths)))))
    start = x_star + side * size * v
    none = np.empty(0)
    kt, step = disc.kernel_arguments(omega, nonlinear, options)
    p, dp, code = run_periods(float(start[0]), float(start[1]), omega, kt, step, np.int64(periods), none, none)
    return np.array([p, dp]) if Status.from_kernel(code) is Status.OK else np.full(2, np.nan)


def lyapunov_exponent(
    disc: Discretisation, omega: float, state, nonlinear: bool, options: SolverOptions
) -> tuple[float, float]:
    """Largest Lyapunov exponent [per unit t~] of the trajectory from ``state`` at phase 0 and
    its standard error: tangent vector over ``options.record_periods`` periods after a burn-in
    of ``LYAPUNOV_BURN_IN``, error from ``LYAPUNOV_BLOCKS`` block averages (docs/numerics.md)."""
    return lyapunov_kernel(
        float(state[0]),
        float(state[1]),
        omega,
        *disc.kernel_arguments(omega, nonlinear, options),
        LYAPUNOV_BURN_IN,
        options.record_periods,
        LYAPUNOV_BLOCKS,
    )


def minimal_period(
    disc: Discretisation, omega: float, orbit: PeriodicOrbit, nonlinear: bool, options: SolverOptions
) -> int:
    """The smallest m dividing ``orbit.period`` after which the orbit's own points repeat (to
    ``period_tol``): a record that approaches a period-m orbit from alternate sides (a
    multiplier of its period-m map near −1) repeats only after 2m periods on the section, and
    shooting for the 2m-periodic orbit it seems to have then finds the period-m one."""
    (kt, step), none = disc.kernel_arguments(omega, nonlinear, options), np.empty(0)
    points = [np.asarray(orbit.state, dtype=float)]
    for _ in range(orbit.period - 1):
        p, dp, code = run_periods(float(points[-1][0]), float(points[-1][1]), omega, kt, step, np.int64(1), none, none)
        if Status.from_kernel(code) is not Status.OK:
            return orbit.period
        points.append(np.array([p, dp]))
    x = np.array(points)
    threshold = options.period_tol * (1.0 + float(np.max(np.ptp(x, axis=0))))
    for m in range(1, orbit.period):
        if orbit.period % m == 0 and np.linalg.norm(x[m] - x[0]) <= threshold:
            return m
    return orbit.period
