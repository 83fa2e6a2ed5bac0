"""Pseudo-arclength continuation in ω~ of periodic steady states, with their stability.

A period-n orbit is a zero of G(x, ω) = P^n_ω(x) − x, x = (p~, p~') at mesh phase 0. Along a
branch y = (x, ω) the tangent is the null vector of the 2×3 Jacobian [M − I | ∂G/∂ω] (the cross
product of its rows), so the branch is followed through folds, where ω turns back. Each point
carries its Floquet multipliers (eigenvalues of M). Bifurcations are zeros of test functions:

* a fold (real multiplier through +1): dω/ds, the ω-component of the unit tangent;
* a period doubling (real multiplier through −1): det(M + I) = (1 + μ1)(1 + μ2); the period-2n
  branch born there is followed too (branch switching along the −1 eigenvector);
* a Neimark–Sacker point needs a complex pair on the unit circle: det M − 1 with a complex
  pair. For this two-dimensional dissipative system |μ|² = det M = exp(−∫c dt) < 1, so it cannot
  occur; it is still tested.

A test function within ``test_tol`` of zero has no sign: on the period-doubled branches of a
linear (always-in-contact) stretch, a whole segment of orbits sits at one ω with a multiplier
exactly +1, and rounding there must not count as folds. A sign change between two points is
located by bisection (regula falsi) along the step, and the located point is inserted into the
branch with its mark; a sign change across a zero segment is marked at the segment's end.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ._kernels import monodromy_kernel, run_periods
from .eom import GearPairParameters
from .integrate import Discretisation
from .mesh import MeshModel
from .options import ContinuationOptions, SolverOptions
from .stability import UNIT_CIRCLE_TOL, multiplier_kind
from .status import Status

#: How a branch can end (the ``start_status`` and ``end_status`` columns).
END_STATUSES = tuple(
    s.value
    for s in (
        Status.GRID_END,
        Status.CLOSED,
        Status.MERGED,
        Status.UNBOUNDED,
        Status.STEP_TOO_SMALL,
        Status.DIVERGED,
        Status.MAX_POINTS,
        Status.PERIOD_DOUBLING,
    )
)


@dataclass
class Branch:
    """One continued branch of period-``period`` orbits.

    ``start_status`` and ``status`` say how the branch ends at its first and at its last point
    (one of ``END_STATUSES``; a switched branch starts at a ``period-doubling``).
    """

    period: int
    omega: list = field(default_factory=list)
    state: list = field(default_factory=list)
    multipliers: list = field(default_factory=list)
    stats: list = field(default_factory=list)  # rms, mean, min, max of p~ over the orbit
    bifurcations: list = field(default_factory=list)  # (index, kind, omega, corner)
    status: Status = Status.MAX_POINTS
    start_status: Status = Status.MAX_POINTS

    def to_pandas(self, branch_id: int) -> pd.DataFrame:
        mu = np.array(self.multipliers, dtype=complex).reshape(-1, 2)
        largest = mu[np.arange(len(mu)), np.argmax(np.abs(mu), axis=1)]
        stats = np.array(self.stats).reshape(-1, 4)
        marks, corners = [""] * len(self.omega), [False] * len(self.omega)
        for i, kind, _, corner in self.bifurcations:
            marks[i], corners[i] = kind, corner
        return pd.DataFrame(
            {
                "branch": branch_id,
                "period": self.period,
                "point": np.arange(len(self.omega)),
                "omega": self.omega,
                "p": [s[0] for s in self.state],
                "dp": [s[1] for s in self.state],
                "rms": stats[:, 0],
                "mean": stats[:, 1],
                "min": stats[:, 2],
                "max": stats[:, 3],
                "floquet_max": np.abs(largest),
                "floquet_kind": [multiplier_kind(complex(m)) for m in largest],
                "stable": np.abs(largest) <= 1.0 + UNIT_CIRCLE_TOL,
                "bifurcation": marks,
                "corner": corners,
                "start_status": Status(self.start_status).value,
                "end_status": Status(self.status).value,
            }
        )


@dataclass
class ContinuationResult:
    """Branches of one case: the main period-one branch and those switched onto from it.

    ``start_omega`` is the frequency the main branch was started at (None without branches).
    """

    branches: list[Branch]
    start_omega: float | None = None

    def to_pandas(self) -> pd.DataFrame:
        """Continuation table: one row per branch point (columns in docs/tables.md)."""
        if not self.branches:
            return Branch(1).to_pandas(0)
        return pd.concat([b.to_pandas(i) for i, b in enumerate(self.branches)], ignore_index=True)

    def plot(self, ax=None, **kwargs):
        """Draw the branches into ``ax`` (a new figure if None); keywords and the returned Axes as
        :func:`gearpipe.figures.plot_branches`."""
        from .figures import plot_branches

        return plot_branches(self.to_pandas(), ax, **kwargs)

    @property
    def folds(self) -> list[float]:
        return [w for b in self.branches for _, kind, w, _ in b.bifurcations if kind == "fold"]


class _Problem:
    """G(x, ω) and its Jacobian for one case, period n, on the sweep's discrete map."""

    def __init__(self, disc: Discretisation, period: int, nonlinear: bool, solver: SolverOptions):
        self.disc, self.n, self.nonlinear, self.solver = disc, period, nonlinear, solver

    def _at(self, omega):
        return self.disc.kernel_arguments(float(omega), self.nonlinear, self.solver)  # the sweep's map at ω

    def flow(self, x, omega):
        """End state, monodromy matrix and :class:`Status` (OK or DIVERGED) of the period-n map."""
        table, step = self._at(omega)
        end, M, code = monodromy_kernel(float(x[0]), float(x[1]), float(omega), table, step, self.n)
        return end, M, Status.from_kernel(code)

    def residual_jacobian(self, y, finite_differences: bool = False):
        """G, its 2×3 Jacobian, M and the status at y (DIVERGED where the map diverged on the way:
        then G, J and M are not to be used); ∂G/∂x from central differences of the period map
        instead of M when ``finite_differences`` (near grazing orbits the period map is only
        piecewise smooth, and Newton with M can fail)."""
        x, w = y[:2], y[2]
        end, M, status = self.flow(x, w)
        columns = []
        for k, scale in ((0, 1.0 + abs(x[0])), (1, 1.0 + abs(x[1])), (2, max(1.0, abs(w)))):
            if status is not Status.OK:
                break
            if k < 2 and not finite_differences:
                columns.append(M[:, k] - np.eye(2)[:, k])
                continue
            d = (1e-6 if k == 2 else 1e-7) * scale
            e = np.eye(3)[k] * d
            (plus, _, s_plus), (minus, _, s_minus) = (
                self.flow((y + e)[:2], (y + e)[2]),
                self.flow((y - e)[:2], (y - e)[2]),
            )
            status = Status.OK if s_plus is s_minus is Status.OK else Status.DIVERGED
            columns.append((plus - minus) / (2 * d) - (e[:2] / d if k < 2 else 0.0))
        if status is not Status.OK:
            return None, None, None, status
        return end - x, np.column_stack(columns), M, status

    def orbit_stats(self, x, omega):
        table, step = self._at(omega)
        out_p = np.empty(self.n * step.n_steps)
        out_v = np.empty_like(out_p)
        run_periods(float(x[0]), float(x[1]), float(omega), table, step, self.n, out_p, out_v)
        return [out_p.std(), out_p.mean(), out_p.min(), out_p.max()]


def _tangent(J, previous=None):
    t = np.cross(J[0], J[1])
    t /= np.linalg.norm(t)
    if previous is not None and np.dot(t, previous) < 0:
        t = -t
    return t


def _correct(problem: _Problem, z, c, value: float, options: ContinuationOptions, previous):
    """Newton on G(z) = 0 with the linear constraint c·z = ``value``, from ``z``, to ``options.tol``.

    Returns the point (z, unit tangent oriented along ``previous``, M) and the iterations
    taken, or None when Newton fails (or the map diverges on the way).
    """
    start = np.asarray(z, dtype=float)
    tol = options.tol

    def residual(z):
        end, _, status = problem.flow(z[:2], z[2])
        return np.append(end - z[:2], np.dot(c, z) - value) if status is Status.OK else None

    # The variational Jacobian first; else finite differences with a backtracking line search,
    # which also gets through the corners that grazing orbits put into G.
    for fd, iterations in ((False, options.newton_max_iterations), (True, options.fd_max_iterations)):
        z = start.copy()
        try:
            for it in range(1, iterations + 1):
                G, J, _, status = problem.residual_jacobian(z, fd)
                if status is not Status.OK:
                    break
                F = np.append(G, np.dot(c, z) - value)
                step = np.linalg.solve(np.vstack([J, c]), -F)
                if fd:
                    norm, r = np.linalg.norm(F), F
                    while np.linalg.norm(step) > tol:
                        r = residual(z + step)
                        if r is None or np.linalg.norm(r) < norm:
                            break
                        step = step / 2
                    if r is None:
                        break
                z = z + step
                if np.linalg.norm(step) < tol * (1 + np.linalg.norm(z)):
                    _, J, M, status = problem.residual_jacobian(z, fd)
                    if status is not Status.OK:
                        break
                    return (z, _tangent(J, previous), M), it
        except np.linalg.LinAlgError:
            pass
    return None, 0


TEST_FUNCTIONS = ("fold", "period-doubling", "neimark-sacker")


def _test(kind: str, point) -> float:
    """Test function ``kind`` at ``point`` = (y, t, M); NaN where it is not defined."""
    _, t, M = point
    if kind == "fold":
        return float(t[2])
    if kind == "period-doubling":
        return float(np.linalg.det(M + np.eye(2)))
    mu = np.linalg.eigvals(M)
    return float(np.linalg.det(M)) - 1.0 if np.iscomplex(mu).any() else np.nan


def _sign(g: float, tol: float) -> int:
    return 0 if not abs(g) > tol else (1 if g > 0 else -1)


def _locate(problem: _Problem, a, h: float, kind: str, g_a: float, g_b: float, options: ContinuationOptions):
    """Zero of test function ``kind`` on the step of arclength ``h`` from point ``a``, by
    regula falsi (Illinois) on the corrected points of the step, at most
    ``options.locate_max_iterations`` of them; returns (s, point)."""
    y, t, _ = a
    s0, s1, g0, g1 = 0.0, h, g_a, g_b
    best, side = None, 0
    for _ in range(options.locate_max_iterations):
        s = s1 - g1 * (s1 - s0) / (g1 - g0) if g1 != g0 else 0.5 * (s0 + s1)
        if not s0 < s < s1:
            s = 0.5 * (s0 + s1)
        point, _ = _correct(problem, y + s * t, t, float(np.dot(t, y)) + s, options, t)
        if point is None:
            break
        g = _test(kind, point)
        if not np.isfinite(g):
            break
        best = (s, point)
        if abs(g) < 1e-10 or s1 - s0 < 1e-8:
            break
        if (g > 0) == (g1 > 0):
            s1, g1 = s, g
            if side == -1:
                g0 /= 2
            side = -1
        else:
            s0, g0 = s, g
            if side == 1:
                g1 /= 2
            side = 1
    return best


def continue_branch(
    problem: _Problem,
    y0,
    omega_range,
    options: ContinuationOptions,
    direction: float = 1.0,
    parent: _Problem | None = None,
    tangent=None,
) -> Branch:
    """Follow the branch through ``y0`` = (p, dp, ω) until it reaches an end of ``omega_range``
    (there the point at that ω ends it) or another end (``Branch.status``).

    A branch switched onto at a period doubling (``parent`` the period-n problem, ``tangent``
    the predictor from the bifurcation point, which is not recorded again) stops where it
    merges back into a period-n orbit, at the next period doubling of the parent branch.
    """
    branch = Branch(problem.n)
    lo, hi = omega_range
    y = np.asarray(y0, dtype=float)
    _, J, M, status = problem.residual_jacobian(y)
    if status is not Status.OK:
        branch.status = Status.DIVERGED
        return branch
    t = _tangent(J) if tangent is None else np.asarray(tangent, dtype=float) / np.linalg.norm(tangent)
    if tangent is None and t[2] * direction < 0:
        t = -t
    last_sign = {}  # the last nonzero sign of each test function

    def record(point, mark="", corner=False):
        z, _, M = point
        branch.omega.append(float(z[2]))
        branch.state.append(z[:2].copy())
        branch.multipliers.append(np.linalg.eigvals(M))
        branch.stats.append(problem.orbit_stats(z[:2], z[2]))
        if mark:
            branch.bifurcations.append((len(branch.omega) - 1, mark, float(z[2]), corner))

    def advance(a, b, h):
        """Record point b reached from a by a step of length h, with the bifurcations between."""
        found = []
        for kind in TEST_FUNCTIONS:
            g_a, g_b = _test(kind, a), _test(kind, b)
            s_a, s_b = _sign(g_a, options.test_tol), _sign(g_b, options.test_tol)
            if s_b == 0:
                continue
            if kind in last_sign and last_sign[kind] != s_b:
                if s_a == 0:  # across a segment where it is zero: mark the segment's end
                    if branch.omega and not any(m[0] == len(branch.omega) - 1 for m in branch.bifurcations):
                        branch.bifurcations.append((len(branch.omega) - 1, kind, branch.omega[-1], False))
                else:
                    located = _locate(problem, a, h, kind, g_a, g_b, options)
                    if located is not None:
                        s_at, point = located
                        # A test function that jumps across zero at a corner of the computed
                        # branch (its period map is only piecewise smooth) rather than passing
                        # through it: no multiplier sits at +1 or −1 there.
                        found.append((s_at, kind, point, abs(_test(kind, point)) > options.test_tol))
            last_sign[kind] = s_b
        for _, kind, point, corner in sorted(found, key=lambda f: f[0]):
            record(point, kind, corner)
        record(b)
        return bool(found)

    a = (y, t, M)
    if tangent is None:
        record(a)
    for kind in TEST_FUNCTIONS:
        if _sign(_test(kind, a), options.test_tol):
            last_sign[kind] = _sign(_test(kind, a), options.test_tol)
    start = y.copy()
    size0 = max(1.0, float(np.linalg.norm(y[:2])))
    away, previous_gap, approach = False, None, 0
    ds = options.ds
    while True:
        if len(branch.omega) >= options.max_points:
            branch.status = Status.MAX_POINTS
            break
        y, t = a[0], a[1]
        b, iterations = _correct(problem, y + ds * t, t, float(np.dot(t, y)) + ds, options, t)
        turn = np.arccos(np.clip(np.dot(t, b[1]), -1.0, 1.0)) if b is not None else np.inf
        if b is None or (turn > options.max_turn and ds > 100 * options.ds_min):
            ds /= 2
            if ds < options.ds_min:
                branch.status = Status.STEP_TOO_SMALL
                break
            continue
        h = ds
        end = hi if b[0][2] > hi else lo if b[0][2] < lo else None
        if end is not None:  # the step leaves the grid: end on the point at its end
            if abs(y[2] - end) > 1e-12:  # (unless already there)
                f = (end - y[2]) / (b[0][2] - y[2])
                b, _ = _correct(problem, y + f * (b[0] - y), np.array([0.0, 0.0, 1.0]), end, options, t)
                if b is not None:
                    advance(a, b, f * h)
            branch.status = Status.GRID_END
            break
        if advance(a, b, h):
            ds = max(ds / 2, options.ds_min)  # small steps past a bifurcation
        elif iterations <= 3 and turn < 0.5 * options.max_turn:
            ds = min(ds * 1.3, options.ds_max * max(1.0, np.linalg.norm(b[0][:2]) / size0))
        a = b
        y = b[0]
        if np.linalg.norm(y[:2]) > options.max_amplitude:
            branch.status = Status.UNBOUNDED
            break
        if len(branch.omega) > 20 and np.linalg.norm(y - start) < 1.5 * ds:  # a closed branch: once round
            branch.status = Status.CLOSED
            break
        if parent is not None:  # back on a period-n orbit (the next period doubling): merged
            end_n, _, status = parent.flow(y[:2], y[2])
            gap = end_n - y[:2] if status is Status.OK else np.full(2, np.inf)
            size = np.linalg.norm(gap) / (1 + np.linalg.norm(y[:2]))
            # The period-n residual vanishes there, and changes direction as the branch crosses.
            crossed = previous_gap is not None and np.dot(gap, previous_gap) < 0 and size < 0.1
            if away and (size < 1e-5 or crossed):
                branch.status = Status.MERGED
                # There the doubled branch has the multiplier +1 that is the parent's −1 squared:
                # its turn at the parent's period doubling is not a fold of its own.
                branch.bifurcations = [m for m in branch.bifurcations if not (m[1] == "fold" and m[0] >= approach)]
                break
            if size > 1e-3:
                approach = len(branch.omega)
            away = away or size > 1e-3
            previous_gap = gap
    return branch


def _switch_at_period_doubling(disc, branch: Branch, index: int, nonlinear, solver, omega_range, options):
    """Start the period-2n branch born at the period doubling located at point ``index`` of ``branch``."""
    doubled = _Problem(disc, 2 * branch.period, nonlinear, solver)
    x, w = branch.state[index], branch.omega[index]
    single = _Problem(disc, branch.period, nonlinear, solver)
    _, M, status = single.flow(x, w)
    if status is not Status.OK:
        return None
    mu, vec = np.linalg.eig(M)
    v = np.real(vec[:, np.argmin(np.abs(mu + 1))])
    v /= np.linalg.norm(v)

    def single_gap(x2, w2):
        """|P^n(x2) − x2| relative to 1 + |x2| (inf where the map diverges)."""
        end, _, status = single.flow(x2, w2)
        return np.linalg.norm(end - x2) / (1 + np.linalg.norm(x2)) if status is Status.OK else np.inf

    def distinct(child):  # a branch of true period 2n, not the period-n one traced twice
        if child is None or len(child.omega) < 4:
            return False
        return max(single_gap(x2, w2) for x2, w2 in zip(child.state, child.omega)) > 1e-3

    # At the located bifurcation point the period-2n branch crosses the period-n one along the
    # −1 eigenvector: a predictor along it lands on the new branch.
    for sign in (1.0, -1.0):
        child = continue_branch(
            doubled, np.append(x, w), omega_range, options, parent=single, tangent=np.append(sign * v, 0.0)
        )
        if distinct(child):
            child.start_status = Status.PERIOD_DOUBLING
            return child
    # Else a period-2n orbit at the same ω, from off the period-n one.
    for eps in (0.05, -0.05, 0.2, -0.2):
        guess = _period_orbit_at(doubled, x + eps * v, w, options.switch_max_iterations)
        if guess is None:
            continue
        end, _, status = single.flow(guess, w)
        if status is not Status.OK or np.linalg.norm(end - guess) < 1e-4:  # the period-n orbit itself
            continue
        child = continue_branch(doubled, np.append(guess, w), omega_range, options, direction=1.0, parent=single)
        if distinct(child):
            child.start_status = Status.PERIOD_DOUBLING
            return child
    return None


def _period_orbit_at(problem: _Problem, guess, omega: float, iterations: int):
    """A fixed point of ``problem``'s map at fixed ω after ``iterations`` Newton steps from
    ``guess`` (to 1e-8), or None (not converged, diverged or singular)."""
    try:
        for _ in range(iterations):
            end, M, status = problem.flow(guess, omega)
            if status is not Status.OK:
                return None
            guess = guess + np.linalg.solve(M - np.eye(2), -(end - guess))
        end, _, status = problem.flow(guess, omega)
    except np.linalg.LinAlgError:
        return None
    return guess if status is Status.OK and np.linalg.norm(end - guess) <= 1e-8 else None


def continue_case(
    mesh: MeshModel,
    pair: GearPairParameters,
    omega: float,
    state,
    omega_range: tuple[float, float],
    options: ContinuationOptions = ContinuationOptions(),
    solver: SolverOptions = SolverOptions(),
    *,
    nonlinear: bool = True,
    discretisation: Discretisation | None = None,
) -> ContinuationResult:
    """Period-one branch through the period-one state ``state`` at ``omega``, followed both
    ways across ``omega_range``, and the period-doubled branches switched onto from it.
    ``solver`` (its ``steps_per_period``, ``divergence_limit`` and ``locate_kinks``) defines the
    discrete map as for the sweep; ``discretisation`` is the case's (built when not given)."""
    disc = discretisation or Discretisation(mesh, pair, solver.steps_per_period)
    problem = _Problem(disc, 1, nonlinear, solver)
    y0 = np.array([state[0], state[1], omega], dtype=float)
    down = continue_branch(problem, y0, omega_range, options, direction=-1.0)
    up = continue_branch(problem, y0, omega_range, options, direction=1.0)
    main = _join(down, up)
    branches = [main]
    todo = [(main, 1)]
    while todo:
        b, depth = todo.pop()
        if depth > options.max_doublings:
            continue
        for index, kind, _, _ in b.bifurcations:
            if kind == "period-doubling":
                child = _switch_at_period_doubling(disc, b, index, nonlinear, solver, omega_range, options)
                if child is not None and child.omega and not _already_followed(child, branches, options):
                    branches.append(child)
                    todo.append((child, depth + 1))
    return ContinuationResult(branches, float(omega))


def continuation_start(sweep: pd.DataFrame, poincare: pd.DataFrame) -> tuple[float, tuple[float, float]] | None:
    """Where a case's continuation starts: the lowest frequency with a period-one state on the
    increasing sweep, and that state (its first Poincaré point), from the case's ``sweep`` and
    ``poincare`` tables; None when the increasing sweep has no period-one state."""
    start = sweep[(sweep["direction"] == "up") & (sweep["period"] == 1)].sort_values("omega")
    if start.empty:
        return None
    w = float(start["omega"].iloc[0])
    row = poincare[(abs(poincare["omega"] - w) < 1e-9) & (poincare["direction"] == "up") & (poincare["point"] == 0)]
    return w, (float(row["p"].iloc[0]), float(row["dp"].iloc[0]))


def _already_followed(child: Branch, branches: list[Branch], options: ContinuationOptions, tol: float = 1e-5) -> bool:
    """True when the start of ``child`` lies on a branch of the same period followed before
    (within half the largest step of the continuation, its resolution along a branch)."""
    y = np.append(child.state[0], child.omega[0])
    for b in branches:
        if b.period == child.period and b is not child:
            points = np.column_stack([np.array(b.state), np.array(b.omega)])
            if np.min(np.linalg.norm(points - y, axis=1)) < max(tol, 0.5 * options.ds_max):
                return True
    return False


def _join(down: Branch, up: Branch) -> Branch:
    """One branch from the two halves followed from the same start, ordered along the branch."""
    n = len(down.omega)
    joined = Branch(up.period, status=up.status, start_status=down.status)
    for name in ("omega", "state", "multipliers", "stats"):
        setattr(joined, name, getattr(down, name)[::-1][:-1] + getattr(up, name))
    joined.bifurcations = [(n - 1 - i, *mark) for i, *mark in down.bifurcations]
    joined.bifurcations += [(n - 1 + i, *mark) for i, *mark in up.bifurcations]
    joined.bifurcations.sort(key=lambda m: m[0])
    return joined
