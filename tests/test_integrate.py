"""Accuracy of the compiled integrator against independent references (issue item 4)."""

import numpy as np
import pytest
from conftest import case, convergence_order

from gearpipe.options import FrequencyGrid, SolverOptions
from gearpipe.reference import dop853_record
from gearpipe.sweep import sweep


def linear_amplitude(omega, ea, xi, eta):
    """Closed-form steady-state amplitude of p~'' + 2ξ(1+η)p~' + p~ = const + ω~² ea cos(ω~t~ + φ)."""
    return omega**2 * ea / np.sqrt((1 - omega**2) ** 2 + (2 * xi * (1 + eta) * omega) ** 2)


def test_linear_case_matches_closed_form_rms():
    # Reference: with ka_1 = λa_1 = 0 and p~ > 1 throughout, Eq. (6a) is a damped linear
    # oscillator under harmonic forcing; its rms (mean removed) is amplitude / sqrt(2).
    mesh, pair = case(ka_1=0.0, lpa_1=0.0, lga_1=0.0, ea_1=0.1)
    omegas = FrequencyGrid(0.25, 2.5, 0.25).values()
    result = sweep(mesh, pair, omegas, SolverOptions(steps_per_period=256))
    assert result.status == "ok"
    assert np.all(result.min > 1.0), "the reference needs a state without separation"
    expected = linear_amplitude(omegas, 0.1, pair.xi, pair.eta) / np.sqrt(2)
    np.testing.assert_allclose(result.rms, expected, rtol=1e-6)
    # The mean is the static equilibrium 1 + Tp~(1+η) of docs/model.md §2.
    np.testing.assert_allclose(result.mean, pair.static_equilibrium(), rtol=1e-9)
    assert set(result.impact) == {"none"} and set(result.period) == {1}
    # Without separation the dead zone only shifts p~ by 1: the LTV response is the same motion.
    ltv = sweep(mesh, pair, omegas, SolverOptions(steps_per_period=256), nonlinear=False)
    np.testing.assert_allclose(ltv.rms, result.rms, rtol=1e-9)
    np.testing.assert_allclose(ltv.mean, result.mean - 1, rtol=1e-9)


def test_baseline_sweep_matches_dop853_at_period_one_points(up_sweep):
    mesh, pair, result = up_sweep(2.0)  # the baseline over the default grid, default options
    options = SolverOptions()
    assert result.status == "ok"
    chosen = [0.5, 0.95, 1.0, 1.05, 1.5]  # 0.95-1.05 separate (single-sided impacts)
    index = [int(np.argmin(np.abs(result.omega - w))) for w in chosen]
    assert {result.impact[i] for i in index} >= {"none", "single"}
    for i in index:
        assert result.period[i] == 1
        # Reference: DOP853 at rtol 1e-11 (gearpipe.reference) from the state at the start of
        # the recorded periods, over the same window.
        ref = dop853_record(mesh, pair, result.omega[i], result.section[i, 0], options.record_periods)
        # The requirement is 1e-4; measured agreement is about 1e-8.
        assert result.rms[i] == pytest.approx(ref.rms, rel=1e-6), result.omega[i]


def test_kink_location_restores_fourth_order(baseline):
    # Reference: Richardson — against the 1024-step result the error of a fourth-order method
    # falls as h^4. Without splitting steps at p~ = ±1 the order drops; with it, it is kept.
    mesh, pair = baseline
    omegas = np.array([1.0])
    start = (pair.static_equilibrium(), 0.0)
    rms = {}
    for n in (32, 64, 128, 256, 1024):
        r = sweep(mesh, pair, omegas, SolverOptions(steps_per_period=n, transient_periods=300), initial=start)
        assert r.impact[0] == "single"
        rms[n] = r.rms[0]
    steps = (32, 64, 128, 256)
    errors = [abs(rms[n] - rms[1024]) for n in steps]
    # Measured: a fitted order of about 4.1 with splitting (successive error ratios about 17),
    # ratios 1.3 to 28 (erratic) without.
    order = convergence_order(steps, errors)
    assert order > 3.6, (order, errors)


def test_kernels_load_without_scipy_linalg_which_stays_importable():
    # Reference: sys.modules of a fresh interpreter. numba's BLAS probe imported scipy.linalg
    # into every job (a third of its first kernel call); no kernel uses BLAS, so the kernels
    # module loads numba's array math with the probe failing, and scipy.linalg (which the
    # contact solver and the reference integrator use) must still import afterwards.
    import subprocess
    import sys

    code = (
        "import sys, gearpipe._kernels, numba.np.arraymath as a\n"
        "assert 'scipy.linalg' not in sys.modules and not a._HAVE_BLAS\n"
        "import scipy.linalg, scipy.optimize\n"
        "assert scipy.linalg.solve([[2.0]], [4.0])[0] == 2.0\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
