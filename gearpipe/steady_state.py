"""Steady-state detail at one frequency: time history, phase plane, Poincaré map, spectrum."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ._kernels import run_periods
from .classify import impact_class, poincare_period, steady_state_class
from .eom import GearPairParameters
from .errors import GearpipeError
from .integrate import Discretisation
from .mesh import MeshModel
from .options import SolverOptions
from .spectra import amplitude_spectrum
from .status import Status


@dataclass(frozen=True)
class SteadyStateDetail:
    """The recorded steady state of one case at one frequency.

    Attributes
    ----------
    omega : float
        Frequency ω~.
    direction : str
        Sweep the state was reached on (``up``, ``down``, ``ltv``).
    t : ndarray
        Time t~ from the start of the record.
    p, dp : ndarray
        p~ and p~' at every RK4 step: the sweep's steps per excitation period at ω~.
    poincare : ndarray of bool
        True at the samples of the Poincaré section (mesh phase 0).
    order, amplitude : ndarray
        One-sided amplitude spectrum of p~ against mesh order.
    period : int
        Poincaré period (0: none up to ``max_period``).
    sweep : SweepAgreement, optional
        How the detail compares with the sweep state it was started from (when that sweep's
        row was given).
    """

    omega: float
    direction: str
    t: np.ndarray
    p: np.ndarray
    dp: np.ndarray
    poincare: np.ndarray
    order: np.ndarray
    amplitude: np.ndarray
    period: int
    sweep: SweepAgreement | None = None

    @property
    def impact(self) -> str:
        return impact_class(float(self.p.min()))

    @property
    def steady_state(self) -> str:
        return steady_state_class(self.period)

    @property
    def attractor(self) -> str:
        """The sweep's attractor class of this state where the detail agrees with it (the same
        record: the sweep's exponent then tells quasi-periodic from chaotic), else the class of
        the detail's own Poincaré period."""
        return self.sweep.attractor if self.sweep is not None and self.sweep.agrees else self.steady_state

    def to_pandas(self) -> pd.DataFrame:
        """Time-history table: omega, direction, t, p, dp, poincare."""
        return pd.DataFrame(
            {
                "omega": self.omega,
                "direction": self.direction,
                "t": self.t,
                "p": self.p,
                "dp": self.dp,
                "poincare": self.poincare,
            }
        )

    def spectrum_to_pandas(self) -> pd.DataFrame:
        """Spectrum table: omega, direction, order, amplitude."""
        return pd.DataFrame(
            {"omega": self.omega, "direction": self.direction, "order": self.order, "amplitude": self.amplitude}
        )

    def plot(self, axes=None, **kwargs):
        """Draw time history, phase plane, Poincaré map and spectrum into ``axes`` (four Axes; a new
        figure if None); keywords and the returned Axes as
        :func:`gearpipe.figures.plot_steady_state_detail`."""
        from .figures import plot_steady_state_detail

        return plot_steady_state_detail(self.to_pandas(), self.spectrum_to_pandas(), axes, period=self.period, **kwargs)


def steady_state_detail(
    mesh: MeshModel,
    pair: GearPairParameters,
    omega: float,
    state: tuple[float, float],
    options: SolverOptions = SolverOptions(),
    *,
    nonlinear: bool = True,
    direction: str = "up",
    transient_periods: int = 0,
    discretisation: Discretisation | None = None,
) -> SteadyStateDetail:
    """Record ``options.record_periods`` periods at ``omega`` from ``state`` at mesh phase 0.

    Started from the first Poincaré point a sweep stored at ``omega``, with no transient, this
    reproduces exactly the record that sweep classified (``discretisation``: the case's, built
    when not given).
    """
    disc = discretisation or Discretisation(mesh, pair, options.steps_per_period)
    t, step = disc.kernel_arguments(omega, nonlinear, options)  # the sweep's steps
    n = step.n_steps
    none = np.empty(0)
    p, v = float(state[0]), float(state[1])
    p, v, code = run_periods(p, v, omega, t, step, transient_periods, none, none)
    out_p = np.empty(options.record_periods * n)
    out_v = np.empty_like(out_p)
    if Status.from_kernel(code) is Status.OK:
        _, _, code = run_periods(p, v, omega, t, step, options.record_periods, out_p, out_v)
    if Status.from_kernel(code) is not Status.OK:
        raise GearpipeError(f"the response diverged at omega = {omega:g} while recording the steady state")
    index = np.arange(out_p.size)
    poincare = index % n == 0
    order, amplitude = amplitude_spectrum(out_p, n)
    period = poincare_period(
        np.column_stack([out_p[poincare], out_v[poincare]]), options.max_period, options.period_tol
    )
    return SteadyStateDetail(
        float(omega), direction, index * (2 * np.pi / (omega * n)), out_p, out_v, poincare, order, amplitude, period
    )


@dataclass(frozen=True)
class SweepAgreement:
    """A detail against the sweep state it was started from.

    Attributes
    ----------
    attractor, period : str, int
        The sweep's attractor class and Poincaré period at the detail's frequency.
    agrees : bool
        The detail's Poincaré points are the sweep's (to ``period_tol``), so it is the record
        the sweep classified, and its period is the sweep's.
    reason : str
        Why not, when it does not agree ("" when it does).
    """

    attractor: str
    period: int
    agrees: bool
    reason: str = ""

    def describe(self) -> str:
        """One line for the log: agreement, or the difference and its reason."""
        if self.agrees:
            return f"agrees with its sweep ({self.attractor}, period {self.period})"
        return f"differs from its sweep ({self.attractor}, period {self.period}): {self.reason}"


def sweep_agreement(detail: SteadyStateDetail, row, section: np.ndarray, options: SolverOptions) -> SweepAgreement:
    """Compare ``detail`` with its sweep's ``row`` (of the sweep table: ``attractor``,
    ``period``, ``settled``) and the sweep's Poincaré points at that frequency (``section``,
    in record order).

    The detail starts from the sweep's first Poincaré point on the sweep's map, so it repeats
    the sweep's record to rounding; where it does not, the tables come from another solver
    setting or mesh model than the detail's case (or were edited), and the reason says so.
    """
    attractor, period = str(row["attractor"]), int(row["period"])
    own = detail.p[detail.poincare], detail.dp[detail.poincare]
    points = np.column_stack(own)
    scale = 1.0 + float(np.max(np.abs(points))) if points.size else 1.0
    k = min(len(points), len(section))
    same = k > 0 and bool(np.all(np.abs(points[:k] - section[:k]) <= options.period_tol * scale))
    if not same:
        reason = (
            "its record is not the sweep's (its Poincaré points differ from the sweep's by more than "
            "period_tol): the sweep table was made with other solver options or another mesh model"
        )
        return SweepAgreement(attractor, period, False, reason)
    if detail.period != period:
        reason = f"the detail's record has Poincaré period {detail.period} at period_tol {options.period_tol:g}"
        return SweepAgreement(attractor, period, False, reason)
    return SweepAgreement(attractor, period, True)


def rows_at(table: pd.DataFrame, omega: float, direction: str) -> pd.DataFrame:
    """The rows of a sweep or Poincaré table at frequency ``omega`` (to 1e-9) of ``direction``."""
    return table[(abs(table["omega"] - omega) < 1e-9) & (table["direction"] == direction)]


def poincare_start(
    poincare: pd.DataFrame, omega: float, direction: str, source: str = "Poincaré table"
) -> tuple[float, float]:
    """The first Poincaré point the ``direction`` sweep recorded at ``omega`` (from a case's
    Poincaré table, named ``source`` in the error when there is none)."""
    row = rows_at(poincare, omega, direction)
    row = row[row["point"] == 0]
    if row.empty or row[["p", "dp"]].isna().any(axis=None):
        raise GearpipeError(f"{source}: no {direction} Poincaré point at omega = {omega:g}")
    return float(row["p"].iloc[0]), float(row["dp"].iloc[0])


@dataclass(frozen=True)
class SteadyStateDetails:
    """Steady-state details of one case at several frequencies, with its time and spectrum tables.

    With ``groups`` (an exact-model case's :class:`gearpipe.tca.condense.MeshGroups`) the time
    table has the physical columns of :func:`physical_response`.
    """

    details: tuple[SteadyStateDetail, ...]
    mesh: MeshModel
    pair: GearPairParameters
    groups: object = None

    def to_pandas(self) -> pd.DataFrame:
        """Time-history table of all frequencies."""
        if self.groups is None:
            return pd.concat([d.to_pandas() for d in self.details], ignore_index=True)
        return pd.concat(
            [physical_response(d, self.mesh, self.pair, self.groups) for d in self.details], ignore_index=True
        )

    def spectrum_to_pandas(self) -> pd.DataFrame:
        """Spectrum table of all frequencies."""
        return pd.concat([d.spectrum_to_pandas() for d in self.details], ignore_index=True)


def physical_response(detail: SteadyStateDetail, mesh: MeshModel, pair: GearPairParameters, groups) -> pd.DataFrame:
    """Time-history table of an exact-model detail with physical columns added.

    ``dte_um``: dynamic transmission error δ = b (p~ + e~(θ)) [µm]; ``mesh_force_n``: dynamic
    mesh force k_m(θ) b f(p~) + c_m b ωn p~' along the LOA [N], with the case's c_m: from its
    ξ (``pair``), c_m = 2 ζ sqrt(k_mm m_em) with ζ = ξ(1+η) (Eq. 6d with m_em of Eq. 6c); in
    back-side contact e~ and k_m are the coast flank's.
    ``groups`` is the load case's :class:`gearpipe.tca.condense.MeshGroups`.
    """
    from .mesh import flanks
    from .orders import mesh_force

    df = detail.to_pandas()
    drive, coast = (f.evaluate(detail.omega * detail.t) for f in flanks(mesh))
    back = detail.p <= -1.0  # back-side contact: the coast flank's k~ and e~ (docs/model.md §4a)
    df["dte_um"] = groups.b * (detail.p + np.where(back, coast.e, drive.e)) * 1e6
    # c_m b ωn p~' = 2ξ(1+η) k_mm b p~', since c_m ωn = 2ζ sqrt(k_mm m_em) sqrt(k_mm/m_em)
    df["mesh_force_n"] = groups.k_mm * groups.b * mesh_force(detail.p, detail.dp, drive.k, coast.k, pair)
    return df
