"""Mesh models: the time-varying mesh parameters of a gear pair on the mesh phase.

A mesh model answers one question: given mesh phases θ (θ = ω~ t~, one mesh cycle is 2π),
what are the dimensionless mesh parameters λp~, λg~, k~, e~ and d²e~/dθ² there
(docs/model.md §2–§3)? Every model implements :class:`MeshModel`, so the solver never knows which
one it is given. The harmonic model of docs/model.md §3 lives here; an interpolated model built from
contact-analysis data implements the same interface.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from .errors import GearpipeError

#: Harmonic parameter families: amplitude key prefix -> (phase key prefix, mesh parameter).
HARMONIC_FAMILIES = {
    "lpa": ("phip", "lambda_p"),
    "lga": ("phig", "lambda_g"),
    "ka": ("phik", "k"),
    "ea": ("phie", "e"),
}
#: Keys of the means of a coast flank (docs/model.md §4a) -> :class:`HarmonicMeshModel` field.
MEAN_KEYS = {"lpm": "mean_lambda_p", "lgm": "mean_lambda_g", "km": "mean_k"}
_HARMONIC_KEY = re.compile(r"^(lpa|lga|ka|ea|phip|phig|phik|phie)_([1-9][0-9]*)$")
#: RK4 steps per period of a harmonic that the integrator needs to follow it. The coefficient
#: table holds 2·steps_per_period phases per mesh cycle, so harmonics of order ≥ steps_per_period
#: alias onto lower ones; well below that, four steps per period keep RK4 and the four-point
#: interpolation of the table meaningful.
STEPS_PER_HARMONIC = 4


def check_harmonic_order(key: str, order: int, steps_per_period: int) -> None:
    """Raise :class:`GearpipeError` naming ``key`` if harmonic ``order`` is too fast for
    ``steps_per_period`` RK4 steps per mesh cycle (fewer than :data:`STEPS_PER_HARMONIC` per
    period of the harmonic)."""
    if order * STEPS_PER_HARMONIC <= steps_per_period:
        return
    nodes = 2 * steps_per_period
    alias = min(order % nodes, nodes - order % nodes)
    aliased = (
        f", and the coefficient table of {nodes} mesh phases would alias it onto harmonic {alias}"
        if order >= steps_per_period
        else ""
    )
    raise GearpipeError(
        f"{key}: harmonic {order} needs steps_per_period ≥ {STEPS_PER_HARMONIC * order} "
        f"({STEPS_PER_HARMONIC} RK4 steps per period of the harmonic), got {steps_per_period}{aliased}"
    )


@dataclass(frozen=True)
class MeshValues:
    """Dimensionless mesh parameters sampled at mesh phases ``theta``.

    Attributes
    ----------
    theta : ndarray
        Mesh phase [rad]; one mesh cycle is 2π.
    lambda_p, lambda_g : ndarray
        Directional rotation radii over their mean values, λp~ and λg~ [-].
    k : ndarray
        Mesh stiffness over its mean value, k~ [-].
    e : ndarray
        Kinematic transmission error over the backlash half-width, e~ [-].
    d2e : ndarray
        Second derivative d²e~/dθ² [-]; the excitation of Eq. (6a) is −ω~² d2e.
    """

    theta: np.ndarray
    lambda_p: np.ndarray
    lambda_g: np.ndarray
    k: np.ndarray
    e: np.ndarray
    d2e: np.ndarray


@runtime_checkable
class MeshModel(Protocol):
    """Interface shared by all mesh models.

    A mesh model is periodic in θ with period 2π and evaluates its parameters at any phase.
    One that is only piecewise smooth may also have ``breakpoints``, the phases where its
    derivatives jump; the integrator then puts them on step boundaries.
    """

    def evaluate(self, theta: np.ndarray) -> MeshValues:
        """Return the mesh parameters at mesh phases ``theta`` [rad]."""
        ...


@dataclass(frozen=True)
class Harmonic:
    """One Fourier term ``amplitude * cos(order * θ + phase)``."""

    order: int
    amplitude: float
    phase: float = 0.0


def _series(terms: tuple[Harmonic, ...], theta: np.ndarray, derivative: int = 0) -> np.ndarray:
    """Sum of ``terms`` (or its ``derivative``-th derivative, 0 or 2) at ``theta``."""
    out = np.zeros_like(theta, dtype=float)
    for t in terms:
        factor = 1.0 if derivative == 0 else -(t.order**2)
        out += factor * t.amplitude * np.cos(t.order * theta + t.phase)
    return out


@dataclass(frozen=True)
class HarmonicMeshModel:
    """Fourier-series mesh model of docs/model.md §3 (Eqs. 9–16), any number of harmonics.

    λp~ = 1 + Σ λpa_j cos(jθ + φp_j), λg~ = 1 + Σ λga_j cos(jθ + φg_j),
    k~ = 1 + Σ ka_j cos(jθ + φk_j), e~ = Σ ea_j cos(jθ + φe_j).

    Keeping only order-1 terms gives the fundamental-harmonic model; λpa = λga = 0 gives the
    spur-gear case of Eq. (18). The means are 1 by definition on the drive flank; a coast flank,
    scaled by the drive flank's means (docs/model.md §4a), may have others.
    """

    lambda_p: tuple[Harmonic, ...] = ()
    lambda_g: tuple[Harmonic, ...] = ()
    k: tuple[Harmonic, ...] = ()
    e: tuple[Harmonic, ...] = ()
    mean_lambda_p: float = 1.0
    mean_lambda_g: float = 1.0
    mean_k: float = 1.0

    @classmethod
    def from_parameters(
        cls, params: Mapping[str, float], means: Mapping[str, float] | None = None
    ) -> HarmonicMeshModel:
        """Build the model from flat case parameters such as ``ka_1``, ``phik_1``, ``ea_2``.

        Keys that are not harmonic parameters (``Tp``, ``xi``, ...) are ignored; a phase
        without an amplitude is an error, an amplitude without a phase has phase 0. ``means``
        may give ``lpm``, ``lgm``, ``km`` (the means of λp~, λg~, k~; 1 when left out).
        """
        means = {MEAN_KEYS[k]: float(v) for k, v in (means or {}).items()}
        terms: dict[str, dict[int, Harmonic]] = {name: {} for _, name in HARMONIC_FAMILIES.values()}
        phases = {}
        for key, value in params.items():
            m = _HARMONIC_KEY.match(key)
            if not m:
                continue
            prefix, order = m.group(1), int(m.group(2))
            if prefix in HARMONIC_FAMILIES:
                phase_prefix, name = HARMONIC_FAMILIES[prefix]
                phase = float(params.get(f"{phase_prefix}_{order}", 0.0))
                terms[name][order] = Harmonic(order, float(value), phase)
            else:
                phases[key] = (prefix, order)
        for key, (prefix, order) in phases.items():
            amp = next(a for a, (p, _) in HARMONIC_FAMILIES.items() if p == prefix)
            if f"{amp}_{order}" not in params:
                raise GearpipeError(f"phase '{key}' is given without its amplitude '{amp}_{order}'")
        return cls(**{name: tuple(t[j] for j in sorted(t)) for name, t in terms.items()}, **means)

    def check_resolution(self, steps_per_period: int) -> None:
        """Raise :class:`GearpipeError` naming the key of the highest harmonic (non-zero
        amplitude) if ``steps_per_period`` cannot follow it (:func:`check_harmonic_order`)."""
        prefix = {name: amp for amp, (_, name) in HARMONIC_FAMILIES.items()}
        terms = [
            (t.order, f"{prefix[name]}_{t.order}") for name in prefix for t in getattr(self, name) if t.amplitude != 0
        ]
        if terms:
            order, key = max(terms)
            check_harmonic_order(key, order, steps_per_period)

    def truncated(self, n_harmonics: int) -> HarmonicMeshModel:
        """The same model keeping harmonics of order ≤ ``n_harmonics`` only."""
        keep = lambda terms: tuple(t for t in terms if t.order <= n_harmonics)  # noqa: E731
        return HarmonicMeshModel(
            keep(self.lambda_p),
            keep(self.lambda_g),
            keep(self.k),
            keep(self.e),
            self.mean_lambda_p,
            self.mean_lambda_g,
            self.mean_k,
        )

    def evaluate(self, theta: np.ndarray) -> MeshValues:
        theta = np.asarray(theta, dtype=float)
        return MeshValues(
            theta=theta,
            lambda_p=self.mean_lambda_p + _series(self.lambda_p, theta),
            lambda_g=self.mean_lambda_g + _series(self.lambda_g, theta),
            k=self.mean_k + _series(self.k, theta),
            e=_series(self.e, theta),
            d2e=_series(self.e, theta, derivative=2),
        )


def _periodic_spline(theta: np.ndarray, values: np.ndarray):
    from scipy.interpolate import CubicSpline

    return CubicSpline(np.append(theta, theta[0] + 2 * np.pi), np.append(values, values[0]), bc_type="periodic")


def _check_cycle(theta: np.ndarray) -> None:
    """Samples must be evenly spaced over one cycle [θ0, θ0 + 2π), θ0 anywhere."""
    step = np.diff(theta)
    if len(theta) < 2 or np.abs(step - 2 * np.pi / len(theta)).max() > 1e-9:
        raise GearpipeError("mesh samples must be evenly spaced over one cycle of 2π, end excluded")


@dataclass(frozen=True)
class InterpolatedMeshModel:
    """The "exact" mesh model: periodic cubic splines through condensed contact-analysis data.

    Periodic cubic splines are C² over the mesh cycle, so d²e~/dθ² is continuous (docs/model.md §4).

    Parameters
    ----------
    theta : array
        Mesh phases of the samples, evenly spaced over one cycle [θ0, θ0 + 2π), end excluded.
    lambda_p, lambda_g, k, e : array
        λp~, λg~, k~, e~ at those phases.
    """

    theta: np.ndarray
    lambda_p: np.ndarray
    lambda_g: np.ndarray
    k: np.ndarray
    e: np.ndarray

    def __post_init__(self):
        _check_cycle(np.asarray(self.theta, dtype=float))
        splines = {
            name: _periodic_spline(self.theta, getattr(self, name)) for name in ("lambda_p", "lambda_g", "k", "e")
        }
        object.__setattr__(self, "_splines", splines)

    @property
    def breakpoints(self) -> np.ndarray:
        """The spline nodes, where e~'' has slope jumps (phases [rad])."""
        return np.asarray(self.theta, dtype=float)

    def evaluate(self, theta: np.ndarray) -> MeshValues:
        theta = np.asarray(theta, dtype=float)
        start = float(self.theta[0])
        wrapped = start + np.mod(theta - start, 2 * np.pi)
        s = self._splines
        return MeshValues(
            theta, s["lambda_p"](wrapped), s["lambda_g"](wrapped), s["k"](wrapped), s["e"](wrapped), s["e"](wrapped, 2)
        )

    def harmonics(self, n_harmonics: int, keep_means: bool = False) -> HarmonicMeshModel:
        """Truncated Fourier series of the same samples: the N-harmonic model of this gear pair
        (``keep_means`` for a coast flank, whose means need not be 1)."""
        return harmonic_truncation(self.theta, self.lambda_p, self.lambda_g, self.k, self.e, n_harmonics, keep_means)


def fourier_terms(values: np.ndarray, n_harmonics: int, start: float = 0.0) -> tuple[Harmonic, ...]:
    """Terms a_j cos(jθ + φ_j), j = 1..n, of samples evenly spaced over one period from θ = ``start``."""
    spectrum = np.fft.rfft(np.asarray(values, dtype=float)) / len(values)
    if n_harmonics >= len(spectrum) - 1:
        raise GearpipeError(f"{n_harmonics} harmonics need more than {2 * n_harmonics} samples per mesh cycle")
    # The DFT sees cos(j(θ − start) + j·start + φ_j): remove j·start from its phase.
    return tuple(
        Harmonic(j, 2 * float(abs(spectrum[j])), float(np.angle(spectrum[j] * np.exp(-1j * j * start))))
        for j in range(1, n_harmonics + 1)
    )


def harmonic_truncation(
    theta, lambda_p, lambda_g, k, e, n_harmonics: int, keep_means: bool = False
) -> HarmonicMeshModel:
    """N-harmonic mesh model from samples of λp~, λg~, k~ (means 1) and e~ at phases ``theta``.

    The means are taken as 1 for λp~, λg~, k~ (they are normalised by their means), or with
    ``keep_means`` (a coast flank) are those of the samples, and dropped for e~ (only e~''
    enters Eq. 6a).
    """
    theta = np.asarray(theta, dtype=float)
    _check_cycle(theta)
    means = tuple(float(np.mean(v)) for v in (lambda_p, lambda_g, k)) if keep_means else (1.0, 1.0, 1.0)
    return HarmonicMeshModel(
        *(fourier_terms(v, n_harmonics, float(theta[0])) for v in (lambda_p, lambda_g, k, e)), *means
    )


@dataclass(frozen=True)
class TwoFlankMesh:
    """A drive and a coast flank with their own mesh parameters (docs/model.md §4a).

    Back-side contact (p~ ≤ −1) uses ``coast``, drive-side contact and separation ``drive``;
    both are scaled by the drive flank's means. :meth:`evaluate` gives the drive flank, so
    anything that only knows one flank sees the drive side.
    """

    drive: MeshModel
    coast: MeshModel

    @property
    def breakpoints(self) -> np.ndarray:
        """Phases where either flank's derivatives jump."""
        both = [np.asarray(getattr(m, "breakpoints", ()), dtype=float) for m in (self.drive, self.coast)]
        return np.unique(np.concatenate(both))

    def evaluate(self, theta: np.ndarray) -> MeshValues:
        return self.drive.evaluate(theta)


def flanks(mesh: MeshModel) -> tuple[MeshModel, MeshModel]:
    """(drive, coast) mesh models of ``mesh``; a one-flank model is both."""
    return (mesh.drive, mesh.coast) if isinstance(mesh, TwoFlankMesh) else (mesh, mesh)
