"""Compiled fixed-step integrator for Eq. (6a) on tabulated coefficients.

The integrator takes a whole number of classical Runge–Kutta (RK4) steps per excitation
period, so the RK stages fall on the same 2·n_steps mesh phases in every period. The
coefficients of Eq. (6a) are therefore tabulated once per case and step count
(:func:`coefficient_table`) and the compiled loop does no trigonometry and never calls back
into Python; any mesh model works, because the loop only sees the table.

The dead zone makes the right-hand side continuous with a jump in its slope at p~ = ±1. A
step across such a kink loses two orders of RK4 accuracy, so a step whose end points lie in
different contact states is redone in pieces split at each crossing (located on the cubic
Hermite interpolant of the piece; a step can cross both kinks). Inside a step the
coefficients come from the quadratic through the table values at the step's start, middle
and end: it never reaches into the neighbouring steps, so it stays exact to O(h³) where the
mesh model itself is only piecewise smooth (the spline nodes of the exact model, which
:class:`Discretisation` puts on step boundaries). The split steps are O(1) per period, so
the method stays fourth order through impacts (see ``benchmarks/bench_sweep.py``).

With two flanks (docs/model.md §4a) back-side contact has its own coefficients, so the
vector field also jumps at p~ = −1: the same splitting puts that jump on a piece boundary,
each piece uses the coefficients of its side; the Jacobian of a split step, by central
differences of the step itself, then holds the saltation matrix of the crossing. The kernels
take the coefficients as one named tuple
(:class:`KernelTable`), drive and coast arrays side by side; with one flank both are the same,
and ``flanks`` = 1 lets the unsplit steps read the drive half without picking a side.

:class:`Discretisation` also chooses the steps per period at each frequency: the configured
number, raised where a step would be too long for RK4 against the free oscillation of the
mesh (low frequencies).
"""

from __future__ import annotations

import numpy as np

from ._kernels import KernelTable, RecordOptions, StepOptions, SweepTable
from .eom import Eq6aCoefficients, GearPairParameters, eq6a_coefficients
from .errors import GearpipeError
from .mesh import HarmonicMeshModel, MeshModel, flanks

#: Fewest RK4 steps per cycle of the fastest free motion of Eq. (6a) (rate bound of
#: :class:`Discretisation`): h·rate ≤ 2π/16 ≈ 0.39, far inside RK4's stability limit (2.8 on
#: the imaginary axis) and as fine as 32 steps per period give at ω~ = 0.5.
MIN_STEPS_PER_CYCLE = 16


def _contiguous(c: Eq6aCoefficients, coast=None) -> Eq6aCoefficients:
    arrays = (np.ascontiguousarray(a, dtype=np.float64) for a in (c.theta, c.damping, c.stiffness, c.load, c.d2e))
    return Eq6aCoefficients(*arrays, coast=coast)


def coefficient_table(mesh: MeshModel, pair: GearPairParameters, n_steps: int) -> Eq6aCoefficients:
    """Coefficients of Eq. (6a) at the 2·n_steps RK stage phases θ_k = π k / n_steps."""
    for flank in flanks(mesh):  # a harmonic the table cannot resolve would alias silently
        if isinstance(flank, HarmonicMeshModel):
            flank.check_resolution(n_steps)
    c = eq6a_coefficients(mesh, pair, np.pi * np.arange(2 * n_steps) / n_steps)
    return _contiguous(c, None if c.coast is None else _contiguous(c.coast))


def step_options(nonlinear: bool, n_steps: int, options) -> StepOptions:
    """The kernels' bundle of the discrete map: NLTV (dead zone) or LTV, ``n_steps`` RK4 steps
    per period, and the divergence limit and kink location of ``options`` (:class:`SolverOptions`)."""
    return StepOptions(
        1.0 if nonlinear else 0.0, int(n_steps), float(options.divergence_limit), bool(options.locate_kinks)
    )


def record_options(options) -> RecordOptions:
    """The sweep kernel's record settings from ``options`` (:class:`SolverOptions`)."""
    return RecordOptions(
        int(options.transient_periods),
        int(options.record_periods),
        float(options.max_growth),
        False,
        float(options.settle_tol),
        int(options.max_period),
    )


def _both(drive: np.ndarray, coast: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(np.concatenate([drive, coast], axis=-1))


def kernel_table(table: Eq6aCoefficients, omega: float) -> KernelTable:
    """The kernels' bundle of ``table`` at frequency ``omega``."""
    b = table.back
    return KernelTable(
        _both(table.damping, b.damping),
        _both(table.stiffness, b.stiffness),
        _both(table.excitation(omega), b.excitation(omega)),
        table.damping.size,
        1 if table.coast is None else 2,
    )


def sweep_table(table: Eq6aCoefficients, omegas) -> SweepTable:
    """The sweep kernel's bundle of ``table`` at frequencies ``omegas``."""
    b = table.back
    q = np.array([np.concatenate([table.excitation(w), b.excitation(w)]) for w in omegas])
    return SweepTable(
        _both(table.damping, b.damping),
        _both(table.stiffness, b.stiffness),
        q,
        table.damping.size,
        1 if table.coast is None else 2,
    )


class Discretisation:
    """Steps per period and coefficient tables of one case, by frequency.

    At ω~ the step count is the smallest whole number N ≥ ``steps_per_period`` such that

    * the step h = 2π/(ω~ N) resolves the fastest free motion of Eq. (6a):
      h · max(c/2 + sqrt(c²/4 + s)) ≤ 2π / MIN_STEPS_PER_CYCLE (c, s of the table; the bound
      is the largest eigenvalue modulus of the Jacobian in contact). This only raises N at
      low frequency, where a period holds many free oscillations;
    * every breakpoint of the mesh model (``mesh.breakpoints``: phases where its derivatives
      jump, such as spline nodes) lies on a step boundary, so that no RK step straddles one.
      N is then a multiple of the number of evenly spaced breakpoints.

    Parameters
    ----------
    mesh, pair
        Mesh model and Eq. (6) groups of the case.
    steps_per_period : int
        The configured (smallest) number of RK4 steps per excitation period.
    """

    def __init__(self, mesh: MeshModel, pair: GearPairParameters, steps_per_period: int):
        self.mesh, self.pair, self.steps_per_period = mesh, pair, int(steps_per_period)
        self._tables: dict[int, Eq6aCoefficients] = {}
        breaks = np.sort(np.mod(np.asarray(getattr(mesh, "breakpoints", ()), dtype=float), 2 * np.pi))
        self._breaks = breaks
        if breaks.size and not np.allclose(breaks, 2 * np.pi * np.arange(breaks.size) / breaks.size, rtol=0, atol=1e-9):
            raise GearpipeError(
                "mesh model breakpoints must be evenly spaced over the mesh cycle from θ = 0 "
                "(so that they can lie on RK step boundaries)"
            )
        # The stiffness and damping do not depend on ω~: one table gives the rate bound.
        t = self.table(self._aligned(self.steps_per_period))
        self.rate = max(
            float(np.max(0.5 * f.damping + np.sqrt(0.25 * f.damping**2 + np.abs(f.stiffness)))) for f in (t, t.back)
        )

    def _aligned(self, n: int) -> int:
        k = self._breaks.size
        return n if k == 0 or n % k == 0 else -(-n // k) * k

    def steps(self, omega: float) -> int:
        """RK4 steps per excitation period at ``omega``."""
        need = MIN_STEPS_PER_CYCLE * self.rate / float(omega)  # steps per period the rate bound asks
        m = max(1, int(np.ceil(need / self.steps_per_period - 1e-12)))
        return self._aligned(m * self.steps_per_period)

    def table(self, n_steps: int) -> Eq6aCoefficients:
        """Coefficient table for ``n_steps`` steps per period (cached)."""
        if n_steps not in self._tables:
            self._tables[n_steps] = coefficient_table(self.mesh, self.pair, n_steps)
        return self._tables[n_steps]

    def at(self, omega: float) -> tuple[int, Eq6aCoefficients]:
        """Steps per period and coefficient table at ``omega``."""
        n = self.steps(omega)
        return n, self.table(n)

    def kernel_arguments(self, omega: float, nonlinear: bool, options) -> tuple[KernelTable, StepOptions]:
        """The one-frequency kernels' table and step options at ``omega``: the NLTV or LTV map of
        the sweep there (``options``: :class:`SolverOptions`)."""
        n, table = self.at(omega)
        return kernel_table(table, omega), step_options(nonlinear, n, options)
