"""Options of the solvers: small immutable objects, checked when they are made.

:class:`FrequencyGrid` (the frequencies of a sweep), :class:`SolverOptions` (the fixed-step
integrator and the steady-state classification; also the shooting and the continuation's
corrector use its step settings) and :class:`ContinuationOptions` (the step control of the
continuation). The config's ``grid``, ``solver`` and ``continuation`` keys map onto their
fields one to one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import GearpipeError


def _require(ok: bool, message: str) -> None:
    if not ok:
        raise GearpipeError(message)


@dataclass(frozen=True)
class FrequencyGrid:
    """Uniform grid of dimensionless mesh frequencies ω~ = ω/ωn, both ends included."""

    start: float = 0.25
    stop: float = 2.5
    step: float = 0.0125

    def __post_init__(self):
        for name in ("start", "stop", "step"):
            value = getattr(self, name)
            _require(
                isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value),
                f"grid {name} must be a finite number, got {value!r}",
            )
        _require(self.start > 0, f"grid start must be > 0 (ω~ is a frequency), got {self.start}")
        _require(self.step > 0, f"grid step must be > 0, got {self.step}")
        _require(self.stop >= self.start, f"grid is empty: stop {self.stop} < start {self.start}")

    @property
    def size(self) -> int:
        """Number of grid points (without building them)."""
        return int(math.floor((self.stop - self.start) / self.step + 1e-9)) + 1

    def values(self) -> np.ndarray:
        """The grid points, rounded to 12 digits so that a grid point is the number it reads as."""
        return np.round(self.start + self.step * np.arange(self.size), 12)

    def off_grid(self, omega: float) -> str | None:
        """None if ``omega`` is a grid point (within 1e-9), else why not: the grid (start, stop,
        step) and the nearest grid frequencies."""
        grid = self.values()
        if abs(grid - omega).min() <= 1e-9:
            return None
        below, above = grid[grid < omega], grid[grid > omega]
        nearest = [f"{v:g}" for v in (below[-1:].tolist() + above[:1].tolist())]
        return (
            f"{omega:g} is not on the frequency grid (start {self.start:g}, stop {self.stop:g}, step {self.step:g}: "
            f"{self.size} points); the nearest grid frequenc{'ies are' if len(nearest) > 1 else 'y is'} "
            f"{' and '.join(nearest)}"
        )


@dataclass(frozen=True)
class SolverOptions:
    """Settings of the fixed-step integrator and of the steady-state classification.

    Attributes
    ----------
    steps_per_period : int
        RK4 steps per excitation period (≥ 16); more where the step would be too long for the
        free oscillation (low frequency) or straddle a mesh-model breakpoint
        (:class:`gearpipe.integrate.Discretisation`).
    transient_periods : int
        Periods integrated and discarded at each frequency before recording.
    record_periods : int
        Periods recorded for the statistics and the Poincaré section (≥ 2·max_period).
    max_period : int
        Largest subharmonic period n looked for on the Poincaré section.
    period_tol : float
        Relative tolerance for two Poincaré points to count as the same.
    settle_tol : float
        A sweep's transient at a frequency ends before ``transient_periods`` once the state
        has settled: its points once per period repeat with a period m ≤ ``max_period`` to this
        (relative to 1 + |x|) twice over; 0 runs every transient in full. Far below
        ``period_tol``, so the record is the one the full transient would give to about this
        over one minus the orbit's multiplier.
    divergence_limit : float
        |p~| or |p~'| above this (in units of b: 1000 b is far beyond any real DTE) is taken
        as a diverging response.
    locate_kinks : bool
        Split RK steps at the dead-zone kinks p~ = ±1 (keeps fourth order through impacts); the
        same setting governs the sweep, the Floquet multipliers, the Lyapunov exponents and
        the continuation, so that all see one discrete map.
    max_growth : float
        A record whose rms grows from quarter to quarter, the last more than this times the
        first, is not yet steady: the frequency gets another transient and record, up to three
        times, and if it still grows it counts as diverging.
    stability : bool
        Compute Floquet multipliers and Lyapunov exponents (NaN columns when false).
    lyapunov_tol : float
        A state without a period is chaotic when its largest Lyapunov exponent exceeds this
        [per unit t~] by more than twice its standard error, quasi-periodic when it is below
        by as much, else quasi-periodic-or-chaotic.
    on_divergence : str
        ``error``: a diverging response is an error naming the case and frequency. ``mark``:
        the frequency is marked ``unbounded`` in the table and the sweep goes on (from the
        static equilibrium when |p~| passed the limit); for cases that are parametrically
        unstable somewhere on the grid.
    max_order : int
        Highest mesh order of the order table (docs/nvh.md): each swept state's p~ and mesh
        force at orders 1/n, 2/n, ... up to this (n its period); below half the steps per period.
    newton_tol : float
        Shooting (:func:`gearpipe.stability.shoot`, which the sweep runs for the Floquet
        multipliers of its periodic states): Newton stops when its step is below this relative
        to 1 + |x|.
    newton_max_iterations : int
        Shooting: Newton iterations at most, with the variational Jacobian and then as many
        again with finite differences.
    """

    steps_per_period: int = 256
    transient_periods: int = 200
    record_periods: int = 64
    max_period: int = 32
    period_tol: float = 1e-5
    settle_tol: float = 1e-9
    divergence_limit: float = 1e3
    max_growth: float = 1.5
    stability: bool = True
    lyapunov_tol: float = 0.01
    locate_kinks: bool = True
    on_divergence: str = "error"
    max_order: int = 6
    newton_tol: float = 1e-10
    newton_max_iterations: int = 8

    @property
    def policy(self) -> str:
        """The status policy (:func:`gearpipe.status.enforce`) that ``on_divergence`` asks for."""
        return "raise" if self.on_divergence == "error" else "return"

    def __post_init__(self):
        for name in (
            "steps_per_period",
            "transient_periods",
            "record_periods",
            "max_period",
            "newton_max_iterations",
            "max_order",
        ):
            value = getattr(self, name)
            _require(
                isinstance(value, int) and not isinstance(value, bool), f"{name} must be an integer, got {value!r}"
            )
        # The field checker of the TCA's parameter classes: a float field a finite number (not
        # a bool or text), a bool field true or false, each error naming the field and its value.
        from .tca.checks import check_fields

        check_fields(self)
        _require(self.steps_per_period >= 16, f"steps_per_period must be ≥ 16, got {self.steps_per_period}")
        _require(self.transient_periods >= 0, f"transient_periods must be ≥ 0, got {self.transient_periods}")
        _require(self.max_period >= 1, f"max_period must be ≥ 1, got {self.max_period}")
        _require(
            self.record_periods >= 2 * self.max_period,
            f"record_periods ({self.record_periods}) must be ≥ 2·max_period ({2 * self.max_period}) "
            "so that a period-n orbit is seen to repeat",
        )
        _require(self.period_tol > 0, f"period_tol must be > 0, got {self.period_tol}")
        _require(
            self.settle_tol >= 0, f"settle_tol must be ≥ 0 (0 runs every transient in full), got {self.settle_tol}"
        )
        _require(
            self.divergence_limit > 0,
            f"divergence_limit must be > 0 (in units of b), got {self.divergence_limit}",
        )
        _require(self.max_growth > 1, f"max_growth must be > 1, got {self.max_growth}")
        _require(self.lyapunov_tol > 0, f"lyapunov_tol must be > 0, got {self.lyapunov_tol}")
        _require(
            1 <= self.max_order < self.steps_per_period / 2,
            f"max_order must be ≥ 1 and below steps_per_period/2 ({self.steps_per_period / 2:g}, the highest order "
            f"the record resolves), got {self.max_order}",
        )
        _require(
            self.on_divergence in ("error", "mark"), f"on_divergence must be error or mark, got {self.on_divergence!r}"
        )
        _require(self.newton_tol > 0, f"newton_tol must be > 0, got {self.newton_tol}")
        _require(
            self.newton_max_iterations >= 1, f"newton_max_iterations must be ≥ 1, got {self.newton_max_iterations}"
        )


@dataclass(frozen=True)
class ContinuationOptions:
    """Step control of the continuation.

    Attributes
    ----------
    ds, ds_min, ds_max : float
        Initial, smallest and largest arclength step in (p~, p~', ω~); where the orbit's
        (p~, p~') at phase 0 is larger than at the start, the largest step grows in proportion.
    max_points : int
        Points per branch at most.
    tol : float
        Newton tolerance on the corrector step.
    max_doublings : int
        Period-doubling cascades followed to this depth (1: the period-2 branches only).
    max_turn : float
        Largest angle [rad] between the tangents of two successive points; a step that turns
        more is redone at half the length (small steps where the branch bends, as near
        bifurcations).
    test_tol : float
        A test function within this of zero has no sign (see the module docstring).
    max_amplitude : float
        A branch is followed until |(p~, p~')| at phase 0 passes this (status ``unbounded``):
        branches whose amplitude grows without bound toward a parametric resonance.
    newton_max_iterations : int
        Corrector iterations with the variational Jacobian; where they fail, the corrector
        tries again with
    fd_max_iterations : int
        iterations with a finite-difference Jacobian and a backtracking line search (which
        get through the corners that grazing orbits put into the period map).
    locate_max_iterations : int
        Regula falsi steps that locate a bifurcation on a step at most.
    switch_max_iterations : int
        Newton iterations on the period-2n map at fixed ω~ when a period-doubled branch is
        started off the period-n orbit (where the predictor along the −1 eigenvector fails).
    """

    ds: float = 0.02
    ds_min: float = 1e-6
    ds_max: float = 0.1
    max_points: int = 1500
    tol: float = 1e-9
    max_doublings: int = 1
    max_turn: float = 0.25
    test_tol: float = 1e-6
    max_amplitude: float = 100.0
    newton_max_iterations: int = 8
    fd_max_iterations: int = 40
    locate_max_iterations: int = 40
    switch_max_iterations: int = 30

    def __post_init__(self):
        for name in ("ds", "ds_min", "ds_max", "tol", "max_turn", "test_tol", "max_amplitude"):
            value = getattr(self, name)
            if not (
                isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) and value > 0
            ):
                raise GearpipeError(f"continuation {name} must be a finite number > 0, got {value!r}")
        if not self.ds_min <= self.ds <= self.ds_max:
            raise GearpipeError(
                f"continuation steps must satisfy ds_min <= ds <= ds_max, got {self.ds_min}, {self.ds}, {self.ds_max}"
            )
        for name in (
            "max_points",
            "max_doublings",
            "newton_max_iterations",
            "fd_max_iterations",
            "locate_max_iterations",
            "switch_max_iterations",
        ):
            value = getattr(self, name)
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= 0):
                raise GearpipeError(f"continuation {name} must be an integer >= 0, got {value!r}")
        if self.max_points < 1:
            raise GearpipeError(f"continuation max_points must be ≥ 1 (points per branch), got {self.max_points}")
        if self.newton_max_iterations + self.fd_max_iterations < 1:
            raise GearpipeError(
                "continuation newton_max_iterations and fd_max_iterations are both 0: the corrector needs at least "
                "one iteration of either"
            )
        if self.max_turn > math.pi:
            raise GearpipeError(f"continuation max_turn must be ≤ π (an angle between tangents), got {self.max_turn}")


#: Largest memory [bytes] and work [RK4 steps] one job may need; a config asking more is
#: refused when it is checked, before any job runs or any old result is removed.
MEMORY_LIMIT = 4e9
WORK_LIMIT = 1e12
#: Bytes of recorded states (p~, p~') one sweep kernel call hands over for the order content; a
#: run of frequencies is swept in as many calls as this needs.
RECORD_BUFFER = 2**25


def _steps_per_period(omega, n: int, rate: float):
    """RK4 steps per period at ``omega`` as :meth:`gearpipe.integrate.Discretisation.steps`
    asks for them (breakpoint alignment aside): ``n`` or the multiple of it that the free
    motion's rate bound needs (16 steps per cycle of ``rate``)."""
    need = 16.0 * rate / np.asarray(omega, dtype=float)
    return n * np.maximum(1.0, np.ceil(need / n - 1e-12))


def check_job_size(grid: FrequencyGrid, options: SolverOptions, detail_omegas: int = 0, rate: float = 0.0) -> None:
    """Raise :class:`GearpipeError` naming the keys if one case's sweep job (or, with
    ``detail_omegas`` > 0, its steady-state detail job at that many frequencies) would need more
    than :data:`MEMORY_LIMIT` or :data:`WORK_LIMIT`.

    The sweep holds the Eq. (6a) coefficients (5 × 2n values), the excitation at every
    frequency (W × 2n), the records handed over for the order content (:data:`RECORD_BUFFER`,
    or one record if larger), the Poincaré table (3 W R rows) and the order table (at most
    3 W K R rows, K = ``max_order``: every state without a period); it takes 3 W n (T + R) RK4
    steps, for W frequencies, n steps per period, T transient and R recorded periods. A detail holds
    its time table (R n rows per frequency). Each estimate is rounded up (table rows at 400 bytes).

    ``rate`` is the fastest free motion of the case (the largest eigenvalue modulus of Eq. (6a)'s
    Jacobian, :attr:`gearpipe.integrate.Discretisation.rate`, or an upper bound of it from the
    parameters: :func:`gearpipe.config.rate_bound`): where a period holds many free
    oscillations (strong damping or stiffness, low frequency) the step count per period grows
    beyond n to resolve them, and the estimates count those steps.
    """
    w, n, r = grid.size, options.steps_per_period, options.record_periods
    rate = float(rate) if rate and math.isfinite(rate) else (math.inf if rate else 0.0)
    if w <= 10**6:
        steps = _steps_per_period(grid.values(), n, rate) if rate < math.inf else np.full(1, math.inf)
        total, most = float(np.sum(steps)), float(np.max(steps))
    else:  # the sum over the grid by its integral (an estimate, rounded up)
        most = float(_steps_per_period(grid.start, n, rate))
        total = w * n + 16.0 * rate * (1.0 / grid.start + math.log(grid.stop / grid.start) / grid.step)
    keys = (
        f"grid.step = {grid.step:g} ({w:.3g} frequencies from {grid.start:g} to {grid.stop:g}), "
        f"solver.steps_per_period = {n}, solver.record_periods = {r}"
    )
    if most > n:
        keys += (
            f" (up to {most:.3g} steps per period at omega = {grid.start:g}: the damping and stiffness ask "
            f"16 steps per free oscillation, rate {rate:.3g})"
        )
    if detail_omegas:
        memory, what = 400.0 * detail_omegas * r * most, f"the detail job at {detail_omegas} frequencies"
        work = float(detail_omegas) * most * (options.transient_periods + r)
    else:
        rows = 3 * w * r * (1 + options.max_order)
        memory = 80.0 * most + 16.0 * total + max(RECORD_BUFFER, 16.0 * r * most) + 400.0 * rows
        what = "each sweep job"
        work = 3.0 * total * (options.transient_periods + r)
    if memory > MEMORY_LIMIT:
        raise GearpipeError(
            f"{what} would need about {memory / 1e9:.3g} GB of memory, over the {MEMORY_LIMIT / 1e9:g} GB "
            f"limit, with {keys}"
        )
    if work > WORK_LIMIT:
        raise GearpipeError(
            f"{what} would take about {work:.3g} RK4 steps, over the {WORK_LIMIT:g} limit, with {keys}, "
            f"solver.transient_periods = {options.transient_periods}"
        )


#: Floating-point operations one TCA job may take (the factorisations of its contact problems).
TCA_WORK_LIMIT = 1e12


def check_tca_job_size(roll_angles: int, face_cells: int, tooth_pairs: int, pairs_in_contact: int) -> None:
    """Raise :class:`GearpipeError` naming the keys if one TCA job (one load case and flank)
    would need more than :data:`MEMORY_LIMIT` or :data:`TCA_WORK_LIMIT`.

    The contact grid holds about 8 arrays over (roll angles R, candidate tooth pairs K, face
    cells F); the table about 200 bytes per cell, R F P cells (P tooth pairs in contact); each
    roll angle's contact problem a few dense matrices of n = F P cells (and the face coupling
    F × F per member); its Cholesky factorisation and NNLS take about n³ operations.
    """
    r, f = int(roll_angles), int(face_cells)
    n = f * pairs_in_contact
    memory = 64.0 * r * tooth_pairs * f + 200.0 * r * n + 32.0 * n * n + 16.0 * f * f
    work = float(r) * n**3
    keys = f"resolution.roll_angles = {r}, resolution.face_cells = {f}"
    if memory > MEMORY_LIMIT:
        raise GearpipeError(
            f"the TCA job would need about {memory / 1e9:.3g} GB of memory, over the {MEMORY_LIMIT / 1e9:g} GB "
            f"limit, with {keys}"
        )
    if work > TCA_WORK_LIMIT:
        raise GearpipeError(
            f"the TCA job would take about {work:.3g} operations, over the {TCA_WORK_LIMIT:g} limit, with {keys} "
            f"({n} cells per roll angle)"
        )
