"""Drive and coast flanks with their own mesh parameters (docs/model.md §4a)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from conftest import BASELINE, POWERLAW_TABLES, case

from gearpipe._kernels import StepOptions, run_periods
from gearpipe.case import Case, mesh_from_condensed
from gearpipe.config import check_schema, load_config, parse_config
from gearpipe.eom import eq6a_coefficients
from gearpipe.errors import GearpipeError
from gearpipe.integrate import Discretisation, kernel_table
from gearpipe.mesh import HarmonicMeshModel, TwoFlankMesh
from gearpipe.options import FrequencyGrid, SolverOptions
from gearpipe.reference import dop853_flow, dop853_record
from gearpipe.stability import shoot
from gearpipe.sweep import sweep
from gearpipe.tca.condense import COAST_COLUMNS, condense, mesh_groups, with_coast
from gearpipe.tca.contact import read_contact_table

#: A coast flank unlike the drive one in every term: stiffer on average, other stiffness and
#: rotation-radius harmonics, another kinematic error.
COAST = {"ka_1": 0.2, "phik_1": 0.5, "ea_1": 0.3, "phie_1": 0.0, "lpa_1": 0.05, "phip_1": 1.0}
COAST_MEANS = {"km": 1.3, "lpm": 1.05}
LIGHT = FrequencyGrid(0.7, 0.8, 0.05)  # Tp~ = 0.2: period-one double-sided impacts here


def two_flanks(Tp, coast=COAST, means=COAST_MEANS):
    drive, pair = case(Tp=Tp)
    coast_model = HarmonicMeshModel.from_parameters({**BASELINE, "Tp": Tp, **coast}, means)
    return drive, TwoFlankMesh(drive, coast_model), pair


def test_equal_flanks_reproduce_the_one_flank_model_bit_for_bit():
    # Reference: the one-flank model. A coast flank equal to the drive flank (a separate but
    # equal model, so the kernels read the coast arrays) gives identical sweeps, multipliers
    # and Lyapunov exponents on this machine, at double-sided impacts.
    drive, _, pair = two_flanks(0.2)
    twin = TwoFlankMesh(drive, HarmonicMeshModel.from_parameters({**BASELINE, "Tp": 0.2}))
    options = SolverOptions(stability=True, transient_periods=100, record_periods=16, max_period=8)
    a, b = (sweep(m, pair, LIGHT.values(), options) for m in (drive, twin))
    assert (a.impact == "double").any()
    for name in ("rms", "mean", "min", "max", "section", "floquet_max", "lyapunov"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name


@pytest.fixture(scope="module")
def impacting_orbit():
    """The period-one, double-sided impacting orbit of the asymmetric pair at ω~ = 0.75."""
    drive, mesh, pair = two_flanks(0.2)
    r = sweep(mesh, pair, LIGHT.values(), SolverOptions(transient_periods=200, record_periods=16, max_period=8))
    i = int(np.argmin(abs(r.omega - 0.75)))
    assert r.impact[i] == "double" and r.period[i] == 1
    orbit = shoot(mesh, pair, 0.75, r.section[i, 0], 1, SolverOptions(steps_per_period=256))
    assert orbit.status == "converged"
    return drive, mesh, pair, orbit


def test_impacting_orbit_rms_agrees_with_dop853_split_at_the_switches(impacting_orbit):
    # Reference: scipy DOP853 at rtol 1e-11 of the two-flank equation, restarted at every
    # crossing of p~ = ±1 with the coefficients of the side entered. The orbit closes (it is
    # periodic) and gearpipe's record over one period has the same rms.
    drive, mesh, pair, orbit = impacting_orbit
    w = 0.75
    n, table = Discretisation(mesh, pair, 256).at(w)
    out_p, out_v = np.empty(n), np.empty(n)
    run_periods(*orbit.state, w, kernel_table(table, w), StepOptions(1.0, n, 1e3, True), 1, out_p, out_v)
    assert out_p.min() < -1.0  # back-side contact
    ref = dop853_record(mesh, pair, w, orbit.state, 1, switching=True)
    np.testing.assert_allclose(ref.final, orbit.state, atol=1e-6)
    assert out_p.std() == pytest.approx(ref.rms, rel=1e-5)
    # The coast flank matters here: the one-flank model's rms from the same state differs.
    assert abs(dop853_record(drive, pair, w, orbit.state, 1, switching=True).rms - ref.rms) > 1e-2


def test_impacting_orbit_floquet_multipliers_agree_with_dop853_finite_differences(impacting_orbit):
    # Reference: the monodromy matrix by central differences of the DOP853 period map (split
    # at the switches, rtol 1e-12, offsets 1e-5), against gearpipe's variational equations
    # with the saltation matrix at p~ = −1. Without the saltation term the two disagree,
    # because damping and excitation jump there when the flanks differ. The offsets are not
    # smaller because the DOP853 map, restarted at each switch, carries errors of about 1e-9
    # that change with the last digits of the state: over offsets of 1e-6 they made the
    # differences wander by 1e-3 between two states of the same orbit 1e-9 apart.
    _, mesh, pair, orbit = impacting_orbit
    w, eps = 0.75, 1e-5
    fd = np.column_stack(
        [
            (dop853_flow(mesh, pair, w, orbit.state + d, 1) - dop853_flow(mesh, pair, w, orbit.state - d, 1))
            / (2 * eps)
            for d in (np.array([eps, 0.0]), np.array([0.0, eps]))
        ]
    )
    np.testing.assert_allclose(orbit.monodromy, fd, atol=2e-4 * np.abs(fd).max())
    mu_fd = np.sort(np.abs(np.linalg.eigvals(fd)))
    np.testing.assert_allclose(np.sort(np.abs(orbit.multipliers)), mu_fd, rtol=1e-3)


def test_huge_mean_load_never_separates_and_equals_the_drive_only_and_linear_models():
    # Reference: with Tp~ = 50 the teeth never separate, so f(p~) = p~ − 1 throughout and the
    # response is the LTV model's (Eq. 8) shifted by 1; the coast flank is never used, so the
    # two-flank model equals the drive-only one exactly.
    drive, mesh, pair = two_flanks(50.0)
    w = FrequencyGrid(0.6, 1.4, 0.4).values()
    options = SolverOptions(transient_periods=150, record_periods=8, max_period=4)
    two = sweep(mesh, pair, w, options)
    one = sweep(drive, pair, w, options)
    ltv = sweep(drive, pair, w, options, nonlinear=False)
    assert (two.min > 1.0).all() and (two.impact == "none").all()
    assert np.array_equal(two.rms, one.rms) and np.array_equal(two.section, one.section)
    np.testing.assert_allclose(two.rms, ltv.rms, rtol=1e-8)
    np.testing.assert_allclose(two.mean, ltv.mean + 1.0, rtol=1e-10)


# ---- exact mesh model: a coast-flank contact table per load case -----------------------------

ROOT = Path(__file__).resolve().parents[1]


def reversed_load(cells, deflection=1.0):
    """The drive flank's contact table written as a coast table, load reversed: normals along
    the reversed force, transmission errors along them; the deflection scaled."""
    e = cells["e_unloaded"]
    return cells.assign(
        nx=-cells["nx"],
        ny=-cells["ny"],
        nz=-cells["nz"],
        e_unloaded=-e,
        e_loaded=-e + deflection * (cells["e_loaded"] - e),
    )


@pytest.fixture(scope="module")
def t125():
    config = load_config(ROOT / "config" / "config.yaml")
    cells = read_contact_table(ROOT / POWERLAW_TABLES / "T125.csv", config.gear_pair)
    return config, cells, condense(cells, config.gear_pair)


def test_coast_table_is_condensed_like_the_drive_one_and_scaled_by_its_means(t125):
    # Reference: the drive flank's own cells, written with the load reversed, are the same
    # flank: coast λp~, λg~, k~, e~ equal the drive ones. With 0.8 times the deflection the
    # stiffness is F_total/deflection (Eq. 24), 1/0.8 times the drive one.
    config, cells, drive = t125
    same = with_coast(drive, reversed_load(cells), config.gear_pair)
    # The same with the normals along the load on the pinion (the convention of gearpipe.tca).
    tca_style = with_coast(
        drive, reversed_load(cells).assign(nx=cells["nx"], ny=cells["ny"], nz=cells["nz"]), config.gear_pair
    )
    for col, coast_col in COAST_COLUMNS.items():
        np.testing.assert_allclose(same[coast_col], drive[col], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(tca_style[coast_col], drive[col], rtol=1e-9, atol=1e-12)
    stiff = with_coast(drive, reversed_load(cells, 0.8), config.gear_pair)
    np.testing.assert_allclose(stiff["coast_k_t"], drive["k_t"] / 0.8, rtol=1e-9)
    with pytest.raises(GearpipeError, match="roll angles"):
        with_coast(drive, cells[cells["roll_angle"] < cells["roll_angle"].max()], config.gear_pair)


@pytest.mark.parametrize("mesh_kind", ["exact", "harmonic_1"])
def test_exact_model_with_an_equal_coast_table_reproduces_the_drive_only_sweep(t125, mesh_kind):
    # Reference: the one-flank exact (and first-harmonic) model; coast columns equal to the
    # drive ones give bit-identical sweeps. A stiffer coast flank gives a two-flank model.
    config, cells, drive = t125
    spec = config.case("exact_mesh_vs_harmonic", f"load_case-T125_mesh-{mesh_kind}")
    groups = mesh_groups(drive, config.gear_pair, cells["pinion_torque"].iloc[0]).to_dict()
    equal = drive.assign(**{coast_col: drive[col] for col, coast_col in COAST_COLUMNS.items()})
    one, two = mesh_from_condensed(drive, mesh_kind), mesh_from_condensed(equal, mesh_kind)
    assert isinstance(two, TwoFlankMesh) and not isinstance(one, TwoFlankMesh)
    options = SolverOptions(steps_per_period=64, transient_periods=40, record_periods=8, max_period=4)
    w = FrequencyGrid(1.0, 1.1, 0.05).values()
    a, b = (sweep(m, spec.pair(groups), w, options) for m in (one, two))
    assert np.array_equal(a.rms, b.rms) and np.array_equal(a.section, b.section)
    stiff = mesh_from_condensed(with_coast(drive, reversed_load(cells, 0.8), config.gear_pair), mesh_kind)
    c = eq6a_coefficients(stiff, spec.pair(groups), np.linspace(0, 2 * np.pi, 64, endpoint=False))
    assert c.back.stiffness.mean() == pytest.approx(c.stiffness.mean() / 0.8, rel=0.02)


def test_config_names_a_coast_table_per_load_case_and_the_cli_condenses_it(tmp_path, t125):
    config, cells, drive = t125
    reversed_load(cells, 0.8).to_csv(tmp_path / "T125_coast.csv", index=False)
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg["exact"]["load_cases"] = {
        "T125": {"drive": str(ROOT / POWERLAW_TABLES / "T125.csv"), "coast": str(tmp_path / "T125_coast.csv")},
        "T200": "data/hypoid/T200_drive.csv",
    }
    del cfg["exact"]["tca_load_cases"]  # the same names, computed by gearpipe's TCA
    cfg["studies"] = {"s": {"model": "exact", "vary": {"load_case": ["T125", "T200"]}}}
    cfg["details"] = {}
    check_schema(cfg)
    wf = parse_config(cfg)
    assert wf.load_cases["T200"] == "data/hypoid/T200_drive.csv" and "T200" not in wf.coast_tables
    assert wf.coast_tables["T125"] == str(tmp_path / "T125_coast.csv")
    pair = json.dumps(cfg["exact"]["gear_pair"])
    out = tmp_path / "T125.parquet"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "gearpipe",
            "condense",
            wf.load_cases["T125"],
            "--coast",
            wf.coast_tables["T125"],
            "--pair",
            pair,
            "--out",
            str(out),
            "--groups",
            str(tmp_path / "g.parquet"),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert r.returncode == 0, r.stderr
    table = pd.read_parquet(out)
    np.testing.assert_allclose(table["coast_k_t"], drive["k_t"] / 0.8, rtol=1e-9)


def test_harmonic_config_coast_block_defaults_to_the_drive_flank():
    # Reference: Eq. (6a) coefficients of the flanks computed from the same keys by hand.
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg["baseline"]["coast"] = {"ka_1": 0.2, "km": 1.3}
    cfg["studies"] = {"s": {"vary": {"Tp": [0.2], "coast.ea_1": [0.5, 0.1]}}}
    cfg["details"] = {}
    check_schema(cfg)
    study = parse_config(cfg).studies["s"]
    spec = study.case("Tp-0.2_coast.ea_1-0.1")
    mesh = Case.from_spec(spec).mesh
    assert isinstance(mesh, TwoFlankMesh)
    theta = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    c, base = mesh.coast.evaluate(theta), cfg["baseline"]
    np.testing.assert_allclose(c.k, 1.3 + 0.2 * np.cos(theta + base["phik_1"]), rtol=1e-14)
    np.testing.assert_allclose(c.e, 0.1 * np.cos(theta + base["phie_1"]), rtol=1e-14)
    np.testing.assert_array_equal(c.lambda_p, mesh.drive.evaluate(theta).lambda_p)  # left out: drive value
    cfg["baseline"]["coast"] = {"ka_1": 1.4, "km": 1.3}
    with pytest.raises(GearpipeError, match="coast-flank ka_j amplitudes add up to 1.4 ≥ their mean 1.3"):
        parse_config(cfg)
    cfg["baseline"]["coast"] = {"kb_1": 0.1}
    with pytest.raises(GearpipeError, match="baseline.coast: unknown key 'kb_1'"):
        check_schema(cfg)


def test_continuation_follows_the_two_flank_orbits(impacting_orbit):
    # Reference: DOP853 split at the switches. Points of the continued period-one branch of
    # the asymmetric pair with back-side contact are periodic orbits of the two-flank equation.
    from gearpipe.continuation import continue_case
    from gearpipe.options import ContinuationOptions

    _, mesh, pair, orbit = impacting_orbit
    result = continue_case(
        mesh, pair, 0.75, orbit.state, (0.72, 0.78), ContinuationOptions(max_doublings=0, max_points=60)
    )
    b = result.branches[0]
    assert min(b.omega) <= 0.72 + 1e-9 and max(b.omega) >= 0.78 - 1e-9
    back = [i for i, s in enumerate(b.stats) if s[2] < -1.0]
    assert back
    for i in back[:: max(1, len(back) // 2)]:
        x = np.asarray(b.state[i])
        np.testing.assert_allclose(dop853_flow(mesh, pair, b.omega[i], x, 1), x, atol=1e-6)


def test_coast_table_carries_the_pinion_torque_with_either_sign_and_no_other(tmp_path, t125):
    # Reference: the torque balance of the drive table (its cell forces carry pinion_torque).
    # A coast table may have its normals either way round, so its moment about the pinion axis
    # may be ±pinion_torque; a drive table with reversed normals, or a coast table whose loads
    # are off by a factor 2, is still refused.
    config, cells, _ = t125
    pair = config.gear_pair
    for name, table in (("reversed", reversed_load(cells)), ("tca", cells)):
        path = tmp_path / f"{name}.csv"
        table.drop(columns=[c for c in table.columns if c.startswith("_")]).to_csv(path, index=False)
        read_contact_table(path, pair, flank="coast")
    path = tmp_path / "reversed.csv"
    with pytest.raises(GearpipeError, match="the cell forces exert"):
        read_contact_table(path, pair)
    double = reversed_load(cells).assign(f=2 * cells["f"])
    double.drop(columns=[c for c in double.columns if c.startswith("_")]).to_csv(tmp_path / "double.csv", index=False)
    with pytest.raises(GearpipeError, match=r"or its negative: a coast table"):
        read_contact_table(tmp_path / "double.csv", pair, flank="coast")
