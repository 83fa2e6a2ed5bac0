"""Spectra of steady-state responses against mesh order."""

from __future__ import annotations

import numpy as np


def fourier_coefficients(p: np.ndarray, samples_per_period: int) -> tuple[np.ndarray, np.ndarray]:
    """One-sided complex Fourier coefficients of ``p`` against mesh order.

    ``p`` holds a whole number of excitation (mesh) periods sampled ``samples_per_period``
    times each, so no window is needed for periodic states: a period-n state shows lines at
    multiples of 1/n of the mesh order, at exact bins when the record holds a multiple of n
    periods.

    Returns
    -------
    order : ndarray
        Frequency over the mesh frequency [-].
    coefficient : complex ndarray
        A e^{iφ} of each harmonic A cos(order·θ + φ), θ the mesh phase from the first sample
        [same unit as p]; at order 0 the mean.
    """
    p = np.asarray(p, dtype=float)
    n = p.size
    coefficient = np.fft.rfft(p) / n
    coefficient[1:] *= 2.0
    if n % 2 == 0:
        coefficient[-1] /= 2.0  # the Nyquist bin has no mirror image
    return np.arange(coefficient.size) * samples_per_period / n, coefficient


def amplitude_spectrum(p: np.ndarray, samples_per_period: int) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum of ``p`` (mean removed) against mesh order: the moduli of
    :func:`fourier_coefficients` (a pure A cos(...) shows as A), 0 at order 0."""
    order, coefficient = fourier_coefficients(p, samples_per_period)
    amplitude = np.abs(coefficient)
    amplitude[0] = 0.0
    return order, amplitude
