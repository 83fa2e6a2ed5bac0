"""Frequency sweeps: the one entry point for solving Eq. (6a) over a frequency grid.

:func:`frequency_response` runs, for one case, the increasing (``up``) and decreasing
(``down``) NLTV sweeps and the LTV response on the same grid, and returns a
:class:`FrequencyResponse` whose :meth:`~FrequencyResponse.to_pandas` gives the sweep table of
docs/tables.md. Each frequency starts from the state the previous one reached; the decreasing
sweep starts from the state the increasing sweep reached at the top of the grid.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ._kernels import MAX_EXTENSIONS, SweepOutput, sweep_kernel
from .classify import attractor_class, exponent_class, impact_class, poincare_period
from .eom import GearPairParameters
from .integrate import Discretisation, record_options, step_options, sweep_table
from .mesh import MeshModel
from .options import RECORD_BUFFER, FrequencyGrid, SolverOptions
from .orders import (
    StateOrders,
    add_physical_columns,
    dynamic_factor,
    node_stiffness,
    record_orders,
    static_mesh_force,
)
from .stability import (
    approached_orbit,
    leave_orbit,
    linear_periodic_orbit,
    lyapunov_exponent,
    minimal_period,
    shoot,
)
from .status import Status, check_policy, enforce

#: The kernel's per-frequency arrays (every field of its output but the final state).
PER_FREQUENCY = tuple(f for f in SweepOutput._fields if f != "final")
#: The statistics of p~ that are NaN wherever the response diverged.
STATISTICS = ("rms", "mean", "min", "max", "growth")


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
        Tooth impact class per frequency (for the LTV model: where the NLTV model would
        separate, see ``_impact``).
    period : ndarray of int
        Poincaré period per frequency (0: none up to ``max_period``).
    section : (n_omega, record_periods, 2) ndarray
        Poincaré points (p~, p~') once per excitation period at mesh phase 0.
    start : (n_omega, 2) ndarray
        State at the start of each frequency (before its transient).
    final : (2,) ndarray
        State at the end of the sweep.
    unbounded : ndarray of bool
        True where the response diverged or, for the LTV sweep, where its periodic state is
        unstable: statistics NaN, impact ``double`` (LTV: ``single``), period 0. With
        ``on_divergence='error'`` the sweep stops at the first frequency where the integration
        diverged and the rest of the result is NaN.
    floquet_max : ndarray
        Largest modulus of the Floquet multipliers of each period-n state (NaN without one);
        every state classified periodic has it at most 1 + ``UNIT_CIRCLE_TOL``. A transient
        state carries that of the unstable orbit it is leaving.
    floquet_kind : ndarray of str
        Kind of that multiplier: ``real-positive``, ``real-negative``, ``complex`` (or "").
    lyapunov : ndarray
        Largest Lyapunov exponent [per unit t~] (NaN if unbounded), averaged over
        ``record_periods`` periods from the record's start after a burn-in of the tangent vector.
    lyapunov_error : ndarray
        Standard error of ``lyapunov`` from block averages.
    attractor : ndarray of str
        ``period-one``, ``period-n``, ``quasi-periodic``, ``chaotic``,
        ``quasi-periodic-or-chaotic`` (the exponent is within its error of ``lyapunov_tol``),
        ``unbounded``, or ``transient``: the record still leaves an unstable periodic orbit
        after ``MAX_EXTENSIONS`` further transients (not a steady state).
    orders : tuple of StateOrders
        Order content and mesh-force statistics of each state's record (docs/nvh.md; NaN where
        unbounded).
    static_force : float
        Mesh force F~ of the static equilibrium, Tp~(1+η) [k_mm b].
    diverged : ndarray of bool
        True where the integration itself diverged (|p~| past the limit, or a record that kept
        growing): what ``status`` reports. The LTV sweep's other unbounded frequencies, where
        its periodic state is unstable, are found from the multipliers without integrating.
    settled : ndarray of bool
        False where the first record at the frequency was not yet a steady state: it was
        approaching a stable periodic orbit (and was restarted on it) or sitting on an
        unstable one (and was followed to where it went); the record in the result is the
        steady state.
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
    lyapunov_error: np.ndarray
    attractor: np.ndarray
    orders: tuple
    static_force: float
    diverged: np.ndarray
    settled: np.ndarray

    def _order_stat(self, name: str) -> np.ndarray:
        return np.array([getattr(o, name) for o in self.orders], dtype=float)

    @property
    def dynamic_factor(self) -> np.ndarray:
        """Largest dynamic mesh force over the static one, per frequency."""
        return dynamic_factor(self._order_stat("force_max"), self.static_force)

    @property
    def status(self) -> Status:
        """``Status.OK`` when the integration stayed bounded at every frequency, else ``Status.DIVERGED``."""
        return Status.DIVERGED if self.diverged.any() else Status.OK

    @property
    def failed_omega(self) -> float | None:
        """First frequency at which the integration diverged."""
        return float(self.omega[self.diverged][0]) if self.diverged.any() else None

    def to_columns(self) -> dict[str, np.ndarray]:
        """Sweep table as its columns: omega, direction, rms, mean, min, max, impact, period,
        status, floquet_max, floquet_kind, lyapunov, lyapunov_error, attractor, settled; with the order
        content, mesh_force_max, mesh_force_rms, dynamic_factor, separation_fraction,
        back_contact_fraction."""
        columns = {
            "omega": self.omega,
            "direction": np.full(self.omega.size, self.direction, dtype=object),
            "rms": self.rms,
            "mean": self.mean,
            "min": self.min,
            "max": self.max,
            "impact": self.impact,
            "period": self.period.astype(np.int64),
            "status": np.where(self.unbounded, Status.UNBOUNDED.value, Status.OK.value).astype(object),
            "floquet_max": self.floquet_max,
            "floquet_kind": self.floquet_kind,
            "lyapunov": self.lyapunov,
            "lyapunov_error": self.lyapunov_error,
            "attractor": self.attractor,
            "settled": self.settled,
        }
        if self.orders:
            columns["mesh_force_max"] = self._order_stat("force_max")
            columns["mesh_force_rms"] = self._order_stat("force_rms")
            columns["dynamic_factor"] = self.dynamic_factor
            columns["separation_fraction"] = self._order_stat("separation")
            columns["back_contact_fraction"] = self._order_stat("back_contact")
        return columns

    def to_pandas(self):
        """Sweep table (:meth:`to_columns`) as a DataFrame."""
        return _frame(self.to_columns())

    def orders_columns(self) -> dict[str, np.ndarray]:
        """Order table (docs/nvh.md) as its columns: omega, direction, period, order, amplitude,
        phase, force_amplitude, force_phase; one row per frequency and order."""
        counts = [o.order.size for o in self.orders]
        p = np.concatenate([o.p for o in self.orders]) if self.orders else np.zeros(0, complex)
        force = np.concatenate([o.force for o in self.orders]) if self.orders else np.zeros(0, complex)
        return {
            "omega": np.repeat(self.omega, counts),
            "direction": np.full(p.size, self.direction, dtype=object),
            "period": np.repeat(self.period.astype(np.int64), counts),
            "order": np.concatenate([o.order for o in self.orders]) if self.orders else np.zeros(0),
            "amplitude": np.abs(p),
            "phase": np.angle(p),
            "force_amplitude": np.abs(force),
            "force_phase": np.angle(force),
        }

    def orders_to_pandas(self):
        """Order table (:meth:`orders_columns`) as a DataFrame."""
        return _frame(self.orders_columns())

    def poincare_columns(self) -> dict[str, np.ndarray]:
        """Poincaré points as columns: omega, direction, point (index in the record), p, dp."""
        n_omega, n_points, _ = self.section.shape
        return {
            "omega": np.repeat(self.omega, n_points),
            "direction": np.full(n_omega * n_points, self.direction, dtype=object),
            "point": np.tile(np.arange(n_points, dtype=np.int64), n_omega),
            "p": self.section[:, :, 0].ravel(),
            "dp": self.section[:, :, 1].ravel(),
        }

    def poincare_to_pandas(self):
        """Poincaré points (:meth:`poincare_columns`) as a DataFrame."""
        return _frame(self.poincare_columns())


def _frame(columns: dict):
    """A DataFrame of ``columns`` (pandas is loaded only where a DataFrame is asked for)."""
    import pandas as pd

    return pd.DataFrame(columns)


def _stacked(tables: list[dict]) -> dict[str, np.ndarray]:
    """The rows of several tables of the same columns, one after the other."""
    return {name: np.concatenate([t[name] for t in tables]) for name in tables[0]}


def sweep(
    mesh: MeshModel,
    pair: GearPairParameters,
    omegas: np.ndarray,
    options: SolverOptions = SolverOptions(),
    *,
    nonlinear: bool = True,
    initial: tuple[float, float] | None = None,
    direction: str = "up",
    discretisation: Discretisation | None = None,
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
        Starting state; the static equilibrium by default (NLTV only: see below).
    direction : str
        Label stored with the result.
    discretisation : Discretisation, optional
        The case's steps and coefficient tables (built from ``mesh``, ``pair`` and
        ``options.steps_per_period`` when not given).

    Notes
    -----
    The NLTV sweep starts each frequency from the state the previous one reached; with
    ``options.stability`` its records are settled (see ``_Settler``): a record approaching a
    periodic orbit is restarted on it, one next to an unstable orbit follows where it goes,
    so that no label depends on the transient's length. The LTV equation is linear and
    periodic: at each frequency it has one periodic state, stable or not
    (:func:`gearpipe.stability.linear_periodic_orbit`). Where it is stable the record starts on
    it (period one, its multipliers); where it is not, the response grows without bound
    whatever the start, and the frequency is ``unbounded`` without being integrated.
    """
    omegas = np.ascontiguousarray(omegas, dtype=np.float64)
    disc = discretisation or Discretisation(mesh, pair, options.steps_per_period)
    p0, v0 = initial if initial is not None else (pair.static_equilibrium(nonlinear), 0.0)
    n = len(omegas)
    steps = np.array([disc.steps(w) for w in omegas], dtype=np.int64)
    mark = options.on_divergence == "mark"
    recording = record_options(options)
    stiffness = {}  # k~ of both flanks at the record samples, by steps per period
    linear = None if nonlinear else [linear_periodic_orbit(disc, w, options) for w in omegas]
    linear_unbounded = np.zeros(n, dtype=bool) if linear is None else np.array([not o.stable for o in linear])

    def state_orders(out, states, n_steps):
        """Poincaré period and order content of each frequency the kernel reached (0 and None
        for the others)."""
        if n_steps not in stiffness:
            stiffness[n_steps] = node_stiffness(mesh, n_steps)
        orders = np.full(out.rms.size, None, dtype=object)
        periods = np.zeros(out.rms.size, dtype=np.int64)
        for j in np.flatnonzero(np.isfinite(out.rms)):
            periods[j] = poincare_period(out.section[j], options.max_period, options.period_tol)
            orders[j] = record_orders(
                states[j, 0], states[j, 1], n_steps, periods[j], options.max_order, stiffness[n_steps], pair, nonlinear
            )
        return orders, periods

    def run(first: int, last: int, p: float, v: float):
        """The kernel's arrays (by name; with ``period`` and ``orders``, the Poincaré period and
        order content of each record) and final state of the sweep over omegas[first:last]
        from (p, v): kernel calls over runs of frequencies with the same steps per period (as
        many as :data:`RECORD_BUFFER` needs), each from the state the previous one reached, or
        for the LTV sweep one call per frequency whose orbit is stable, from that orbit (the
        others stay unset). After a divergence the sweep stops there, or (``mark``) goes on
        from the sweep's initial state."""
        record = _unset_record(last - first, options.record_periods)
        final = np.array([p, v], dtype=float)
        orders = np.full(last - first, None, dtype=object)
        periods = np.zeros(last - first, dtype=np.int64)
        a = first
        while a < last:
            n_steps = int(steps[a])
            b = a + int(np.argmax(np.append(steps[a:last] != steps[a], True)))
            b = min(b, a + max(1, RECORD_BUFFER // (16 * options.record_periods * n_steps)))
            if linear is not None:
                if linear_unbounded[a]:
                    a += 1
                    continue
                b, final = a + 1, linear[a].state.copy()
            states = np.empty((b - a, 2, options.record_periods * n_steps))
            out = sweep_kernel(
                omegas[a:b],
                sweep_table(disc.table(n_steps), omegas[a:b]),
                step_options(nonlinear, n_steps, options),
                recording,
                float(final[0]),
                float(final[1]),
                states,
            )
            k = slice(a - first, b - first)
            for f in PER_FREQUENCY:
                record[f][k] = getattr(out, f)
            orders[k], periods[k] = state_orders(out, states, n_steps)
            final = out.final
            if out.diverged.any():
                if not mark:
                    break  # the kernel stopped at the diverging frequency
                a += int(np.argmax(out.diverged)) + 1  # the kernel stopped there: go on after it
                final = np.array([p0, v0], dtype=float)
            else:
                a = b
        record["orders"], record["period"] = orders, periods
        return record, final

    record, final = run(0, n, p0, v0)
    floquet_max, floquet_kind = np.full(n, np.nan), np.full(n, "", dtype=object)
    lyapunov, lyapunov_error = np.full(n, np.nan), np.full(n, np.nan)
    transient, settled = np.zeros(n, dtype=bool), np.ones(n, dtype=bool)
    if options.stability and linear is not None:
        for i, orbit in enumerate(linear):
            if orbit.status is Status.CONVERGED:
                floquet_max[i], floquet_kind[i] = orbit.largest_multiplier, orbit.kind
    elif options.stability:
        settle = _Settler(mesh, pair, options, disc, run, record, final)
        floquet_max, floquet_kind, transient = settle.all(omegas)
        final, settled = settle.final, settle.settled
        lyapunov, lyapunov_error = settle.lyapunov, settle.lyapunov_error
    diverged = record["diverged"] | (record["growth"] > options.max_growth)
    unbounded = diverged | linear_unbounded
    for f in STATISTICS:
        record[f][unbounded] = np.nan
    section = record["section"]
    impact = np.array([_impact(u, m, nonlinear) for u, m in zip(unbounded, record["min"])], dtype=object)
    period = np.where(unbounded, 0, record["period"])
    if options.stability:
        # A periodic state's largest exponent is the growth rate of its largest Floquet
        # multiplier over the n periods of its orbit (exact to the shooting tolerance); the
        # tangent-vector estimate is needed only for the others (the settler has already
        # estimated it for those it classified by it).
        rate = ~unbounded & (period >= 1) & np.isfinite(floquet_max) & ~transient
        lyapunov[rate] = np.log(floquet_max[rate]) * omegas[rate] / (2.0 * np.pi * period[rate])
        lyapunov_error[rate] = 0.0
        for i in np.flatnonzero(~unbounded & ~rate & ~np.isfinite(lyapunov)):
            lyapunov[i], lyapunov_error[i] = lyapunov_exponent(
                disc, float(omegas[i]), section[i, 0], nonlinear, options
            )
    attractor = np.array(
        [
            attractor_class(k, lam, u, options.lyapunov_tol, err)
            for k, lam, u, err in zip(period, lyapunov, unbounded, lyapunov_error)
        ],
        dtype=object,
    )
    attractor[transient & ~unbounded] = "transient"
    orders = tuple(
        o if (o is not None and not u) else StateOrders.unbounded(options.max_order)
        for o, u in zip(record["orders"], unbounded | ~np.isfinite(record["rms"]))
    )
    return SweepResult(
        direction,
        omegas,
        record["rms"],
        record["mean"],
        record["min"],
        record["max"],
        impact,
        period,
        section,
        record["start"],
        final,
        unbounded,
        floquet_max,
        floquet_kind,
        lyapunov,
        lyapunov_error,
        attractor,
        orders,
        static_mesh_force(pair),
        diverged,
        settled | unbounded,
    )


def _unset(shape, dtype) -> np.ndarray:
    """An array of ``shape`` holding NaN (False for booleans): a frequency not yet swept."""
    return np.zeros(shape, dtype=bool) if dtype == np.bool_ else np.full(shape, np.nan)


def _unset_record(n: int, record_periods: int) -> dict[str, np.ndarray]:
    """The kernel's per-frequency arrays (:data:`PER_FREQUENCY`) for ``n`` frequencies not yet
    swept: NaN, and False for ``diverged``."""
    shapes = {"section": (n, record_periods, 2), "start": (n, 2)}
    return {f: _unset(shapes.get(f, (n,)), np.bool_ if f == "diverged" else float) for f in PER_FREQUENCY}


def _impact(unbounded: bool, p_min: float, nonlinear: bool) -> str:
    """Impact class of a swept state.

    An unbounded NLTV oscillation about a finite mean reaches the back side: ``double``.
    The LTV model has no backlash: while in contact the NLTV p~ is the LTV one + 1, so an LTV
    state is ``none`` where its contact force k~ p~ stays compressive (p~ ≥ 0: the NLTV model
    has the same state, shifted) and ``single`` where it turns tensile (the NLTV model would
    separate there), as it does where the LTV response grows without bound; it cannot tell
    whether the back side would be reached, so an LTV state is never ``double``.
    """
    if not nonlinear:
        return "single" if unbounded or not p_min >= 0.0 else "none"
    if unbounded:
        return "double"
    return impact_class(p_min)


def _monotone(d: np.ndarray) -> bool:
    """True when the mean of ``d`` over the quarters of a record grows or shrinks from each
    quarter to the next (as the distance from an orbit a record leaves or approaches does)."""
    if len(d) < 4:  # too short to have quarters
        return False
    steps = np.diff([c.mean() for c in np.array_split(d, 4)])
    return bool(np.all(steps > 0)) or bool(np.all(steps < 0))


#: After a redo, the settler sweeps the frequencies that follow again a few at a time, only as
#: far as it gets before the next redo (each redo would otherwise sweep the rest again):
#: RESWEEP_FIRST, then twice as many each time, up to RESWEEP_CHUNK (redos come in runs of
#: frequencies).
RESWEEP_FIRST, RESWEEP_CHUNK = 1, 32
#: Records the settler integrates at one frequency at most, the first included: each further
#: one extends the transient, restarts it on the orbit it approaches or lets it leave the
#: unstable orbit it sits on.
MAX_RECORDS = 2 * (MAX_EXTENSIONS + 1)


@dataclass(frozen=True)
class _Verdict:
    """What the settler makes of one record: the largest Floquet multiplier and its kind (NaN
    and "" where there is none to report), and what to do next: ``steady`` (nothing: the
    record is the steady state), ``extend`` (integrate on from where it ended), ``restart``
    (on ``orbit``, the stable orbit it approaches) or ``leave`` (``orbit``, the unstable orbit
    it sits on, from ``state``, its point in phase with ``orbit.state``)."""

    largest: float = np.nan
    kind: str = ""
    action: str = "steady"
    orbit: object = None
    state: object = None


class _Settler:
    """Floquet multipliers of an NLTV sweep's states, in sweep order, with unsteady records redone.

    A record with a Poincaré period n is compared with the period-n orbit found by shooting
    from its first Poincaré point. Where that orbit is unstable (a multiplier beyond
    ``UNIT_CIRCLE_TOL``) the record is about to leave it: it is pushed off along the unstable
    direction and integrated until it has left (:func:`gearpipe.stability.leave_orbit`), and
    what it reaches is recorded instead. Where the orbit is stable but the record's distance
    from it exceeds the period tolerance and keeps shrinking, it gets another transient.

    A record without a period is looked at for the orbit it approaches
    (:func:`gearpipe.stability.approached_orbit`): if a stable period-n orbit (n ≤
    ``max_period``) is found that the record approaches at the rate its multipliers predict,
    the record is restarted on that orbit (``settled`` false: the first record had not
    settled); one that hugs an unstable orbit is let leave it, as above. Only a record that no
    such orbit attracts gets a Lyapunov exponent here; one negative beyond its error bar is
    periodic by definition, so the record is extended and looked at again. Each frequency
    gets at most ``MAX_RECORDS`` records; the rest of the sweep is redone from where the last
    ends (a few frequencies at a time, up to the next redo). A record still on an unstable
    orbit after that is marked transient.
    """

    def __init__(self, mesh, pair, options, disc, run, record, final):
        self.mesh, self.pair, self.options, self.disc, self.run = mesh, pair, options, disc, run
        self.record, self.final = record, final  # the kernel's arrays by name, updated in place
        self.section, self.start, self.unbounded = record["section"], record["start"], record["diverged"]
        n = len(self.start)
        self.lyapunov, self.lyapunov_error = np.full(n, np.nan), np.full(n, np.nan)
        self.settled = np.ones(n, dtype=bool)

    def _end(self, i: int):
        """State reached at the end of frequency i."""
        return self.start[i + 1] if i + 1 < len(self.start) else self.final

    def _assess(self, omega: float, i: int) -> _Verdict:
        """What record i is (see :class:`_Verdict`)."""
        o = self.options
        self.lyapunov[i] = self.lyapunov_error[i] = np.nan
        if self.unbounded[i] or not self.record["growth"][i] <= o.max_growth:
            return _Verdict()
        x = self.section[i]
        n = int(self.record["period"][i])  # found with the record (run)
        if n >= 1:
            orbit = self._shoot(omega, x[0], n)
            if orbit.status is not Status.CONVERGED:
                return _Verdict()
            found = _Verdict(orbit.largest_multiplier, orbit.kind)
            if not orbit.stable:
                return dataclasses.replace(found, action="leave", orbit=orbit, state=x[0])
            if n > 1 and minimal_period(self.disc, omega, orbit, True, o) < n:
                # The record approaches a shorter orbit from alternate sides: restart it there.
                return dataclasses.replace(found, action="restart", orbit=orbit)
            d = np.linalg.norm(x[::n] - orbit.state, axis=1)
            # Within half the period tolerance: a record that approaches its orbit from alternate
            # sides (a multiplier near -1) has points 2d apart, which must still count as one.
            settled = d.max() <= 0.5 * o.period_tol * (1.0 + float(np.max(np.ptp(x, axis=0))))
            return dataclasses.replace(found, action="steady" if settled or not _monotone(d) else "extend")
        approach = approached_orbit(self.mesh, self.pair, omega, x, o, discretisation=self.disc)
        if approach is not None:
            orbit = approach.orbit
            found = _Verdict(orbit.largest_multiplier, orbit.kind, orbit=orbit)
            if approach.attracting:
                return dataclasses.replace(found, action="restart")
            if not orbit.stable and approach.sitting:
                return dataclasses.replace(found, action="leave", state=x[-1])
        # No periodic orbit attracts the record: its exponent decides (see _settle).
        return _Verdict(action="free")

    def _shoot(self, omega, guess, n):
        # the map the sweep integrated at omega: its discretisation
        return shoot(self.mesh, self.pair, omega, guess, n, self.options, discretisation=self.disc)

    def _redo(self, first: int, last: int, state) -> None:
        """Sweep omegas[first:last] again from ``state`` and store it in place."""
        record, final = self.run(first, last, *state)
        for f in (*PER_FREQUENCY, "orders", "period"):
            if f != "start":
                self.record[f][first:last] = record[f]
        self.start[first + 1 : last] = record["start"][1:]
        if last == len(self.start):
            self.final = final
        elif last < len(self.start):
            self.start[last] = final

    def _unset_from(self, first: int) -> None:
        for f in PER_FREQUENCY:
            self.record[f][first:] = _unset((), self.record[f].dtype)
        self.record["period"][first:] = 0

    def _settle(self, i: int, w: float) -> tuple[float, str, bool]:
        """Assess and redo record i until it is a steady state (or ``MAX_RECORDS`` records);
        returns its largest multiplier and kind, and whether it is still transient.

        A redo starts from the end of the previous record (``extend``), the approached orbit
        (``restart``) or where the state went after leaving its unstable orbit (``leave``).
        A record that no periodic orbit attracts (``free``) is extended once to confirm that it
        is not on its way to an orbit (a record passing from an orbit it left to one it
        approaches shows neither; chaos may be a transient that ends on an orbit after a few
        hundred periods), and for as long as its exponent is negative beyond its error bar (it
        contracts: periodic by definition).
        Frequency i keeps its start, where the sweep reached it.
        """
        o = self.options
        confirmed = False
        for _ in range(MAX_RECORDS - 1):
            verdict = self._assess(w, i)
            if verdict.action == "free":
                if confirmed:  # the first free record is extended whatever its exponent
                    lam, err = lyapunov_exponent(self.disc, w, self.section[i, 0], True, o)
                    self.lyapunov[i], self.lyapunov_error[i] = lam, err
                    if exponent_class(lam, err, o.lyapunov_tol) != "contracting":
                        return np.nan, "", False
                confirmed, state = True, self._end(i)
            elif verdict.action == "steady":
                return verdict.largest, verdict.kind, False
            elif verdict.action == "extend":
                state = self._end(i)
            elif verdict.action == "restart":
                state = verdict.orbit.state
            else:
                state = leave_orbit(self.disc, w, verdict.orbit, verdict.state, True, o)
            if verdict.action in ("restart", "leave"):
                self.settled[i] = False
            self._redo(i, i + 1, state)
        verdict = self._assess(w, i)
        if verdict.action == "leave" and self.record["period"][i] < 1:
            # Pushed off unstable orbits again and again, it wanders among them: no periodic
            # orbit attracts it, so its exponent decides (the sweep estimates it, as for the
            # last free record).
            return np.nan, "", False
        return verdict.largest, verdict.kind, verdict.action == "leave"

    def all(self, omegas):
        n = len(omegas)
        largest, kind, transient = np.full(n, np.nan), np.full(n, "", dtype=object), np.zeros(n, dtype=bool)
        stale = n  # the records from here on start from a state that a redo has since changed
        chunk = RESWEEP_FIRST
        for i, w in enumerate(omegas):
            if i >= stale:  # sweep on from start[i] a few frequencies at a time, as far as needed
                stale = min(n, i + chunk)
                chunk = min(2 * chunk, RESWEEP_CHUNK)
                self._redo(i, stale, self.start[i])
                if self.options.on_divergence != "mark" and self.unbounded[i:stale].any():
                    self._unset_from(stale)  # the kernel stopped at the divergence
                    stale = n
            end = self._end(i).copy()
            largest[i], kind[i], transient[i] = self._settle(i, float(w))
            redone = not np.array_equal(end, self._end(i), equal_nan=True)
            if redone and i + 1 < n:
                if self.unbounded[i] and self.options.on_divergence != "mark":
                    self._unset_from(i + 1)  # the kernel stops at a divergence
                    stale = n
                else:
                    if self.unbounded[i]:  # marked: the sweep goes on from its initial state
                        self.start[i + 1] = self.start[0]
                    stale, chunk = i + 1, RESWEEP_FIRST  # _redo left start[i + 1] where i now ends
        return largest, kind, transient


@dataclass(frozen=True)
class FrequencyResponse:
    """Increasing, decreasing and LTV sweeps of one case on one grid.

    ``parameters`` are carried into the sweep table as columns; with ``scales`` (an
    exact-model case's :class:`gearpipe.case.PhysicalScales`) the tables also have the physical
    columns (:func:`gearpipe.orders.add_physical_columns`).
    """

    up: SweepResult
    down: SweepResult
    ltv: SweepResult
    parameters: dict = field(default_factory=dict)
    scales: object = None

    @property
    def sweeps(self) -> tuple[SweepResult, SweepResult, SweepResult]:
        return (self.up, self.down, self.ltv)

    @property
    def status(self) -> Status:
        """``Status.OK`` when every sweep stayed bounded, else ``Status.DIVERGED``."""
        return Status.OK if all(s.status is Status.OK for s in self.sweeps) else Status.DIVERGED

    def check(self, policy: str, case: str, options: SolverOptions = SolverOptions()) -> Status:
        """The status; with ``policy="raise"`` a :class:`~gearpipe.status.StatusError` naming
        ``case``, the sweep and the frequency if a sweep diverged (see :func:`gearpipe.status.enforce`;
        ``options`` only for the divergence limit the message names)."""
        check_policy(policy)
        for s in self.sweeps:
            if s.status is not Status.OK:
                enforce(
                    s.status,
                    policy,
                    f"case {case}",
                    f"the {s.direction} sweep diverged at omega = {s.failed_omega:g} (|p~| passed "
                    f"{options.divergence_limit:g} or kept growing); if the case is parametrically unstable there, "
                    "set solver.on_divergence: mark to record such frequencies as unbounded",
                )
        return self.status

    def to_columns(self) -> dict[str, np.ndarray]:
        """Sweep table (docs/tables.md) as its columns: one row per (direction, omega), plus the
        case parameters."""
        columns = _stacked([s.to_columns() for s in self.sweeps])
        n = columns["omega"].size
        for key, value in self.parameters.items():
            columns[key] = np.full(n, value, dtype=object if isinstance(value, str) else None)
        return columns if self.scales is None else add_physical_columns(columns, self.scales)

    def to_pandas(self):
        """Sweep table (:meth:`to_columns`) as a DataFrame."""
        return _frame(self.to_columns())

    def poincare_columns(self) -> dict[str, np.ndarray]:
        """Poincaré table (docs/tables.md) for all three sweeps, as its columns."""
        return _stacked([s.poincare_columns() for s in self.sweeps])

    def poincare_to_pandas(self):
        """Poincaré table (:meth:`poincare_columns`) as a DataFrame."""
        return _frame(self.poincare_columns())

    def orders_columns(self) -> dict[str, np.ndarray]:
        """Order table (docs/nvh.md) for all three sweeps, as its columns; with ``scales``, its
        physical columns."""
        columns = _stacked([s.orders_columns() for s in self.sweeps])
        return columns if self.scales is None else add_physical_columns(columns, self.scales)

    def orders_to_pandas(self):
        """Order table (:meth:`orders_columns`) as a DataFrame."""
        return _frame(self.orders_columns())

    def plot(self, ax=None, **kwargs):
        """Draw the frequency response into ``ax`` (a new figure if None); keywords and the
        returned Axes as :func:`gearpipe.figures.plot_frequency_response`."""
        from .figures import plot_frequency_response

        return plot_frequency_response(self.to_pandas(), ax, **kwargs)


def frequency_response(
    mesh: MeshModel,
    pair: GearPairParameters,
    grid: FrequencyGrid = FrequencyGrid(),
    options: SolverOptions = SolverOptions(),
    parameters: dict | None = None,
    *,
    discretisation: Discretisation | None = None,
    scales=None,
) -> FrequencyResponse:
    """Increasing and decreasing NLTV sweeps and the LTV sweep of one case.

    ``parameters`` (the case's flat parameters) are carried into the table as columns, and
    ``scales`` add the physical columns (see :class:`FrequencyResponse`); ``discretisation``
    as for :func:`sweep`.
    """
    omegas = grid.values()
    disc = discretisation or Discretisation(mesh, pair, options.steps_per_period)  # one for the three sweeps
    up = sweep(mesh, pair, omegas, options, direction="up", discretisation=disc)
    down_start = tuple(up.final) if np.all(np.isfinite(up.final)) and not up.unbounded[-1] else None
    down = sweep(mesh, pair, omegas[::-1], options, initial=down_start, direction="down", discretisation=disc)
    ltv = sweep(mesh, pair, omegas, options, nonlinear=False, direction="ltv", discretisation=disc)
    return FrequencyResponse(up, down, ltv, dict(parameters or {}), scales)
