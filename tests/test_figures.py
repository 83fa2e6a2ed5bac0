"""Figures drawn from tables: y-limits, off-scale marks, colour bands, detail panels, library safety.

The tables here are built by hand from closed forms (a linear oscillator's amplitude, a
sinusoidal period-one orbit), so what the figure must show is known independently of gearpipe's
solver. Figures are made with ``matplotlib.figure.Figure`` (no pyplot, no backend).
"""

import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure

from gearpipe import figures

OMEGA = np.round(np.arange(0.25, 2.5 + 1e-9, 0.0125), 6)
ZETA = 0.05


def linear_rms(omega, amplitude=0.3, zeta=ZETA):
    """rms of a linear oscillator's steady response to a harmonic force: amplitude |H(ω)| / √2."""
    return amplitude / np.sqrt((1 - omega**2) ** 2 + (2 * zeta * omega) ** 2) / np.sqrt(2)


def sweep_table(blow_up: dict | None = None) -> pd.DataFrame:
    """A sweep table of linear responses; ``blow_up`` replaces the up sweep's rms at some ω
    (a state growing towards divergence), the frequency after the last of them is unbounded."""
    rows = []
    for direction in ("up", "down", "ltv"):
        rms = linear_rms(OMEGA)
        status = np.full(len(OMEGA), "ok", dtype=object)
        if direction == "up" and blow_up:
            for w, value in blow_up.items():
                rms[np.isclose(OMEGA, w)] = value
            after = np.flatnonzero(np.isclose(OMEGA, max(blow_up)))[0] + 1
            rms[after], status[after] = np.nan, "unbounded"
        rows.append(
            pd.DataFrame(
                {
                    "omega": OMEGA,
                    "direction": direction,
                    "rms": rms,
                    "status": status,
                    "impact": "none",
                    "period": 1,
                    "floquet_max": 0.5,
                }
            )
        )
    d = pd.concat(rows, ignore_index=True)
    d.attrs["gearpipe"] = {"units": {"omega": "-", "rms": "b"}, "parameters": {"study": "s", "varied": {"Tp": 0.2}}}
    return d


def new_ax():
    return Figure().add_subplot()


def off_scale_marks(ax):
    return [line for line in ax.get_lines() if line.get_label() == "_off_scale"]


def test_importing_figures_chooses_no_backend():
    # Library code must leave the backend to the application (python-control does the same):
    # a backend chosen before the import is still the backend after it.
    code = (
        "import matplotlib; matplotlib.use('svg'); import gearpipe.figures, gearpipe.tca.figures; "
        "print(matplotlib.get_backend())"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "svg"


def test_y_limits_exclude_a_state_growing_to_divergence_and_mark_it_off_scale():
    blow_up = {1.9: 36.2, 1.9125: 80.0, 1.925: 485.0}
    ax = figures.plot_frequency_response(sweep_table(blow_up), new_ax(), legend=False)
    peak = linear_rms(OMEGA).max()  # closed-form resonance peak on the grid
    bottom, top = ax.get_ylim()
    assert bottom == 0
    assert peak <= top < 36.2  # the resonance is whole, the growing states are not on the scale
    marks = off_scale_marks(ax)
    assert len(marks) == 1  # one mark for the one run of consecutive off-scale states...
    assert marks[0].get_xdata()[0] == pytest.approx(1.925)  # ...at its peak
    assert "485" in [t.get_text() for t in ax.texts]
    crosses = [line for line in ax.get_lines() if line.get_marker() == "x"]
    assert [float(x) for c in crosses for x in c.get_xdata()] == [pytest.approx(1.9375)]  # the unbounded ω


def test_y_limits_keep_a_whole_resonance_and_mark_nothing():
    ax = figures.plot_frequency_response(sweep_table(), new_ax(), legend=False)
    assert ax.get_ylim()[1] == pytest.approx(1.08 * linear_rms(OMEGA).max(), rel=1e-12)
    assert off_scale_marks(ax) == []


def test_an_ltv_spike_goes_off_scale_but_a_peak_of_the_nltv_sweeps_stays():
    # The y-scale follows the NLTV sweeps: an LTV curve near a parametric resonance (16 b here)
    # is marked, a period-two peak of the down sweep (twice the linear peak, 5x the 90 % quantile)
    # is drawn whole.
    d = sweep_table()
    ltv, down = d["direction"] == "ltv", d["direction"] == "down"
    d.loc[ltv & np.isclose(d["omega"], 1.5), "rms"] = 16.0
    d.loc[down & np.isclose(d["omega"], 1.8), "rms"] = 2 * linear_rms(OMEGA).max()
    ax = figures.plot_frequency_response(d, new_ax(), legend=False)
    assert 2 * linear_rms(OMEGA).max() <= ax.get_ylim()[1] < 16.0
    assert [m.get_xdata()[0] for m in off_scale_marks(ax)] == [pytest.approx(1.5)]


def test_stability_figure_clips_a_huge_period_two_branch_to_the_sweeps():
    sweep = sweep_table()
    poincare = pd.DataFrame(
        {
            "omega": np.tile(OMEGA, 2),
            "direction": np.repeat(["up", "down"], len(OMEGA)),
            "point": 0,
            "p": np.tile(1 + linear_rms(OMEGA), 2),
        }
    )
    w2 = OMEGA[(OMEGA > 1.6) & (OMEGA < 1.9)]
    branches = pd.concat(
        [
            pd.DataFrame(
                {
                    "branch": 0,
                    "period": 1,
                    "omega": OMEGA,
                    "rms": linear_rms(OMEGA),
                    "stable": True,
                    "bifurcation": "",
                    "floquet_max": 0.5,
                }
            ),
            pd.DataFrame(
                {
                    "branch": 1,
                    "period": 2,
                    "omega": w2,
                    "rms": 2 + 70 * (w2 - w2[0]) ** 3 / (w2[-1] - w2[0]) ** 3,
                    "stable": False,
                    "bifurcation": "",
                    "floquet_max": 1.5,
                }
            ),
        ],
        ignore_index=True,
    )
    fig = figures.stability_figure(sweep, poincare, branches, fig=Figure(figsize=(12, 11)))
    ax = fig.axes[0]
    assert linear_rms(OMEGA).max() <= ax.get_ylim()[1] < 10  # the sweeps fill the panel, not the 72 b branch
    marks = off_scale_marks(ax)
    assert len(marks) == 1 and marks[0].get_xdata()[0] == pytest.approx(w2[-1])
    assert "72" in [t.get_text() for t in ax.texts]


def random_map() -> pd.DataFrame:
    """A map of two cases with every kind of class at random frequencies."""
    rng = np.random.default_rng(7)
    kinds = [
        ("period-one", 1),
        ("period-n", 2),
        ("period-n", 3),
        ("quasi-periodic", 0),
        ("chaotic", 0),
        ("quasi-periodic-or-chaotic", 0),
        ("unbounded", 0),
    ]
    rows = []
    for case, tp in (("Tp-0.2", 0.2), ("Tp-2", 2.0)):
        for direction in ("up", "down", "ltv"):
            pick = rng.integers(0, len(kinds), len(OMEGA))
            rows.append(
                pd.DataFrame(
                    {
                        "case": case,
                        "Tp": tp,
                        "omega": OMEGA,
                        "direction": direction,
                        "attractor": [kinds[i][0] for i in pick],
                        "period": [kinds[i][1] for i in pick],
                        "status": ["unbounded" if kinds[i][0] == "unbounded" else "ok" for i in pick],
                        "impact": rng.choice(["none", "single", "double"], len(OMEGA)),
                    }
                )
            )
    d = pd.concat(rows, ignore_index=True)
    d["steady_state"] = d["attractor"]
    d.attrs["gearpipe"] = {"parameters": {"varied": ["Tp"], "title": "t"}}
    return d


@pytest.mark.parametrize("column", ["steady_state", "impact"])
def test_colour_bands_show_the_tables_classes(column):
    study_map = random_map()
    bands = figures.plot_class_bands(study_map, column, new_ax())
    assert set(bands) == {(c, k) for c in ("Tp-0.2", "Tp-2") for k in ("up", "down")}
    # The expected category of each row, written out here from the table's columns.
    names = {"none": "no impact", "single": "single-sided impact", "double": "double-sided impact"}
    for (case, direction), mesh in bands.items():
        rows = study_map[(study_map["case"] == case) & (study_map["direction"] == direction)].sort_values("omega")
        if column == "impact":
            expected = [("unbounded" if s == "unbounded" else names[i]) for s, i in zip(rows["status"], rows["impact"])]
        else:
            expected = [
                {
                    "period-one": "period-1",
                    "period-n": f"period-{n}",
                    "quasi-periodic-or-chaotic": "quasi-periodic or chaotic",
                }.get(a, a)
                for a, n in zip(rows["attractor"], rows["period"])
            ]
        drawn = mesh.to_rgba(mesh.get_array()).reshape(-1, 4)
        np.testing.assert_allclose(drawn, [to_rgba(figures.class_color(c)) for c in expected])
        # one cell per frequency, each centred on its ω
        x = mesh.get_coordinates()[0, :, 0]
        np.testing.assert_allclose((x[1:] + x[:-1]) / 2, rows["omega"], atol=1e-12)
    colours = {
        to_rgba(figures.class_color(c)) for c in ("quasi-periodic", "chaotic", "period-2", "period-3", "period-1")
    }
    assert len(colours) == 5  # quasi-periodic, chaotic and each period n told apart


def detail_tables(n_periods=20, steps=64, omega=0.55):
    """Time and spectrum tables of the period-one orbit p~ = 1.3 + 0.2 cos(ω~ t~)."""
    t = np.arange(n_periods * steps) * (2 * np.pi / omega) / steps
    p = 1.3 + 0.2 * np.cos(omega * t) + 1e-13 * np.sin(3 * omega * t)  # a round-off smear
    time = pd.DataFrame(
        {
            "omega": omega,
            "direction": "up",
            "t": t,
            "p": p,
            "dp": -0.2 * omega * np.sin(omega * t),
            "poincare": np.arange(len(t)) % steps == 0,
        }
    )
    time.attrs["gearpipe"] = {
        "units": {"p": "b", "dp": "b", "t": "1/ωn"},
        "parameters": {"solver": {"max_period": 8, "period_tol": 1e-5}},
    }
    spectrum = pd.DataFrame(
        {"omega": omega, "direction": "up", "order": [0.0, 1.0, 2.0], "amplitude": [1.3, 0.2, 1e-9]}
    )
    return time, spectrum


def test_detail_poincare_panel_of_a_period_one_state():
    time, spectrum = detail_tables()
    fig = Figure(figsize=(8, 6))
    axes = figures.plot_steady_state_detail(time, spectrum, fig.subplots(2, 2).flat)
    fig.canvas.draw()
    ax_t, ax_ph, ax_pc, ax_f = axes
    assert ax_pc.get_xlim() == ax_ph.get_xlim() and ax_pc.get_ylim() == ax_ph.get_ylim()
    assert ax_pc.yaxis.get_offset_text().get_text() == "" and ax_pc.xaxis.get_offset_text().get_text() == ""
    assert any(t.get_text() == "period-one, n = 1" for t in ax_pc.texts)  # n from gearpipe.classify on the points
    assert ax_f.get_yscale() == "log"


def test_functions_draw_into_the_axes_they_are_given():
    ax = new_ax()
    assert figures.plot_frequency_response(sweep_table(), ax) is ax and ax.get_lines()
    ax = new_ax()
    assert figures.dead_zone_figure(ax) is ax.figure and ax.get_lines()
    ax = new_ax()
    figures.plot_class_bands(random_map(), "impact", ax)
    assert ax.collections
    # FrequencyResponse.plot only hands its table to plot_frequency_response
    from gearpipe.sweep import FrequencyResponse

    ax = new_ax()
    assert FrequencyResponse.plot(SimpleNamespace(to_pandas=sweep_table), ax, legend=False) is ax
    assert len(ax.get_lines()) >= 3
    # ContinuationResult.plot hands its table to plot_branches
    from gearpipe.continuation import ContinuationResult

    branches = pd.DataFrame(
        {"branch": 0, "period": 1, "omega": OMEGA, "rms": linear_rms(OMEGA), "stable": True, "bifurcation": ""}
    )
    ax = new_ax()
    ax.set_ylim(0, 5)
    assert ContinuationResult.plot(SimpleNamespace(to_pandas=lambda: branches), ax) is ax and ax.get_lines()
    # SteadyStateDetail.plot draws its record into the four Axes it is given
    from gearpipe.steady_state import SteadyStateDetail

    time, spectrum = detail_tables()
    detail = SteadyStateDetail(
        0.55,
        "up",
        *(time[c].to_numpy() for c in ("t", "p", "dp", "poincare")),
        spectrum["order"].to_numpy(),
        spectrum["amplitude"].to_numpy(),
        period=1,
    )
    given = list(Figure().subplots(2, 2).flat)
    assert detail.plot(given) == given and all(ax.has_data() for ax in given)


def test_labels_come_from_the_tables():
    d = sweep_table()
    assert figures.axis_label("rms", d) == r"$\tilde{p}_\mathrm{rms}$ [b]"
    assert figures.axis_label("omega", d) == r"$\tilde{\omega}$"
    exact = d.assign(pinion_torque=200.0, mesh_frequency_hz=d["omega"] * 3137.5, load_case="T200")
    exact.attrs["gearpipe"] = {"units": {"pinion_torque": "N m", "mesh_frequency_hz": "Hz"}}
    assert figures.case_label({"load_case": "T200"}, exact) == r"$T_p$ = 200 N m"
    study = pd.DataFrame({"lpa_1": [0.0, 0.1, 0.15], "lga_1": [0.0, 0.1, 0.15], "Tp": [2.0, 2.0, 2.0]})
    assert figures.case_label({"lpa_1": 0.1}, study=study) == r"$\lambda_{pa1}$ = $\lambda_{ga1}$ = 0.1"
    ax = new_ax()
    sec = figures.physical_axis(ax, exact)
    assert sec is not None and sec.get_xlabel() == "mesh frequency [Hz]"
    assert figures.physical_axis(new_ax(), d) is None  # no physical scale in a dimensionless table


def test_load_cases_at_one_torque_are_told_apart_by_name():
    # Two load cases at one torque (symmetric and asymmetric flanks) would get the same title;
    # at different torques the torque alone tells them apart.
    same = pd.DataFrame({"load_case": ["T125", "T125sym"], "pinion_torque": [125.0, 125.0]})
    other = pd.DataFrame({"load_case": ["T125", "T200"], "pinion_torque": [125.0, 200.0]})
    rows = same.iloc[[1]]
    assert "T125sym" in figures.case_label({"load_case": "T125sym"}, rows, same)
    assert "125 N" in figures.case_label({"load_case": "T125sym"}, rows, same)
    label = figures.case_label({"load_case": "T200"}, other.iloc[[1]], other)
    assert "T200" not in label and "200 N" in label
