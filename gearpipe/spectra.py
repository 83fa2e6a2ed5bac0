"""Spectra of steady-state responses against mesh order."""

from __future__ import annotations

import numpy as np


def amplitude_spectrum(p: np.ndarray, samples_per_period: int) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum of ``p`` (mean removed) against mesh order.

    ``p`` holds a whole number of excitation (mesh) periods sampled ``samples_per_period``
    times each, so no window is needed for periodic states: a period-n state shows lines at
    multiples of 1/n of the mesh order, at exact bins when the record holds a multiple of n
    periods.

    Returns
    -------
    order : ndarray
        Frequency over the mesh frequency [-].
    amplitude : ndarray
        Amplitude of each harmonic [same unit as p]; a pure A cos(...) shows as A.
    """
    p = np.asarray(p, dtype=float)
    n = p.size
    spectrum = np.fft.rfft(p - p.mean()) / n
    amplitude = np.abs(spectrum)
    amplitude[1:] *= 2.0
    if n % 2 == 0:
        amplitude[-1] /= 2.0  # the Nyquist bin has no mirror image
    order = np.arange(amplitude.size) * samples_per_period / n
    return order, amplitude
