"""Pseudo-arclength continuation in ω~ of periodic steady states, with their stability.

A period-n orbit is a zero of G(x, ω) = P^n_ω(x) − x, x = (p~, p~') at mesh phase 0. Along a
branch y = (x, ω) the tangent is the null vector of the 2×3 Jacobian [M − I | ∂G/∂ω] (the cross
product of its rows), so the branch is followed through folds, where ω turns back. Each point
carries its Floquet multipliers (eigenvalues of M). Between two points:

* a fold (real multiplier through +1) is where dω/ds changes sign;
* a period doubling (real multiplier through −1) is where det(M + I) changes sign; the
  period-2n branch born there is followed too (branch switching along the −1 eigenvector);
* a Neimark–Sacker point needs a complex pair on the unit circle. For this two-dimensional
  dissipative system |μ|² = det M = exp(−∫c dt) < 1, so it cannot occur; it is still tested.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .eom import GearPairParameters
from .integrate import OK, Discretisation, kernel_table, monodromy_kernel, run_periods
from .mesh import MeshModel
from .stability import multiplier_kind


@dataclass(frozen=True)
class ContinuationOptions:
    """Step control of the continuation.

    Attributes
    ----------
    ds, ds_min, ds_max : float
        Initial, smallest and largest arclength step in (p~, p~', ω~).
    max_points : int
        Points per branch at most.
    tol : float
        Newton tolerance on the corrector step.
    max_doublings : int
        Period-doubling cascades followed to this depth (1: the period-2 branches only).
    """

    ds: float = 0.02
    ds_min: float = 1e-6
    ds_max: float = 0.1
    max_points: int = 1500
    tol: float = 1e-9
    max_doublings: int = 1


@dataclass
class Branch:
    """One continued branch of period-``period`` orbits."""

    period: int
    omega: list = field(default_factory=list)
    state: list = field(default_factory=list)
    multipliers: list = field(default_factory=list)
    stats: list = field(default_factory=list)  # rms, mean, min, max of p~ over the orbit
    bifurcations: list = field(default_factory=list)  # (index, kind, omega)
    status: str = "ok"

    def to_pandas(self, branch_id: int) -> pd.DataFrame:
        mu = np.array(self.multipliers, dtype=complex).reshape(-1, 2)
        largest = mu[np.arange(len(mu)), np.argmax(np.abs(mu), axis=1)]
        stats = np.array(self.stats).reshape(-1, 4)
        marks = [""] * len(self.omega)
        for i, kind, _ in self.bifurcations:
            marks[i] = kind
        return pd.DataFrame({
            "branch": branch_id, "period": self.period, "point": np.arange(len(self.omega)),
            "omega": self.omega, "p": [s[0] for s in self.state], "dp": [s[1] for s in self.state],
            "rms": stats[:, 0], "mean": stats[:, 1], "min": stats[:, 2], "max": stats[:, 3],
            "floquet_max": np.abs(largest), "floquet_kind": [multiplier_kind(complex(m)) for m in largest],
            "stable": np.abs(largest) < 1.0, "bifurcation": marks,
        })  # fmt: skip


@dataclass
class ContinuationResult:
    """Branches of one case: the main period-one branch and those switched onto from it."""

    branches: list[Branch]

    def to_pandas(self) -> pd.DataFrame:
        """Continuation table: one row per branch point (columns in the README)."""
        if not self.branches:
            return Branch(1).to_pandas(0)
        return pd.concat([b.to_pandas(i) for i, b in enumerate(self.branches)], ignore_index=True)

    @property
    def folds(self) -> list[float]:
        return [w for b in self.branches for _, kind, w in b.bifurcations if kind == "fold"]


class _Problem:
    """G(x, ω) and its Jacobian for one case, period n."""

    def __init__(self, mesh, pair, period, nonlinear, steps, limit, locate_kinks=True):
        self.disc = Discretisation(mesh, pair, steps)  # the sweep's steps per period at each ω
        self.n, self.gap, self.limit, self.locate_kinks = period, 1.0 if nonlinear else 0.0, limit, locate_kinks

    def flow(self, x, omega):
        steps, t = self.disc.at(float(omega))
        end, M, status = monodromy_kernel(float(x[0]), float(x[1]), float(omega), kernel_table(t, omega), self.gap,
                                          steps, self.n, self.limit,
                                          self.locate_kinks)  # fmt: skip
        if status != OK:
            raise FloatingPointError("diverged")
        return end, M

    def residual_jacobian(self, y):
        x, w = y[:2], y[2]
        end, M = self.flow(x, w)
        dw = 1e-6 * max(1.0, abs(w))
        dG = (self.flow(x, w + dw)[0] - self.flow(x, w - dw)[0]) / (2 * dw)
        return end - x, np.column_stack([M - np.eye(2), dG]), M

    def orbit_stats(self, x, omega):
        steps, t = self.disc.at(float(omega))
        out_p = np.empty(self.n * steps)
        out_v = np.empty_like(out_p)
        run_periods(float(x[0]), float(x[1]), float(omega), kernel_table(t, omega), self.gap,
                    steps, self.n, out_p, out_v, self.limit, self.locate_kinks)  # fmt: skip
        return [out_p.std(), out_p.mean(), out_p.min(), out_p.max()]


def _tangent(J, previous=None):
    t = np.cross(J[0], J[1])
    t /= np.linalg.norm(t)
    if previous is not None and np.dot(t, previous) < 0:
        t = -t
    return t


def continue_branch(problem: _Problem, y0, omega_range, options: ContinuationOptions, direction: float = 1.0,
                    parent: _Problem | None = None, tangent=None) -> Branch:  # fmt: skip
    """Follow the branch through ``y0`` = (p, dp, ω) until ω leaves ``omega_range``.

    A branch switched onto at a period doubling (``parent`` the period-n problem) stops where
    it merges back into a period-n orbit, at the next period doubling of the parent branch.
    """
    branch = Branch(problem.n)
    lo, hi = omega_range
    y = np.asarray(y0, dtype=float)
    try:
        G, J, M = problem.residual_jacobian(y)
    except FloatingPointError:
        branch.status = "diverged"
        return branch
    t = _tangent(J) if tangent is None else np.asarray(tangent, dtype=float) / np.linalg.norm(tangent)
    if tangent is None and t[2] * direction < 0:
        t = -t
    ds = options.ds
    previous = None  # (tangent, det(M + I)) of the last point

    def record(y, t, M):
        nonlocal previous
        mu = np.linalg.eigvals(M)
        branch.omega.append(float(y[2]))
        branch.state.append(y[:2].copy())
        branch.multipliers.append(mu)
        branch.stats.append(problem.orbit_stats(y[:2], y[2]))
        pd_test = float(np.linalg.det(M + np.eye(2)))
        if previous is not None:
            k = len(branch.omega) - 1
            w_mid = 0.5 * (branch.omega[-1] + branch.omega[-2])
            if np.sign(t[2]) != np.sign(previous[0][2]):
                branch.bifurcations.append((k, "fold", w_mid))
            if np.sign(pd_test) != np.sign(previous[1]):
                branch.bifurcations.append((k, "period-doubling", w_mid))
            if np.iscomplex(mu).any() and np.abs(mu).max() >= 1.0:
                branch.bifurcations.append((k, "neimark-sacker", w_mid))
        previous = (t, pd_test)

    if tangent is None:
        record(y, t, M)
    start = y.copy()
    away = False
    while len(branch.omega) < options.max_points and lo <= y[2] <= hi:
        pred = y + ds * t
        z = pred.copy()
        converged = False
        try:
            for _ in range(8):
                G, J, M = problem.residual_jacobian(z)
                F = np.append(G, np.dot(t, z - pred))
                step = np.linalg.solve(np.vstack([J, t]), -F)
                z = z + step
                if np.linalg.norm(step) < options.tol * (1 + np.linalg.norm(z)):
                    converged = True
                    break
        except (FloatingPointError, np.linalg.LinAlgError):
            converged = False
        if not converged:
            ds /= 2
            if ds < options.ds_min:
                branch.status = "step-too-small"
                break
            continue
        G, J, M = problem.residual_jacobian(z)
        t = _tangent(J, t)
        y = z
        record(y, t, M)
        if len(branch.omega) > 20 and np.linalg.norm(y - start) < 1.5 * ds:  # a closed branch: once round
            branch.status = "closed"
            break
        if parent is not None:
            try:
                gap_to_parent = np.linalg.norm(parent.flow(y[:2], y[2])[0] - y[:2]) / (1 + np.linalg.norm(y[:2]))
            except FloatingPointError:
                gap_to_parent = np.inf
            away = away or gap_to_parent > 1e-3
            if away and gap_to_parent < 1e-5:  # back on a period-n orbit: the next period doubling
                branch.status = "merged"
                break
        ds = min(ds * 1.3, options.ds_max)
    return branch


def _switch_at_period_doubling(mesh, pair, branch: Branch, index: int, nonlinear, steps, limit, omega_range, options,
                               locate_kinks=True):  # fmt: skip
    """Start the period-2n branch born between points index−1 and index of ``branch``."""
    doubled = _Problem(mesh, pair, 2 * branch.period, nonlinear, steps, limit, locate_kinks)
    x, w = branch.state[index], branch.omega[index]
    single = _Problem(mesh, pair, branch.period, nonlinear, steps, limit, locate_kinks)
    _, M = single.flow(x, w)
    mu, vec = np.linalg.eig(M)
    v = np.real(vec[:, np.argmin(np.abs(mu + 1))])
    v /= np.linalg.norm(v)

    def distinct(child):  # a branch of true period 2n, not the period-n one traced twice
        if child is None or len(child.omega) < 4:
            return False
        gaps = []
        for x2, w2 in zip(child.state, child.omega):
            try:
                gaps.append(np.linalg.norm(single.flow(x2, w2)[0] - x2) / (1 + np.linalg.norm(x2)))
            except FloatingPointError:
                gaps.append(np.inf)
        return max(gaps) > 1e-3

    for eps in (0.05, -0.05, 0.2, -0.2):  # a period-2n orbit at the same ω, from off the period-n one
        guess = x + eps * v
        try:
            for _ in range(30):  # Newton on the period-2n map at fixed ω
                end, M2 = doubled.flow(guess, w)
                guess = guess + np.linalg.solve(M2 - np.eye(2), -(end - guess))
            end, _ = doubled.flow(guess, w)
            if np.linalg.norm(end - guess) > 1e-8 or np.linalg.norm(single.flow(guess, w)[0] - guess) < 1e-4:
                continue
        except (FloatingPointError, np.linalg.LinAlgError):
            continue
        child = continue_branch(doubled, np.append(guess, w), omega_range, options, direction=1.0, parent=single)
        if distinct(child):
            return child
    # Else: both branches solve the period-2n problem and cross here; a predictor along the
    # −1 eigenvector, across the period-n branch, can land on the new one.
    for sign in (1.0, -1.0):
        child = continue_branch(doubled, np.append(x, w), omega_range, options, parent=single,
                                tangent=np.append(sign * v, 0.0))  # fmt: skip
        if distinct(child):
            return child
    return None


def continue_case(
    mesh: MeshModel,
    pair: GearPairParameters,
    omega: float,
    state,
    omega_range: tuple[float, float],
    options: ContinuationOptions = ContinuationOptions(),
    *,
    nonlinear: bool = True,
    steps_per_period: int = 256,
    limit: float = 1e3,
    locate_kinks: bool = True,
) -> ContinuationResult:
    """Period-one branch through the period-one state ``state`` at ``omega``, followed both
    ways across ``omega_range``, and the period-doubled branches switched onto from it.
    ``steps_per_period`` and ``locate_kinks`` define the discrete map as for the sweep."""
    problem = _Problem(mesh, pair, 1, nonlinear, steps_per_period, limit, locate_kinks)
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
        for index, kind, _ in b.bifurcations:
            if kind == "period-doubling":
                child = _switch_at_period_doubling(mesh, pair, b, index, nonlinear, steps_per_period, limit,
                                                   omega_range, options, locate_kinks)  # fmt: skip
                if child is not None and child.omega and not _already_followed(child, branches):
                    branches.append(child)
                    todo.append((child, depth + 1))
    return ContinuationResult(branches)


def _already_followed(child: Branch, branches: list[Branch], tol: float = 1e-5) -> bool:
    """True when the start of ``child`` lies on a branch of the same period followed before."""
    y = np.append(child.state[0], child.omega[0])
    for b in branches:
        if b.period == child.period and b is not child:
            points = np.column_stack([np.array(b.state), np.array(b.omega)])
            if np.min(np.linalg.norm(points - y, axis=1)) < max(tol, 0.5 * ContinuationOptions.ds_max):
                return True
    return False


def _join(down: Branch, up: Branch) -> Branch:
    """One branch from the two halves followed from the same start, ordered along the branch."""
    n = len(down.omega)
    joined = Branch(up.period, status=up.status if up.status != "ok" else down.status)
    for name in ("omega", "state", "multipliers", "stats"):
        setattr(joined, name, getattr(down, name)[::-1][:-1] + getattr(up, name))
    # Down's marks sit on the later point of each pair; reversed, that is the earlier one.
    joined.bifurcations = [(n - 1 - i + 1, kind, w) for i, kind, w in down.bifurcations]
    joined.bifurcations += [(n - 1 + i, kind, w) for i, kind, w in up.bifurcations]
    return joined
