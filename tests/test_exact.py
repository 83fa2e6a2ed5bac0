"""The exact (interpolated) mesh model and exact-model cases through the same solver."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from conftest import BASELINE, POWERLAW_TABLES, case, convergence_order, workflow_copy

from gearpipe.mesh import HarmonicMeshModel, InterpolatedMeshModel, harmonic_truncation
from gearpipe.options import FrequencyGrid, SolverOptions
from gearpipe.sweep import sweep

ROOT = Path(__file__).resolve().parents[1]
TRUE = HarmonicMeshModel.from_parameters({**BASELINE, "ka_2": 0.03, "phik_2": 0.4, "ea_3": 0.1, "phie_3": -0.7})


def sampled(n):
    theta = 2 * np.pi * np.arange(n) / n
    v = TRUE.evaluate(theta)
    return InterpolatedMeshModel(theta, v.lambda_p, v.lambda_g, v.k, v.e)


def test_periodic_spline_converges_at_fourth_and_second_order():
    # Reference: the analytic Fourier series the samples come from. A cubic spline is fourth
    # order in its values and second order in its second derivative.
    theta = np.linspace(0, 4 * np.pi, 1001)
    exact = TRUE.evaluate(theta)
    nodes = (32, 64, 128)
    err = np.array(
        [
            (
                np.abs(sampled(n).evaluate(theta).k - exact.k).max(),
                np.abs(sampled(n).evaluate(theta).d2e - exact.d2e).max(),
            )
            for n in nodes
        ]
    )
    assert convergence_order(nodes, err[:, 0]) > 3.6
    assert convergence_order(nodes, err[:, 1]) > 1.8
    # Continuity of d2e across the end of the cycle (periodic C2).
    m = sampled(64)
    assert m.evaluate(np.array([2 * np.pi - 1e-9])).d2e[0] == pytest.approx(
        m.evaluate(np.array([0.0])).d2e[0], abs=1e-6
    )


def test_harmonic_truncation_recovers_the_harmonics():
    n = 64
    theta = 2 * np.pi * np.arange(n) / n
    v = TRUE.evaluate(theta)
    h = harmonic_truncation(theta, v.lambda_p, v.lambda_g, v.k, v.e, 3)
    x = np.linspace(0, 2 * np.pi, 50)
    for name in ("lambda_p", "lambda_g", "k", "e", "d2e"):
        np.testing.assert_allclose(getattr(h.evaluate(x), name), getattr(TRUE.evaluate(x), name), atol=1e-12)
    assert h.truncated(1).k[0].amplitude == pytest.approx(BASELINE["ka_1"])


def test_solver_takes_the_exact_model_through_the_same_interface():
    # The same gear pair as a Fourier series and as splines through 256 samples of it: the
    # sweeps must agree to the interpolation error.
    _, pair = case()
    omegas = FrequencyGrid(0.5, 1.5, 0.25).values()
    a = sweep(TRUE, pair, omegas, SolverOptions())
    b = sweep(sampled(256), pair, omegas, SolverOptions())
    np.testing.assert_allclose(b.rms, a.rms, rtol=1e-5)


def test_continuation_takes_the_exact_model_through_the_same_interface():
    # The folds of the spline model through 256 samples of a Fourier series are those of the
    # series itself, to the interpolation error.
    from gearpipe.continuation import continue_case

    _, pair = case()
    folds = []
    for mesh in (TRUE, sampled(256)):
        first = sweep(mesh, pair, np.array([0.5]), SolverOptions())
        folds.append(continue_case(mesh, pair, 0.5, first.section[0, 0], (0.5, 1.5)).folds)
    assert len(folds[0]) >= 1 and len(folds[1]) == len(folds[0])
    np.testing.assert_allclose(folds[1], folds[0], atol=1e-3)


@pytest.mark.slow
def test_exact_workflow_tables_carry_physical_units(tmp_path):
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg["grid"] = {"start": 1.9, "stop": 2.0, "step": 0.05}
    cfg["solver"] = {"steps_per_period": 64, "transient_periods": 40, "record_periods": 16, "max_period": 8}
    cfg["studies"] = {
        "exact_mean_load": {
            "model": "exact",
            "vary": {"load_case": ["T125", "T1000"]},
            "solver": {"on_divergence": "mark"},
            "continuation": True,
        }
    }
    cfg["details"] = {"loads": {"study": "exact_mean_load", "omega": [1.95]}}
    # Tables of one's own TCA program (here the old power-law ones) in place of gearpipe's TCA.
    cfg["exact"]["load_cases"] = {k: str(ROOT / POWERLAW_TABLES / f"{k}.csv") for k in ("T125", "T1000")}
    del cfg["exact"]["tca_load_cases"]
    workflow_copy(tmp_path, cfg)
    r = subprocess.run(
        [sys.executable, "-m", "snakemake", "--cores", "2", "--quiet"], cwd=tmp_path, capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr[-3000:]
    res = tmp_path / "results"
    groups = pd.read_parquet(res / "exact" / "condensed" / "T1000_groups.parquet").iloc[0]
    s = pd.read_parquet(res / "exact_mean_load" / "sweeps" / "load_case-T1000.parquet")
    np.testing.assert_allclose(s["mesh_frequency_hz"], s["omega"] * groups["omega_n"] / (2 * np.pi))
    np.testing.assert_allclose(s["pinion_speed_rpm"], s["mesh_frequency_hz"] * 60 / 10)
    assert (s["Tp"] == groups["Tp"]).all() and (s["load_case"] == "T1000").all()
    # Both damping values: ζ of the gear pair and ξ = ζ/(1+η) of Eq. (6a) (Eqs. 6c, 6d).
    assert (s["damping_ratio"] == 0.03).all()
    np.testing.assert_allclose(s["xi"], s["damping_ratio"] / (1 + s["eta"]), rtol=1e-14)
    t = pd.read_parquet(res / "details" / "loads-load_case-T1000" / "time.parquet")
    # Reference: equilibrium. Over whole periods the mean mesh force balances the pinion torque
    # through the mean rotation radius (to the λ~ and k~ variation: a few per cent).
    assert t["mesh_force_n"].mean() == pytest.approx(1000 / groups["lambda_pm"], rel=0.03)
    assert t["dte_um"].mean() > 0
    assert (res / "exact" / "mesh_parameters.png").is_file()
    assert (res / "exact_mean_load" / "continuation" / "load_case-T1000.parquet").is_file()
    assert (res / "exact_mean_load" / "stability" / "load_case-T1000.png").is_file()
    assert (res / "exact_mean_load" / "impact_map.png").is_file()


def test_spline_and_truncation_take_samples_that_start_anywhere_in_the_cycle():
    # Reference: the analytic Fourier series. Samples over [θ0, θ0 + 2π) of the same series must
    # give the same harmonics and, between the samples, the series to the interpolation error.
    n, start = 128, 0.37 - 4 * np.pi
    theta = start + 2 * np.pi * np.arange(n) / n
    v = TRUE.evaluate(theta)
    h = harmonic_truncation(theta, v.lambda_p, v.lambda_g, v.k, v.e, 3)
    x = np.linspace(-3, 9, 77)
    for name in ("lambda_p", "lambda_g", "k", "e", "d2e"):
        np.testing.assert_allclose(getattr(h.evaluate(x), name), getattr(TRUE.evaluate(x), name), atol=1e-12)
    spline = InterpolatedMeshModel(theta, v.lambda_p, v.lambda_g, v.k, v.e)
    np.testing.assert_allclose(spline.evaluate(theta + 6 * np.pi).k, v.k, rtol=1e-13)  # the samples, cycles later
    assert np.abs(spline.evaluate(x).k - TRUE.evaluate(x).k).max() < 1e-6
    assert np.abs(spline.evaluate(x).d2e - TRUE.evaluate(x).d2e).max() < 1e-2 * np.abs(TRUE.evaluate(x).d2e).max()


def test_mesh_phase_is_pinion_teeth_times_roll_angle_wherever_the_table_starts():
    # Reference: periodicity of the mesh. The contact state at roll angle φ + 2π/N_p is that at
    # φ, so a table that starts 5 roll steps later (the first rows moved one cycle on) describes
    # the same gear pair and must give the same mesh model at the same mesh phase θ = N_p φ.
    from gearpipe.config import load_config
    from gearpipe.tca.condense import condense
    from gearpipe.tca.contact import read_contact_table

    wf = load_config(ROOT / "config" / "config.yaml")
    cells = read_contact_table(ROOT / "data" / "hypoid" / "T500_drive.csv", wf.gear_pair)
    angles = np.sort(cells["roll_angle"].unique())
    later = cells.assign(
        roll_angle=np.where(
            cells["roll_angle"] < angles[5], cells["roll_angle"] + wf.gear_pair.mesh_cycle, cells["roll_angle"]
        )
    )
    models = []
    for table in (cells, later):
        c = condense(table, wf.gear_pair)
        np.testing.assert_allclose(c["theta"], wf.gear_pair.pinion_teeth * c["roll_angle"], rtol=1e-15)
        models.append(
            InterpolatedMeshModel(*(c[k].to_numpy() for k in ("theta", "lambda_p_t", "lambda_g_t", "k_t", "e_t")))
        )
    x = np.linspace(0, 4 * np.pi, 101)
    for name in ("lambda_p", "lambda_g", "k", "e", "d2e"):
        a, b = getattr(models[0].evaluate(x), name), getattr(models[1].evaluate(x), name)
        np.testing.assert_allclose(b, a, rtol=1e-11, atol=1e-11 * np.abs(a).max(), err_msg=name)
        a, b = getattr(models[0].harmonics(1).evaluate(x), name), getattr(models[1].harmonics(1).evaluate(x), name)
        np.testing.assert_allclose(b, a, rtol=1e-11, atol=1e-11 * np.abs(a).max(), err_msg=name)


def test_physical_mesh_force_uses_the_cases_damping_even_when_the_load_case_has_none():
    # Reference: Eq. (6d) solved for c_m with physical inertias: c_m = 2 I_p ωn ξ / λpm². The
    # load case's own ζ is 0 (c_m = 0 in its groups); the case runs at ξ = 0.03.
    from gearpipe.eom import GearPairParameters, dead_zone
    from gearpipe.steady_state import SteadyStateDetail, physical_response
    from gearpipe.tca.condense import MeshGroups

    I_p, I_g, lpm, lgm, k_mm, b = 0.002, 0.05, 0.036, 0.155, 3.0e8, 1e-5
    m_em = 1 / (lpm**2 / I_p + lgm**2 / I_g)
    omega_n, eta = np.sqrt(k_mm / m_em), lgm**2 * I_p / (lpm**2 * I_g)
    groups = MeshGroups(125.0, lpm, lgm, k_mm, m_em, omega_n, 0.0, 0.0, 0.0, eta, 0.65, b)
    pair = GearPairParameters(Tp=0.65, xi=0.03, eta=eta)
    t = np.linspace(0, 10, 41)
    p, dp = 1.2 + 0.5 * np.sin(t), 0.5 * np.cos(t)
    detail = SteadyStateDetail(1.0, "up", t, p, dp, np.zeros(41, bool), np.zeros(1), np.zeros(1), 1)
    mesh = HarmonicMeshModel()  # k~ = 1, e~ = 0
    force = physical_response(detail, mesh, pair, groups)["mesh_force_n"]
    c_m = 2 * I_p * omega_n * 0.03 / lpm**2
    np.testing.assert_allclose(force, k_mm * b * dead_zone(p) + c_m * b * omega_n * dp, rtol=1e-12)
