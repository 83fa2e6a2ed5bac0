"""Frequency sweeps: the one entry point for solving Eq. (6a) over a frequency grid.

:func:`frequency_response` runs, for one case, the increasing (``up``) and decreasing
(``down``) NLTV sweeps and the LTV response on the same grid, and returns a
:class:`FrequencyResponse` whose :meth:`~FrequencyResponse.to_pandas` gives the sweep table of
the README. Each frequency starts from the state the previous one reached; the decreasing
sweep starts from the state the increasing sweep reached at the top of the grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .classify import attractor_class, impact_class, poincare_period
from .eom import GearPairParameters
from .errors import GearpipeError
from .integrate import coefficient_table, lyapunov_kernel, sweep_kernel
from .mesh import MeshModel
from .stability import section_multipliers

def _require(ok: bool, message: str) -> None:
    if not ok:
        raise GearpipeError(message)


def _finite(name: str, value: float) -> float:
    _require(isinstance(value, (int, float)) and math.isfinite(value), f"{name} must be a finite number, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class FrequencyGrid:
    """Uniform grid of dimensionless mesh frequencies ω~ = ω/ωn, both ends included."""

    start: float = 0.25
    stop: float = 2.5
    step: float = 0.0125

    def __post_init__(self):
        for name in ("start", "stop", "step"):
            _finite(f"grid {name}", getattr(self, name))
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


@dataclass(frozen=True)
class SolverOptions:
    """Settings of the fixed-step integrator and of the steady-state classification.

    Attributes
    ----------
    steps_per_period : int
        RK4 steps per excitation period (≥ 16).
    transient_periods : int
        Periods integrated and discarded at each frequency before recording.
    record_periods : int
        Periods recorded for the statistics and the Poincaré section (≥ 2·max_period).
    max_period : int
        Largest subharmonic period n looked for on the Poincaré section.
    period_tol : float
        Relative tolerance for two Poincaré points to count as the same.
    divergence_limit : float
        |p~| or |p~'| above this (in units of b: 1000 b is far beyond any real DTE) is taken
        as a diverging response.
    locate_kinks : bool
        Split RK steps at the dead-zone kinks p~ = ±1 (keeps fourth order through impacts).
    max_growth : float
        A record whose rms grows from quarter to quarter, the last more than this times the
        first, is not yet steady: the frequency gets another transient and record, up to three
        times, and if it still grows it counts as diverging.
    stability : bool
        Compute Floquet multipliers and Lyapunov exponents (NaN columns when false).
    lyapunov_tol : float
        A state without a period is chaotic when its largest Lyapunov exponent exceeds this
        [per unit t~], else quasi-periodic.
    on_divergence : str
        ``error``: a diverging response is an error naming the case and frequency. ``mark``:
        the frequency is marked ``unbounded`` in the table and the sweep goes on (from the
        static equilibrium when |p~| passed the limit); for cases that are parametrically
        unstable somewhere on the grid.
    """

    steps_per_period: int = 256
    transient_periods: int = 200
    record_periods: int = 64
    max_period: int = 32
    period_tol: float = 1e-5
    divergence_limit: float = 1e3
    max_growth: float = 1.5
    stability: bool = True
    lyapunov_tol: float = 0.01
    locate_kinks: bool = True
    on_divergence: str = "error"

    def __post_init__(self):
        for name in ("steps_per_period", "transient_periods", "record_periods", "max_period"):
            value = getattr(self, name)
            _require(isinstance(value, int) and not isinstance(value, bool), f"{name} must be an integer, got {value!r}")
        _require(self.steps_per_period >= 16, f"steps_per_period must be ≥ 16, got {self.steps_per_period}")
        _require(self.transient_periods >= 0, f"transient_periods must be ≥ 0, got {self.transient_periods}")
        _require(self.max_period >= 1, f"max_period must be ≥ 1, got {self.max_period}")
        _require(
            self.record_periods >= 2 * self.max_period,
            f"record_periods ({self.record_periods}) must be ≥ 2·max_period ({2 * self.max_period}) "
            "so that a period-n orbit is seen to repeat",
        )
        _require(_finite("period_tol", self.period_tol) > 0, f"period_tol must be > 0, got {self.period_tol}")
        _require(_finite("divergence_limit", self.divergence_limit) > 0, "divergence_limit must be > 0")
        _require(_finite("max_growth", self.max_growth) > 1, f"max_growth must be > 1, got {self.max_growth}")
        _require(_finite("lyapunov_tol", self.lyapunov_tol) > 0, f"lyapunov_tol must be > 0, got {self.lyapunov_tol}")
        _require(self.on_divergence in ("error", "mark"), f"on_divergence must be error or mark, got {self.on_divergence!r}")


#: Largest memory [bytes] and work [RK4 steps] one job may need; a config asking more is
#: refused when it is checked, before any job runs or any old result is removed.
MEMORY_LIMIT = 4e9
WORK_LIMIT = 1e12


def check_job_size(grid: FrequencyGrid, options: SolverOptions, detail_omegas: int = 0) -> None:
    """Raise :class:`GearpipeError` naming the keys if one case's sweep job (or, with
    ``detail_omegas`` > 0, its steady-state detail job at that many frequencies) would need more
    than :data:`MEMORY_LIMIT` or :data:`WORK_LIMIT`.

    The sweep holds the Eq. (6a) coefficients (5 × 2n values), the excitation at every
    frequency (W × 2n) and the Poincaré table (3 W R rows); it takes 3 W n (T + R) RK4 steps,
    for W frequencies, n steps per period, T transient and R recorded periods. A detail holds
    its time table (R n rows per frequency). Each estimate is rounded up (table rows at 400 bytes).
    """
    w, n, r = grid.size, options.steps_per_period, options.record_periods
    keys = (f"grid.step = {grid.step:g} ({w:.3g} frequencies from {grid.start:g} to {grid.stop:g}), "
            f"solver.steps_per_period = {n}, solver.record_periods = {r}")  # fmt: skip
    if detail_omegas:
        memory, what = 400.0 * detail_omegas * r * n, f"the detail job at {detail_omegas} frequencies"
        work = float(detail_omegas) * n * (options.transient_periods + r)
    else:
        memory, what = 80.0 * n + 16.0 * n * w + 400.0 * 3 * w * r, "each sweep job"
        work = 3.0 * w * n * (options.transient_periods + r)
    if memory > MEMORY_LIMIT:
        raise GearpipeError(f"{what} would need about {memory / 1e9:.3g} GB of memory, over the {MEMORY_LIMIT / 1e9:g} GB "
                            f"limit, with {keys}")  # fmt: skip
    if work > WORK_LIMIT:
        raise GearpipeError(f"{what} would take about {work:.3g} RK4 steps, over the {WORK_LIMIT:g} limit, with {keys}, "
                            f"solver.transient_periods = {options.transient_periods}")  # fmt: skip


@dataclass(frozen=True)
class SweepResult:
    """One sweep over a frequency grid.

    Attributes
    ----------
    direction : str
        ``up``, ``down`` or ``ltv``.
    omega : ndarray
        Frequencies in the order they were swept.
    rms, mean, min, max : ndarray
        Statistics of p~ over the recorded periods (rms with the mean removed).
    impact : ndarray of str
        Tooth impact class per frequency.
    period : ndarray of int
        Poincaré period per frequency (0: none up to ``max_period``).
    section : (n_omega, record_periods, 2) ndarray
        Poincaré points (p~, p~') once per excitation period at mesh phase 0.
    start : (n_omega, 2) ndarray
        State at the start of each frequency (before its transient).
    final : (2,) ndarray
        State at the end of the sweep.
    unbounded : ndarray of bool
        True where the response diverged: statistics NaN, impact ``double``, period 0. With
        ``on_divergence='error'`` the sweep stops at the first such frequency and the rest of
        the result is NaN.
    floquet_max : ndarray
        Largest modulus of the Floquet multipliers of each period-n state (NaN without one);
        the state is stable below 1.
    floquet_kind : ndarray of str
        Kind of that multiplier: ``real-positive``, ``real-negative``, ``complex`` (or "").
    lyapunov : ndarray
        Largest Lyapunov exponent over the recorded periods [per unit t~] (NaN if unbounded).
    attractor : ndarray of str
        ``period-one``, ``period-n``, ``quasi-periodic``, ``chaotic`` or ``unbounded``.
    """

    direction: str
    omega: np.ndarray
    rms: np.ndarray
    mean: np.ndarray
    min: np.ndarray
    max: np.ndarray
    impact: np.ndarray
    period: np.ndarray
    section: np.ndarray
    start: np.ndarray
    final: np.ndarray
    unbounded: np.ndarray
    floquet_max: np.ndarray
    floquet_kind: np.ndarray
    lyapunov: np.ndarray
    attractor: np.ndarray

    @property
    def status(self) -> str:
        """``ok`` when the response stayed bounded at every frequency, else ``diverged``."""
        return "diverged" if self.unbounded.any() else "ok"

    @property
    def failed_omega(self) -> float | None:
        """First frequency at which the response diverged."""
        return float(self.omega[self.unbounded][0]) if self.unbounded.any() else None

    def to_pandas(self) -> pd.DataFrame:
        """Sweep table: omega, direction, rms, mean, min, max, impact, period, status, floquet_max,
        floquet_kind, lyapunov, attractor."""
        return pd.DataFrame(
            {
                "omega": self.omega,
                "direction": self.direction,
                "rms": self.rms,
                "mean": self.mean,
                "min": self.min,
                "max": self.max,
                "impact": self.impact,
                "period": self.period.astype(np.int64),
                "status": np.where(self.unbounded, "unbounded", "ok"),
                "floquet_max": self.floquet_max,
                "floquet_kind": self.floquet_kind,
                "lyapunov": self.lyapunov,
                "attractor": self.attractor,
            }
        )

    def poincare_to_pandas(self) -> pd.DataFrame:
        """Poincaré points: omega, direction, point (index in the record), p, dp."""
        n_omega, n_points, _ = self.section.shape
        return pd.DataFrame(
            {
                "omega": np.repeat(self.omega, n_points),
                "direction": self.direction,
                "point": np.tile(np.arange(n_points, dtype=np.int64), n_omega),
                "p": self.section[:, :, 0].ravel(),
                "dp": self.section[:, :, 1].ravel(),
            }
        )


def sweep(
    mesh: MeshModel,
    pair: GearPairParameters,
    omegas: np.ndarray,
    options: SolverOptions = SolverOptions(),
    *,
    nonlinear: bool = True,
    initial: tuple[float, float] | None = None,
    direction: str = "up",
) -> SweepResult:
    """Sweep Eq. (6a) over ``omegas`` in the given order.

    Parameters
    ----------
    mesh, pair
        Mesh model and dimensionless gear-pair groups of the case.
    omegas : array
        Frequencies ω~, swept in this order.
    options : SolverOptions
        Integrator and classification settings.
    nonlinear : bool
        Dead zone of Eq. (7) (NLTV) when true, f(p~) = p~ (LTV) when false.
    initial : (p, dp), optional
        Starting state; the static equilibrium by default.
    direction : str
        Label stored with the result.
    """
    omegas = np.ascontiguousarray(omegas, dtype=np.float64)
    table = coefficient_table(mesh, pair, options.steps_per_period)
    p0, v0 = initial if initial is not None else (pair.static_equilibrium(nonlinear), 0.0)
    stats, section, start, final, unbounded = sweep_kernel(
        omegas, table.damping, table.stiffness, np.array([table.excitation(w) for w in omegas]), 1.0 if nonlinear else 0.0,
        float(p0), float(v0), options.steps_per_period, options.transient_periods, options.record_periods,
        options.divergence_limit, options.locate_kinks, options.on_divergence == "mark", options.max_growth,
    )  # fmt: skip
    growing = stats[:, 4] > options.max_growth
    unbounded = unbounded | growing
    stats[unbounded, :] = np.nan
    # An unbounded oscillation about a finite mean reaches the back side: "double".
    impact = np.array(["double" if u else impact_class(m) for u, m in zip(unbounded, stats[:, 2])], dtype=object)
    period = np.array([0 if u else poincare_period(x, options.max_period, options.period_tol)
                       for u, x in zip(unbounded, section)], dtype=np.int64)  # fmt: skip
    n = len(omegas)
    floquet_max, floquet_kind, lyapunov = np.full(n, np.nan), np.full(n, "", dtype=object), np.full(n, np.nan)
    if options.stability:
        floquet_max, floquet_kind = section_multipliers(mesh, pair, omegas, section, period, nonlinear=nonlinear,
                                                        steps_per_period=options.steps_per_period,
                                                        limit=options.divergence_limit)  # fmt: skip
        gap = 1.0 if nonlinear else 0.0
        lyapunov = np.array([np.nan if u else lyapunov_kernel(x[0, 0], x[0, 1], w, table.damping, table.stiffness,
                                                              table.excitation(w), gap, options.steps_per_period,
                                                              options.record_periods)
                             for u, w, x in zip(unbounded, omegas, section)])  # fmt: skip
    attractor = np.array([attractor_class(n, lam, u, options.lyapunov_tol) for n, lam, u in zip(period, lyapunov, unbounded)],
                         dtype=object)  # fmt: skip
    return SweepResult(direction, omegas, *stats[:, :4].T, impact, period, section, start, final, unbounded,
                       floquet_max, floquet_kind, lyapunov, attractor)  # fmt: skip


@dataclass(frozen=True)
class FrequencyResponse:
    """Increasing, decreasing and LTV sweeps of one case on one grid."""

    up: SweepResult
    down: SweepResult
    ltv: SweepResult
    parameters: dict = field(default_factory=dict)

    @property
    def sweeps(self) -> tuple[SweepResult, SweepResult, SweepResult]:
        return (self.up, self.down, self.ltv)

    @property
    def status(self) -> str:
        """``ok`` when every sweep finished, else ``diverged``."""
        return "ok" if all(s.status == "ok" for s in self.sweeps) else "diverged"

    def raise_for_status(self, case: str, options: SolverOptions) -> None:
        """Raise :class:`GearpipeError` naming ``case`` and the frequency if a sweep diverged
        and ``options.on_divergence`` is ``error``."""
        for s in self.sweeps:
            if s.status != "ok" and options.on_divergence == "error":
                raise GearpipeError(
                    f"case {case}: the {s.direction} sweep diverged at omega = {s.failed_omega:g} "
                    f"(|p~| passed {options.divergence_limit:g} or kept growing); if the case is parametrically unstable there, "
                    "set solver.on_divergence: mark to record such frequencies as unbounded"
                )

    def to_pandas(self) -> pd.DataFrame:
        """Sweep table of the README: one row per (direction, omega), plus the case parameters."""
        df = pd.concat([s.to_pandas() for s in self.sweeps], ignore_index=True)
        for key, value in self.parameters.items():
            df[key] = value
        return df

    def poincare_to_pandas(self) -> pd.DataFrame:
        """Poincaré table of the README for all three sweeps."""
        return pd.concat([s.poincare_to_pandas() for s in self.sweeps], ignore_index=True)


def frequency_response(
    mesh: MeshModel,
    pair: GearPairParameters,
    grid: FrequencyGrid = FrequencyGrid(),
    options: SolverOptions = SolverOptions(),
    parameters: dict | None = None,
) -> FrequencyResponse:
    """Increasing and decreasing NLTV sweeps and the LTV sweep of one case.

    ``parameters`` (the case's flat parameters) are carried into the table as columns.
    """
    omegas = grid.values()
    up = sweep(mesh, pair, omegas, options, direction="up")
    down_start = tuple(up.final) if np.all(np.isfinite(up.final)) and not up.unbounded[-1] else None
    down = sweep(mesh, pair, omegas[::-1], options, initial=down_start, direction="down")
    ltv = sweep(mesh, pair, omegas, options, nonlinear=False, direction="ltv")
    return FrequencyResponse(up, down, ltv, dict(parameters or {}))
