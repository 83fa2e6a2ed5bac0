"""Impact and periodicity classification, and the spectrum against mesh order."""

import numpy as np
import pytest

from gearpipe.classify import impact_class, poincare_period, steady_state_class
from gearpipe.spectra import amplitude_spectrum


def test_impact_classes_follow_model_thresholds():
    assert [impact_class(x) for x in (1.0, 1.5, 0.999, -0.999, -1.0, -3)] == [
        "none",
        "none",
        "single",
        "single",
        "double",
        "double",
    ]


@pytest.mark.parametrize("n", [1, 2, 3, 7, 32])
def test_period_n_sequences_are_found(n):
    rng = np.random.default_rng(n)
    orbit = rng.normal(size=(n, 2))
    section = np.tile(orbit, (64 // n + 1, 1))[:64]
    assert poincare_period(section, 32, 1e-6) == n
    # A perturbation far above the tolerance breaks the period.
    section[40] += 1e-3
    assert poincare_period(section, 32, 1e-6) == 0


def test_irrational_rotation_has_no_period():
    k = np.arange(64)
    angle = 2 * np.pi * k * (np.sqrt(5) - 1) / 2  # quasi-periodic: golden-mean rotation
    assert poincare_period(np.column_stack([np.cos(angle), np.sin(angle)]), 32, 1e-6) == 0
    assert steady_state_class(0) == "quasi-periodic-or-chaotic"
    assert steady_state_class(2) == "period-n" and steady_state_class(1) == "period-one"


def test_spectrum_lines_at_fractions_of_mesh_order():
    # p = 0.3 cos(mesh) + 0.1 cos(mesh/2 + 1): lines of those amplitudes at orders 1 and 1/2.
    samples, periods = 64, 8
    theta = 2 * np.pi * np.arange(samples * periods) / samples
    order, amplitude = amplitude_spectrum(2 + 0.3 * np.cos(theta) + 0.1 * np.cos(theta / 2 + 1), samples)
    assert amplitude[np.argmin(abs(order - 1))] == pytest.approx(0.3)
    assert amplitude[np.argmin(abs(order - 0.5))] == pytest.approx(0.1)
    assert amplitude[0] == pytest.approx(0, abs=1e-12)
    assert np.sum(amplitude > 1e-9) == 2
