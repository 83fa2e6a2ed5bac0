"""Mesh-order content, dynamic mesh force and dynamic factor of swept states (docs/nvh.md)."""

import json
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import case

from gearpipe.case import PhysicalScales
from gearpipe.cli import main
from gearpipe.columns import column
from gearpipe.eom import GearPairParameters
from gearpipe.mesh import HarmonicMeshModel
from gearpipe.options import FrequencyGrid, SolverOptions
from gearpipe.orders import add_physical_columns, static_mesh_force
from gearpipe.reference import dop853_samples
from gearpipe.sweep import frequency_response, sweep
from gearpipe.tables import read_table
from gearpipe.tca.condense import MeshGroups

ROOT = Path(__file__).resolve().parents[1]
#: Small and fast; the records still hold whole periods of every state.
FAST = SolverOptions(steps_per_period=128, transient_periods=150, record_periods=16, max_period=8, stability=False)


@pytest.fixture(scope="module")
def light_load():
    """Tp~ = 0.2 baseline swept up over 0.9..1.0: period one at 0.9, period two at 1.0
    (as in test_sweep), with single-sided impacts."""
    mesh, pair = case(Tp=0.2)
    return mesh, pair, sweep(mesh, pair, np.array([0.9, 0.95, 1.0]), SolverOptions())


def run_sweep(spec, folder, condensed=None) -> dict:
    """``gearpipe sweep`` of ``spec`` as the workflow runs it; the paths of its three tables."""
    out = {k: folder / f"{k}.parquet" for k in ("sweep", "poincare", "orders")}
    args = ["sweep", "--spec", spec.to_json(), "--out", str(out["sweep"]), "--poincare", str(out["poincare"])]
    condensed_arg = ["--condensed", str(condensed)] if condensed else []
    assert main([*args, *condensed_arg, "--orders", str(out["orders"])]) == 0
    return out


@pytest.mark.parametrize("omega, period", [(0.9, 1), (1.0, 2)])
def test_order_coefficients_match_an_fft_of_a_dop853_record(light_load, omega, period):
    # Reference: scipy DOP853 (rtol 1e-12, split at the contact switches) from the swept
    # Poincaré point over one period of the state, sampled 512 times per mesh period from its
    # dense output, and numpy's FFT of that: the coefficient at bin j is the line at order j/n.
    mesh, pair, result = light_load
    i = int(np.argmin(abs(result.omega - omega)))
    assert result.period[i] == period and result.impact[i] == "single"
    o = result.orders[i]
    y = dop853_samples(mesh, pair, omega, result.section[i, 0], period, 512)
    ref = np.fft.rfft(y[0])[1 : 6 * period + 1] * (2 / y.shape[1])
    np.testing.assert_allclose(o.order, np.arange(1, 6 * period + 1) / period)
    np.testing.assert_allclose(o.p, ref, rtol=0, atol=1e-6 * np.abs(ref).max())
    if period == 2:  # a period-two state has its sub-order line at 1/2 (docs/model.md §5)
        assert abs(o.p[0]) > 0.1 * abs(o.p[1])
    # Separation: the fraction of the DOP853 samples inside the backlash, to the resolution
    # of the sweep's record (256 samples per period) and the reference's (512).
    assert o.separation == pytest.approx(np.mean(np.abs(y[0]) < 1.0), abs=4 / 256)
    assert o.back_contact == 0.0 and o.separation > 0.0


@pytest.mark.parametrize("omega", [0.5, 0.8, 1.0])
def test_linear_case_has_the_closed_form_response_at_orders_one_and_two(omega):
    # Reference: the closed-form steady state of a linear oscillator. With constant stiffness
    # and rotation radii (ka = lpa = lga = 0) and a load so large that the teeth never separate,
    # x = p~ − 1 − Tp~(1+η) obeys x'' + c x' + x = ω~² Σ_j j² ea_j cos(jω~t~ + φe_j), c = 2ξ(1+η):
    # order j has amplitude |H(jω~)| ω~² j² ea_j and phase φe_j + arg H(jω~), H(Ω) = 1/(1 − Ω² + icΩ);
    # the mesh force F~ = f(p~) + c p~' has (1 + i c j ω~) times that coefficient.
    params = dict(Tp=2.0, xi=0.03, eta=0.75, ea_1=0.05, phie_1=0.4, ea_2=0.02, phie_2=-1.1)
    mesh, pair = HarmonicMeshModel.from_parameters(params), GearPairParameters(2.0, 0.03, 0.75)
    c = 2 * pair.xi * (1 + pair.eta)
    fr = frequency_response(mesh, pair, FrequencyGrid(omega, omega, 1.0), FAST)
    for s in (fr.up, fr.ltv):  # the LTV model is the same oscillator (f(p~) = p~, no gap)
        assert s.period[0] == 1 and s.impact[0] == "none"
        o = s.orders[0]
        for j, (ea, phi) in enumerate(((0.05, 0.4), (0.02, -1.1)), start=1):
            H = 1 / (1 - (j * omega) ** 2 + 1j * c * j * omega)
            expected = H * omega**2 * j**2 * ea * np.exp(1j * phi)
            assert o.p[j - 1] == pytest.approx(expected, rel=1e-4)
            assert o.force[j - 1] == pytest.approx((1 + 1j * c * j * omega) * expected, rel=1e-4)
        assert np.abs(o.p[2:]).max() < 1e-9  # no excitation above order 2, no nonlinearity
        assert o.separation == 0.0
    assert fr.up.orders[0].back_contact == 0.0 and math.isnan(fr.ltv.orders[0].back_contact)


def test_dynamic_factor_is_one_for_a_static_load():
    # Reference: the static equilibrium. With no time variation and no error the response rests
    # at p~ = 1 + Tp~(1+η) with the mesh force Tp~(1+η), T_p/λpm in newtons (docs/model.md §2).
    mesh, pair = HarmonicMeshModel(), GearPairParameters(Tp=0.65, xi=0.03, eta=0.4)
    fr = frequency_response(mesh, pair, FrequencyGrid(0.5, 1.5, 0.5), FAST)
    df = fr.to_pandas()
    np.testing.assert_allclose(df["dynamic_factor"], 1.0, rtol=1e-12)
    np.testing.assert_allclose(df["mesh_force_max"], 0.65 * 1.4, rtol=1e-12)
    assert df["mesh_force_rms"].max() < 1e-12 and (df["separation_fraction"] == 0).all()
    assert fr.orders_to_pandas()["amplitude"].max() < 1e-12
    # In newtons: groups of a load case (Eqs. 6b-6f) give k_mm b Tp~(1+η) = T_p/λpm.
    I_p, I_g, lpm, lgm, k_mm, b, torque = 0.002, 0.05, 0.036, 0.155, 3.0e8, 1e-5, 125.0
    m_em = 1 / (lpm**2 / I_p + lgm**2 / I_g)
    omega_n, eta = np.sqrt(k_mm / m_em), lgm**2 * I_p / (lpm**2 * I_g)
    Tp = lpm * torque / (b * omega_n**2 * I_p)
    groups = MeshGroups(torque, lpm, lgm, k_mm, m_em, omega_n, 0.03, 0.0, 0.03 / (1 + eta), eta, Tp, b)
    static = GearPairParameters(Tp, 0.03, eta)
    row = pd.DataFrame({"omega": [1.0], "mesh_force_max": [static_mesh_force(static)]})
    row = add_physical_columns(row, PhysicalScales(groups, 10))
    assert row["mesh_force_max_n"].iloc[0] == pytest.approx(torque / lpm, rel=1e-12)


def test_order_table_contract_and_metadata(tmp_path):
    from dataclasses import replace

    from gearpipe.config import load_config

    spec = load_config(ROOT / "config" / "config.yaml").case("mean_load", "Tp-0.2")
    spec = replace(spec, grid=FrequencyGrid(0.95, 1.0, 0.05), solver=replace(FAST, max_order=3, max_period=4))
    out = run_sweep(spec, tmp_path)
    orders, sweep_t = read_table(out["orders"]), read_table(out["sweep"])
    assert list(orders.columns) == [
        "omega",
        "direction",
        "period",
        "order",
        "amplitude",
        "phase",
        "force_amplitude",
        "force_phase",
    ]
    assert {c: str(t) for c, t in orders.dtypes.items() if c != "direction"} == {
        "omega": "float64",
        "period": "int64",
        "order": "float64",
        "amplitude": "float64",
        "phase": "float64",
        "force_amplitude": "float64",
        "force_phase": "float64",
    }
    meta = orders.attrs["gearpipe"]
    assert meta["table"] == "orders" and meta["units"] == {c: column("orders", c).unit for c in orders.columns}
    assert meta["parameters"] == sweep_t.attrs["gearpipe"]["parameters"]  # the same case, grid and solver
    assert meta["parameters"]["solver"]["max_order"] == 3
    # One row per direction, frequency and order: orders k/n up to 3 for a period-n state, the
    # record's bins k/16 for a state without a period; every state has the integer orders.
    for (direction, omega), rows in orders.groupby(["direction", "omega"]):
        s = sweep_t[(sweep_t["direction"] == direction) & (sweep_t["omega"] == omega)].iloc[0]
        n = s["period"] if s["period"] > 0 else 16
        assert (rows["period"] == s["period"]).all()
        np.testing.assert_allclose(rows["order"], np.arange(1, 3 * n + 1) / n)
        assert set(rows["order"]) >= {1.0, 2.0, 3.0}
    new = ["mesh_force_max", "mesh_force_rms", "dynamic_factor", "separation_fraction", "back_contact_fraction"]
    assert list(sweep_t.columns[15:20]) == new  # after attractor and settled
    assert all(sweep_t.attrs["gearpipe"]["units"][c] == column("sweep", c).unit for c in new)
    np.testing.assert_allclose(sweep_t["dynamic_factor"], sweep_t["mesh_force_max"] / (0.2 * 1.75), rtol=1e-12)


def test_exact_model_tables_carry_the_forces_in_newtons(tmp_path):
    # Reference: the groups of the load case (Eqs. 6b-6f): the static mesh force k_mm b Tp~(1+η)
    # is the pinion torque over the mean rotation radius, T_p/λpm; a dynamic state oscillates
    # about it, so its largest force exceeds it.
    import yaml

    from gearpipe.config import load_config

    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    pair = json.dumps(cfg["exact"]["gear_pair"])
    condensed, groups_t = tmp_path / "T1000.parquet", tmp_path / "T1000_groups.parquet"
    hypoid = ROOT / "data" / "hypoid"  # the shipped tables: the TCA load case T1000 of the default config
    assert (
        main(
            [
                "condense",
                str(hypoid / "T1000_drive.csv"),
                "--coast",
                str(hypoid / "T1000_coast.csv"),
                "--pair",
                pair,
                "--name",
                "T1000",
                "--out",
                str(condensed),
                "--groups",
                str(groups_t),
            ]
        )
        == 0
    )
    from dataclasses import replace

    spec = load_config(ROOT / "config" / "config.yaml").case("exact_mean_load", "load_case-T1000")
    spec = replace(spec, grid=FrequencyGrid(0.5, 0.6, 0.1), solver=replace(FAST, max_order=4, on_divergence="mark"))
    out = run_sweep(spec, tmp_path, condensed)
    g = read_table(groups_t).iloc[0]
    s, o = read_table(out["sweep"]), read_table(out["orders"])
    np.testing.assert_allclose(s["mesh_force_max_n"], s["mesh_force_max"] * g["k_mm"] * g["b"], rtol=1e-12)
    np.testing.assert_allclose(o["amplitude_um"], o["amplitude"] * g["b"] * 1e6, rtol=1e-12)
    np.testing.assert_allclose(o["force_amplitude_n"], o["force_amplitude"] * g["k_mm"] * g["b"], rtol=1e-12)
    np.testing.assert_allclose(o["frequency_hz"], o["order"] * o["omega"] * g["omega_n"] / (2 * np.pi), rtol=1e-12)
    np.testing.assert_allclose(o["pinion_speed_rpm"], o["omega"] * g["omega_n"] / (2 * np.pi) * 60 / 10, rtol=1e-12)
    static_n = 1000.0 / g["lambda_pm"]
    up = s[(s["direction"] == "up") & (s["impact"] == "none")]
    assert len(up) and (up["mesh_force_max_n"] > static_n).all()
    np.testing.assert_allclose(up["mesh_force_max_n"] / up["dynamic_factor"], static_n, rtol=1e-9)
    assert (
        o.attrs["gearpipe"]["units"]["force_amplitude_n"] == "N"
        and o.attrs["gearpipe"]["units"]["amplitude_um"] == "µm"
    )


def test_nvh_figures_plot_the_table_values(light_load, tmp_path):
    # Reference: the tables themselves. The order-tracking lines are the order table's order-1
    # and order-2 amplitudes, the dynamic-factor line the sweep table's column, the colour map's
    # cells 20 log10 of the lines' amplitudes; the separation shading spans the frequencies
    # whose records separate.
    from matplotlib.colors import to_rgb

    from gearpipe import figures

    _, _, result = light_load
    sweep_t, orders = result.to_pandas(), result.orders_to_pandas()
    ax = figures.plot_order_tracking(orders, shown=(1, 2), directions=("up",))
    for line, k in zip(ax.get_lines(), (1, 2)):
        np.testing.assert_array_equal(line.get_ydata(), orders.loc[orders["order"] == k, "amplitude"])
        np.testing.assert_array_equal(line.get_xdata(), result.omega)
    ax = figures.plot_dynamic_factor(sweep_t, directions=("up",))
    np.testing.assert_array_equal(ax.get_lines()[0].get_ydata(), sweep_t["dynamic_factor"])
    assert len(ax.patches) == 1 and ax.patches[0].get_x() == pytest.approx(0.9 - 0.025)  # all three separate
    x_edges, _, level = figures.order_map_grid(orders, resolution=2)
    np.testing.assert_allclose(x_edges, [0.875, 0.925, 0.975, 1.025])
    half = orders[(orders["omega"] == 1.0) & (orders["order"] == 0.5)]["amplitude"].iloc[0]
    assert level[0, 2] == pytest.approx(20 * np.log10(half))  # the period-two line at order 1/2
    assert np.isnan(level[0, 0])  # no line at order 1/2 in the period-one state at 0.9
    one = orders[(orders["omega"] == 0.9) & (orders["order"] == 1.0)]["amplitude"].iloc[0]
    assert level[1, 0] == pytest.approx(20 * np.log10(one))
    ax = figures.plot_order_map(orders, sweep_t)
    assert ax.collections[0].get_array().max() == pytest.approx(np.nanmax(level))
    # A line more than range_db below the strongest is blank (masked), as an absent one.
    drawn = figures.plot_order_map(orders, sweep_t, range_db=20 * np.log10(np.nanmax(10 ** (level / 20)) / half) - 1)
    assert np.ma.getmaskarray(drawn.collections[0].get_array()).reshape(level.shape)[0, 2]
    assert {p.get_facecolor()[:3] for p in ax.patches} == {to_rgb("tab:orange")}  # single-sided impacts
    # The CLI draws all three study figures of a study in one run, from the map and order tables.
    from gearpipe.tables import write_table

    meta = {"study": "s", "case": "c", "varied": {"Tp": 0.2}}
    write_table(sweep_t.assign(Tp=0.2), tmp_path / "sweep.parquet", "sweep", meta)
    write_table(orders, tmp_path / "orders.parquet", "orders", meta)
    assert main(["map", str(tmp_path / "sweep.parquet"), "--out", str(tmp_path / "map.parquet")]) == 0
    pngs = [tmp_path / f"{k}.png" for k in ("ot", "om", "df")]
    assert (
        main(
            [
                "figure",
                "nvh",
                str(tmp_path / "map.parquet"),
                str(tmp_path / "orders.parquet"),
                "--out-order-tracking",
                str(pngs[0]),
                "--out-order-map",
                str(pngs[1]),
                "--out-dynamic-factor",
                str(pngs[2]),
            ]
        )
        == 0
    )
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)


def test_order_figures_without_order_tables_are_a_one_line_error(light_load, tmp_path, capsys):
    from gearpipe.tables import write_table

    _, _, result = light_load
    meta = {"study": "s", "case": "c", "varied": {"Tp": 0.2}}
    write_table(result.to_pandas().assign(Tp=0.2), tmp_path / "sweep.parquet", "sweep", meta)
    assert main(["map", str(tmp_path / "sweep.parquet"), "--out", str(tmp_path / "map.parquet")]) == 0
    capsys.readouterr()
    assert main(["figure", "order-map", str(tmp_path / "map.parquet"), "--out", str(tmp_path / "f.png")]) == 2
    assert capsys.readouterr().err.strip() == "gearpipe: figure order-map: no order table of case(s) c of study s"
    assert not (tmp_path / "f.png").exists()


@pytest.mark.parametrize(
    "value, message",
    [
        (0, "max_order must be ≥ 1 and below steps_per_period/2 (64, the highest order the record resolves), got 0"),
        (64, "max_order must be ≥ 1 and below steps_per_period/2 (64, the highest order the record resolves), got 64"),
        (2.5, "max_order must be an integer, got 2.5"),
    ],
)
def test_max_order_outside_what_the_record_resolves_is_refused(value, message):
    # Reference: the sampling theorem. A record of 128 samples per mesh period resolves orders
    # below 64 (the Nyquist order has no phase).
    from gearpipe.errors import GearpipeError

    with pytest.raises(GearpipeError, match=f"^{re.escape(message)}$"):
        SolverOptions(steps_per_period=128, max_order=value)
