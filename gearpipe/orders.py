"""Mesh-order content, dynamic mesh force and dynamic factor of the swept steady states.

What an NVH engineer reads off a sweep (docs/nvh.md): the amplitude and phase of p~ and of the
dynamic mesh force at each mesh order, and how far the mesh force exceeds the static one. The
sweep kernel hands over the record it already integrated at each frequency (p~ and p~' at the
start of every RK4 step, mesh phase 0 at the record's start); this module reduces it.

The dynamic mesh force is the stiffness and damping terms of the mesh (docs/model.md §1, §4a),
made dimensionless with the mean mesh stiffness and the backlash half-width,

    F~ = F/(k_mm b) = k~_s f(p~) + 2ξ(1+η) p~'

(c_m ωn/k_mm = 2ζ = 2ξ(1+η)), s the flank in contact: the coast flank's k~ in back-side contact
(p~ ≤ −1, NLTV only), the drive flank's otherwise. As in Eq. (6a) the viscous term acts across
the backlash too. At the static equilibrium p~ = 1 + Tp~(1+η) it is F~ = Tp~(1+η), which is
T_p/λpm in newtons: the dynamic factor is max F~ / (Tp~(1+η)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ._kernels import restoring_force  # the compiled f(p~): this module's kernel calls it
from .eom import GearPairParameters
from .mesh import MeshModel, flanks
from .spectra import fourier_coefficients


@numba.njit(cache=True)
def _force_pass(p, dp, drive_k, coast_k, damping, gap):
    """One pass over a record: F~ at every sample (sample m at the phase of k~ index
    m % drive_k.size), its largest value and rms (mean removed), and the samples separated and
    in back-side contact (LTV, ``gap`` = 0: with p~ < 0, and none)."""
    n, period = p.size, drive_k.size
    force = np.empty(n)
    top, s1, s2, separated, back = -np.inf, 0.0, 0.0, 0, 0
    ref = 0.0
    for m in range(n):
        x = p[m]
        k = coast_k[m % period] if (gap != 0.0 and x <= -1.0) else drive_k[m % period]
        f = k * restoring_force(x, gap) + damping * dp[m]
        force[m] = f
        if m == 0:
            ref = f  # shift, so the variance does not cancel against a large mean
        d = f - ref
        s1 += d
        s2 += d * d
        top = max(top, f)
        if gap != 0.0:
            separated += abs(x) < 1.0
            back += x <= -1.0
        else:
            separated += x < 0.0
    mean_d = s1 / n
    return force, top, np.sqrt(max(s2 / n - mean_d * mean_d, 0.0)), separated / n, back / n


def mesh_force(p, dp, drive_k, coast_k, pair: GearPairParameters, nonlinear: bool = True):
    """Dynamic mesh force F~ = k~_s f(p~) + 2ξ(1+η) p~' in units of k_mm b.

    ``drive_k``, ``coast_k``: k~ of the two flanks at the samples' mesh phases (equal for one
    flank), or over one period of a record of whole periods; the coast flank's applies in
    back-side contact (p~ ≤ −1) of the NLTV model. The LTV model (``nonlinear`` false) has
    f(p~) = p~ and always the drive flank.
    """
    arrays = (np.ascontiguousarray(a, dtype=np.float64) for a in (p, dp, drive_k, coast_k))
    return _force_pass(*arrays, 2.0 * pair.xi * (1.0 + pair.eta), 1.0 if nonlinear else 0.0)[0]


def static_mesh_force(pair: GearPairParameters) -> float:
    """Mesh force F~ of the static equilibrium, Tp~(1+η) [k_mm b] (T_p/λpm in newtons)."""
    return pair.Tp * (1.0 + pair.eta)


def node_stiffness(mesh: MeshModel, n_steps: int) -> tuple[np.ndarray, np.ndarray]:
    """k~ of the drive and the coast flank at the step starts θ = 2π s/n_steps, s = 0..n_steps−1:
    the mesh phases of the sweep's record samples."""
    theta = 2.0 * np.pi * np.arange(n_steps) / n_steps
    drive, coast = flanks(mesh)
    k = drive.evaluate(theta).k
    return k, (k if coast is drive else coast.evaluate(theta).k)


@dataclass(frozen=True)
class StateOrders:
    """Order content and mesh-force statistics of one swept state.

    Attributes
    ----------
    order : ndarray
        Mesh orders 1/m, 2/m, ... up to ``max_order``; m is the state's period n, or for a state
        without one the number of recorded periods (the bins of the record's spectrum).
    p, force : complex ndarray
        One-sided Fourier coefficients A e^{iφ} of p~ [b] and of F~ [k_mm b] at those orders:
        p~ ≈ mean + Σ A cos(order·θ + φ), θ = ω~ t~ the mesh phase from the record's start.
    force_max, force_rms : float
        Largest F~ over the record, and its rms with the mean removed [k_mm b].
    separation, back_contact : float
        Fraction of the record the teeth are separated (|p~| < 1) and in back-side contact
        (p~ ≤ −1). For the LTV model: the fraction with p~ < 0 (where its contact force turns
        tensile, so that the NLTV model would separate), and NaN (it cannot tell).
    """

    order: np.ndarray
    p: np.ndarray
    force: np.ndarray
    force_max: float
    force_rms: float
    separation: float
    back_contact: float

    @classmethod
    def unbounded(cls, max_order: int) -> StateOrders:
        """A diverged state: NaN at the integer orders 1..max_order."""
        nan = np.full(max_order, np.nan + 0j)
        return cls(np.arange(1.0, max_order + 1), nan, nan.copy(), np.nan, np.nan, np.nan, np.nan)


def _fold_coefficients(x: np.ndarray, samples: int, m: int, n_orders: int) -> np.ndarray:
    """Fourier coefficients at orders j/m (j = 1..n_orders) of ``x``, ``samples`` per period:
    the mean over the record of its m-period waveform, transformed. Exact for a state of period
    m, whose lines all fall on these bins (no window, no leakage)."""
    whole = (x.size // (m * samples)) * m * samples
    folded = x[:whole].reshape(-1, m * samples).mean(axis=0)
    return fourier_coefficients(folded, samples)[1][1 : n_orders + 1]


def record_orders(
    p: np.ndarray,
    dp: np.ndarray,
    n_steps: int,
    period: int,
    max_order: int,
    stiffness: tuple[np.ndarray, np.ndarray],
    pair: GearPairParameters,
    nonlinear: bool = True,
) -> StateOrders:
    """Reduce one recorded steady state (whole periods of ``n_steps`` samples from mesh phase 0).

    Parameters
    ----------
    p, dp : ndarray
        p~ and p~' at the start of every step of the record.
    n_steps : int
        Samples (RK4 steps) per excitation period.
    period : int
        The state's Poincaré period n (0: none; the record's spectrum is taken instead).
    max_order : int
        Highest mesh order kept.
    stiffness : (drive k~, coast k~)
        At the ``n_steps`` step starts (:func:`node_stiffness`).
    pair, nonlinear
        Gear-pair groups; NLTV or LTV model.
    """
    m = period if period >= 1 else p.size // n_steps
    force, top, rms, separated, back = _force_pass(
        p, dp, stiffness[0], stiffness[1], 2.0 * pair.xi * (1.0 + pair.eta), 1.0 if nonlinear else 0.0
    )
    n_orders = max_order * m
    order = np.arange(1, n_orders + 1) / m
    return StateOrders(
        order,
        _fold_coefficients(p, n_steps, m, n_orders),
        _fold_coefficients(force, n_steps, m, n_orders),
        float(top),
        float(rms),
        float(separated),
        float(back) if nonlinear else np.nan,
    )


def dynamic_factor(force_max, static: float):
    """Largest dynamic mesh force over the static one (:func:`static_mesh_force`); NaN without
    a static load."""
    force_max = np.asarray(force_max, dtype=float)
    return force_max / static if static > 0 else np.full(force_max.shape, np.nan)


#: Dimensionless columns and their physical versions in exact-model tables: (name, factor), the
#: factor a function of the load case's groups (:class:`gearpipe.tca.condense.MeshGroups`).
PHYSICAL = {
    "amplitude": ("amplitude_um", lambda g: g.b * 1e6),
    "force_amplitude": ("force_amplitude_n", lambda g: g.k_mm * g.b),
    "mesh_force_max": ("mesh_force_max_n", lambda g: g.k_mm * g.b),
    "mesh_force_rms": ("mesh_force_rms_n", lambda g: g.k_mm * g.b),
}


def add_physical_columns(df, scales):
    """Add the physical columns of an exact-model sweep or order table, in place, and return it:
    mesh frequency [Hz] and pinion speed [rpm] of each row (``scales.add_frequency_columns``),
    the frequency of each order line [Hz], p amplitudes in µm and mesh forces in N
    (:data:`PHYSICAL`). ``scales``: the case's :class:`gearpipe.case.PhysicalScales`."""
    scales.add_frequency_columns(df)
    if "order" in df:
        df["frequency_hz"] = df["order"] * df["mesh_frequency_hz"]
    for column, (name, factor) in PHYSICAL.items():
        if column in df:
            df[name] = df[column] * factor(scales.groups)
    return df
