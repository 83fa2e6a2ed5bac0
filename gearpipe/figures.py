"""Figures in the conventions of the source (docs/model.md §5). Plotting only: every function takes
tables that the computation wrote (or their DataFrames) and returns a matplotlib Figure.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from .eom import dead_zone  # noqa: E402

LINESTYLES = {"up": "-", "down": "--", "ltv": ":"}
LABELS = {"up": "increasing", "down": "decreasing", "ltv": "LTV"}
# (marker, filled) per (class, direction); docs/model.md §5.
IMPACT_MARKERS = {
    ("none", "up"): ("*", True), ("none", "down"): ("s", False),
    ("single", "up"): ("o", True), ("single", "down"): ("o", False),
    ("double", "up"): ("+", True), ("double", "down"): ("v", False),
}  # fmt: skip
STEADY_STATE_MARKERS = {
    ("period-one", "up"): ("+", True), ("period-one", "down"): ("D", False),
    ("period-n", "up"): ("o", True), ("period-n", "down"): ("s", False),
    ("quasi-periodic-or-chaotic", "up"): ("*", True), ("quasi-periodic-or-chaotic", "down"): ("o", False),
    ("transient", "up"): ("^", True), ("transient", "down"): ("^", False),  # not a steady state: not in the source
}  # fmt: skip
IMPACT_NAMES = {"none": "no impact", "single": "single-sided", "double": "double-sided"}


def _mark_unbounded(ax, d: pd.DataFrame, label: str) -> None:
    """Frequencies where the response diverged, as crosses along the top of the panel."""
    sel = d[d["status"] == "unbounded"] if "status" in d else d.iloc[:0]
    if len(sel):
        ax.plot(sel["omega"], np.full(len(sel), 0.97), "x", color="tab:red", ms=4, label=label,
                transform=ax.get_xaxis_transform())  # fmt: skip


def _scatter(ax, x, y, marker, filled, label, size=14, color="k"):
    if marker == "+":  # a line marker: no face to fill
        ax.scatter(x, y, s=size, marker=marker, c=color, linewidths=0.7, label=label)
    else:
        ax.scatter(x, y, s=size, marker=marker, edgecolors=color, facecolors=color if filled else "none",
                   linewidths=0.7, label=label)  # fmt: skip


def _last_periods(time: pd.DataFrame, n: int) -> pd.DataFrame:
    """The last ``n`` excitation periods of a detail time-history table."""
    per_period = len(time) // max(int(time["poincare"].sum()), 1)
    return time.iloc[-n * per_period:]


def case_label(varied: dict) -> str:
    names = {"Tp": "Tp~", "xi": "ξ", "damping_ratio": "ζ", "eta": "η", "ka_1": "ka1", "ea_1": "ea1", "lpa_1": "λpa1=λga1"}
    return ", ".join(f"{names.get(k, k)} = {v:g}" if isinstance(v, float) else f"{names.get(k, k)}: {v}"
                     for k, v in varied.items())  # fmt: skip


def plot_frequency_response(ax, sweep: pd.DataFrame, markers: bool = True, every: int = 2, color: str = "k",
                            prefix: str = "") -> None:  # fmt: skip
    """p~_rms against ω~ of one case: lines per direction, impact markers on the NLTV sweeps.

    ``color`` and the label ``prefix`` tell cases apart when several share a panel.
    """
    for direction in ("up", "down", "ltv"):
        d = sweep[sweep["direction"] == direction].sort_values("omega")
        if d.empty:
            continue
        ax.plot(d["omega"], d["rms"], LINESTYLES[direction], color=color, lw=0.9, label=prefix + LABELS[direction])
        _mark_unbounded(ax, d, f"{prefix}unbounded ({direction})")
        if not markers or direction == "ltv":
            continue
        d = d.iloc[::every]
        for cls in ("none", "single", "double"):
            sel = d[d["impact"] == cls]
            if len(sel):
                marker, filled = IMPACT_MARKERS[(cls, direction)]
                _scatter(ax, sel["omega"], sel["rms"], marker, filled, f"{prefix}{IMPACT_NAMES[cls]} ({direction})",
                         color=color)  # fmt: skip
    # An LTV curve near a parametric instability can dwarf the NLTV response: scale to the latter.
    nltv = sweep.loc[sweep["direction"] != "ltv", "rms"].max()
    if np.isfinite(nltv) and sweep["rms"].max() > 1.5 * nltv:
        ax.set_ylim(0, 1.25 * nltv)
    ax.set_xlabel("ω~")
    ax.set_ylabel("p~ rms")


def _panel_grid(cases: list[dict]) -> tuple[int, int, list[tuple[int, int]]]:
    """Rows and columns for one panel per case; with two varied parameters, a table of them."""
    keys = list(cases[0]) if cases else []
    if len(keys) == 2:
        cols = sorted({c[keys[0]] for c in cases})
        rows = sorted({c[keys[1]] for c in cases})
        return len(rows), len(cols), [(rows.index(c[keys[1]]), cols.index(c[keys[0]])) for c in cases]
    ncols = min(3, len(cases))
    nrows = math.ceil(len(cases) / ncols)
    return nrows, ncols, [(i // ncols, i % ncols) for i in range(len(cases))]


def _case_tables(study_map: pd.DataFrame, varied: list[str]):
    for name, d in study_map.groupby("case", sort=False):
        yield name, {k: d[k].iloc[0] if isinstance(d[k].iloc[0], str) else float(d[k].iloc[0]) for k in varied}, d


MESH_COLORS = ("k", "tab:blue", "tab:orange", "tab:green")


def frequency_response_figure(study_map: pd.DataFrame, varied: list[str], title: str = "") -> plt.Figure:
    """One panel per case of a study: increasing, decreasing and LTV curves with impact markers.

    When the study varies the mesh model with something else, the mesh models of the same
    gear pair share a panel (exact in black), so they can be compared directly.
    """
    overlay = "mesh" in varied and len(varied) > 1
    keys = [k for k in varied if not (overlay and k == "mesh")]
    cases = list(_case_tables(study_map, varied))
    panels = list(dict.fromkeys(tuple((k, v[k]) for k in keys) for _, v, _ in cases))
    nrows, ncols, where = _panel_grid([dict(p) for p in panels])
    fig, axes = plt.subplots(nrows, ncols, figsize=(max(4.2 * ncols, 9), 2.9 * nrows + 0.8), squeeze=False,
                             sharex=True)  # fmt: skip
    meshes = list(dict.fromkeys(v.get("mesh") for _, v, _ in cases))
    for name, values, d in cases:
        panel = tuple((k, values[k]) for k in keys)
        r, c = where[panels.index(panel)]
        ax = axes[r][c]
        if overlay:
            plot_frequency_response(ax, d, color=MESH_COLORS[meshes.index(values["mesh"]) % len(MESH_COLORS)],
                                    prefix=f"{values['mesh']}: ")  # fmt: skip
        else:
            plot_frequency_response(ax, d)
        ax.set_title(case_label(dict(panel)), fontsize=9)
    for ax in axes.flat:
        if not ax.has_data():
            ax.set_visible(False)
    legend = {}
    for ax in axes.flat:
        for h, label in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(label, h)
    ncol = 4 if overlay else 5
    height = 2.9 * nrows + 0.8 + 0.2 * math.ceil(len(legend) / ncol)
    fig.set_size_inches(fig.get_size_inches()[0], height)
    fig.legend(legend.values(), legend.keys(), loc="lower center", ncol=ncol, fontsize=8, frameon=False)
    fig.suptitle(title)
    fig.tight_layout(rect=(0, (0.3 + 0.2 * math.ceil(len(legend) / ncol)) / height, 1, 0.97))
    return fig


def class_map_figure(study_map: pd.DataFrame, varied: list[str], column: str = "steady_state", title: str = "") -> plt.Figure:
    """Class of each swept state against ω~, one row per case (increasing above, decreasing below).

    ``column`` is ``steady_state`` (the steady-state map) or ``impact`` (the impact map).
    """
    markers = STEADY_STATE_MARKERS if column == "steady_state" else IMPACT_MARKERS
    names = {} if column == "steady_state" else IMPACT_NAMES
    classes = list(dict.fromkeys(cls for cls, _ in markers))
    cases = list(_case_tables(study_map, varied))
    fig, ax = plt.subplots(figsize=(11, 0.55 * len(cases) + 1.6))
    seen = set()
    for row, (name, values, d) in enumerate(cases):
        for direction, offset in (("up", 0.17), ("down", -0.17)):
            s = d[d["direction"] == direction]
            unbounded = s[s["status"] == "unbounded"] if "status" in s else s.iloc[:0]
            if len(unbounded):
                ax.plot(unbounded["omega"], np.full(len(unbounded), row + offset), "x", color="tab:red", ms=4,
                        label=None if "unbounded" in seen else "unbounded")  # fmt: skip
                seen.add("unbounded")
            s = s.drop(unbounded.index)
            for cls in classes:
                sel = s[s[column] == cls]
                if len(sel):
                    marker, filled = markers[(cls, direction)]
                    label = f"{names.get(cls, cls)} ({direction})"
                    _scatter(ax, sel["omega"], np.full(len(sel), row + offset), marker, filled,
                             None if label in seen else label, size=10)  # fmt: skip
                    seen.add(label)
    ax.set_yticks(range(len(cases)), [case_label(v) for _, v, _ in cases], fontsize=8)
    ax.set_ylim(-0.6, len(cases) - 0.4)
    ax.set_xlabel("ω~")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7, frameon=False)
    ax.set_title(title)
    fig.tight_layout()
    return fig


def mesh_parameters_figure(condensed: dict[str, pd.DataFrame]) -> plt.Figure:
    """λp~, λg~, k~ and e~ against pinion roll angle over one mesh cycle, one line per load case."""
    fig, axes = plt.subplots(2, 2, figsize=(9, 6), sharex=True)
    styles = ["-", "--", "-.", ":", (0, (5, 1)), (0, (1, 1))]
    for (label, c), ls in zip(condensed.items(), styles * 4):
        x = np.degrees(c["roll_angle"] - c["roll_angle"].iloc[0])
        for ax, col in zip(axes.flat, ("lambda_p_t", "lambda_g_t", "k_t", "e_t")):
            ax.plot(np.append(x, x.iloc[-1] + x.iloc[1]), np.append(c[col], c[col].iloc[0]), color="k", ls=ls, lw=1,
                    label=label)  # fmt: skip
    for ax, name in zip(axes.flat, ("λp~", "λg~", "k~", "e~ = e/b")):
        ax.set_ylabel(name)
    for ax in axes[1]:
        ax.set_xlabel("pinion roll angle [deg]")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_steady_state_detail(axes, time: pd.DataFrame, spectrum: pd.DataFrame, periods_shown: int = 10) -> None:
    """Four panels: time history, phase plane, Poincaré map, amplitude spectrum."""
    ax_t, ax_ph, ax_pc, ax_f = axes
    tail = _last_periods(time, periods_shown)
    ax_t.plot(tail["t"] - tail["t"].iloc[0], tail["p"], "k", lw=0.8)
    ax_t.set_xlabel("t~")
    ax_t.set_ylabel("p~")
    ax_ph.plot(time["p"], time["dp"], "k", lw=0.4)
    ax_ph.set_xlabel("p~")
    ax_ph.set_ylabel("dp~/dt~")
    pc = time[time["poincare"]]
    ax_pc.plot(pc["p"], pc["dp"], "k.", ms=4)
    ax_pc.set_xlabel("p~")
    ax_pc.set_ylabel("dp~/dt~")
    for ax in (ax_t, ax_ph, ax_pc):
        for level in (1, -1):
            (ax.axhline if ax is ax_t else ax.axvline)(level, color="0.6", lw=0.6, ls=":")
    s = spectrum[spectrum["order"] <= 4]
    ax_f.vlines(s["order"], 0, s["amplitude"], color="k", lw=0.8)
    ax_f.set_xlabel("mesh order")
    ax_f.set_ylabel("amplitude of p~")


def steady_state_detail_figure(time: pd.DataFrame, spectrum: pd.DataFrame, title: str = "") -> plt.Figure:
    """The four-panel steady-state figure of the source for one frequency."""
    fig, axes = plt.subplots(2, 2, figsize=(8, 6))
    plot_steady_state_detail(axes.flat, time, spectrum)
    titles = ("time history", "phase plane", "Poincaré map", "spectrum")
    for ax, t in zip(axes.flat, titles):
        ax.set_title(t, fontsize=9)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def time_histories_figure(sweep: pd.DataFrame, time: pd.DataFrame, title: str = "", periods_shown: int = 10) -> plt.Figure:
    """Frequency response of a case beside its time histories at the detail frequencies."""
    omegas = sorted(time["omega"].unique())
    fig = plt.figure(figsize=(11, 1.5 * len(omegas) + 1.5))
    grid = fig.add_gridspec(len(omegas), 2, width_ratios=(1.1, 1))
    ax_fr = fig.add_subplot(grid[:, 0])
    plot_frequency_response(ax_fr, sweep)
    up = sweep[sweep["direction"] == "up"].set_index("omega")["rms"]
    for w in omegas:
        ax_fr.annotate(f"{w:g}", (w, up.get(w, np.nan)), xytext=(0, 12), textcoords="offset points",
                       ha="center", fontsize=7, arrowprops=dict(arrowstyle="-", lw=0.5))  # fmt: skip
    ax_fr.legend(fontsize=7, loc="upper right")
    ax_fr.set_title(title, fontsize=10)
    for i, w in enumerate(omegas):
        ax = fig.add_subplot(grid[i, 1])
        d = _last_periods(time[time["omega"] == w], periods_shown)
        ax.plot(d["t"] - d["t"].iloc[0], d["p"], "k", lw=0.8)
        ax.axhline(1, color="0.6", lw=0.6, ls=":")
        ax.axhline(-1, color="0.6", lw=0.6, ls=":")
        ax.set_ylabel(f"p~, ω~={w:g}", fontsize=8)
        if i == len(omegas) - 1:
            ax.set_xlabel("t~")
    fig.tight_layout()
    return fig


def dead_zone_figure() -> plt.Figure:
    """The dead-zone restoring function f(p~) of Eq. (7)."""
    p = np.linspace(-3, 3, 601)
    fig, ax = plt.subplots(figsize=(5, 3.6))
    ax.plot(p, dead_zone(p), "k", lw=1.2, label="f(p~), Eq. (7)")
    ax.plot(p, p, "k:", lw=0.8, label="f(p~) = p~ (LTV)")
    ax.axvspan(-1, 1, color="0.9")
    ax.text(0, 1.8, "tooth\nseparation", ha="center", fontsize=8)
    ax.text(2.1, -1.5, "drive-side\ncontact", ha="center", fontsize=8)
    ax.text(-2.1, 1.0, "back-side\ncontact", ha="center", fontsize=8)
    ax.set_xlabel("p~ = (δ − e)/b")
    ax.set_ylabel("f(p~)")
    ax.axhline(0, color="0.5", lw=0.5)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    return fig


BIFURCATION_MARKERS = {"fold": ("^", "tab:red"), "period-doubling": ("D", "tab:green"), "neimark-sacker": ("s", "tab:purple")}


def plot_branches(ax, branches: pd.DataFrame, column: str = "rms") -> None:
    """Continued branches: stable parts solid, unstable dashed; bifurcation points marked."""
    for _, b in branches.groupby("branch"):
        color = "tab:blue" if b["period"].iloc[0] == 1 else "tab:orange"
        stable = b["stable"].to_numpy()
        for flag, ls in ((True, "-"), (False, "--")):
            y = np.where(stable == flag, b[column], np.nan)
            # extend each piece by one point so stable and unstable parts meet
            y = np.where(np.isnan(y) & np.roll(stable == flag, 1), b[column], y)
            ax.plot(b["omega"], y, ls, color=color, lw=1.1, label=f"period-{b['period'].iloc[0]} branch, {'stable' if flag else 'unstable'}")
    for kind, (marker, color) in BIFURCATION_MARKERS.items():
        sel = branches[branches["bifurcation"] == kind]
        if len(sel):
            ax.plot(sel["omega"], sel[column], marker, color=color, ms=6, mfc="none", label=kind)


def stability_figure(sweep: pd.DataFrame, poincare: pd.DataFrame, branches: pd.DataFrame, title: str = "") -> plt.Figure:
    """Frequency response with the continued branches over the sweep markers; bifurcation
    diagram (Poincaré points of p~ against ω~); largest Floquet multiplier against ω~."""
    fig, (ax_fr, ax_bd, ax_fl) = plt.subplots(3, 1, figsize=(10, 11), sharex=True)
    plot_frequency_response(ax_fr, sweep[sweep["direction"] != "ltv"], every=1)
    plot_branches(ax_fr, branches)
    handles = {}
    for h, label in zip(*ax_fr.get_legend_handles_labels()):
        handles.setdefault(label, h)
    ax_fr.legend(handles.values(), handles.keys(), fontsize=6, ncol=3, loc="upper right")
    ax_fr.set_title(title)
    for direction, color, marker in (("up", "k", "."), ("down", "tab:red", "x")):
        d = poincare[poincare["direction"] == direction]
        ax_bd.plot(d["omega"], d["p"], marker, color=color, ms=1.5, label=f"{LABELS[direction]} sweep")
    ax_bd.set_ylabel("p~ at mesh phase 0 (Poincaré points)")
    ax_bd.legend(fontsize=7, markerscale=5)
    for _, b in branches.groupby("branch"):
        ax_fl.plot(b["omega"], b["floquet_max"], "-", lw=0.9, color="tab:blue" if b["period"].iloc[0] == 1 else "tab:orange",
                   label=f"period-{b['period'].iloc[0]} branch")  # fmt: skip
    for direction, marker in (("up", "*"), ("down", "s")):
        d = sweep[sweep["direction"] == direction]
        ax_fl.plot(d["omega"], d["floquet_max"], marker, color="k", ms=3, mfc="none", label=f"swept ({direction})")
    ax_fl.axhline(1, color="0.5", lw=0.8, ls=":")
    if len(branches):
        ax_fl.set_ylim(0, min(3.0, float(np.nanmax(branches["floquet_max"])) * 1.05 + 0.05))
    ax_fl.set_ylabel("largest |Floquet multiplier|")
    ax_fl.set_xlabel("ω~")
    ax_fl.legend(fontsize=7)
    fig.tight_layout()
    return fig


def save_figure(fig: plt.Figure, path: str | Path, dpi: int = 130) -> Path:
    """Save ``fig`` as PNG at ``path`` (written to a unique temporary name, then renamed)."""
    from .tables import atomic_write

    try:
        return atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=dpi, metadata={"Software": None}))
    finally:
        plt.close(fig)


# ---- NVH figures: mesh orders and dynamic factor across speed (docs/nvh.md) -----------------
# Drawn from the sweep (or map) and order tables only. The plot_* functions draw one case on
# one Axes (``ax=``, a new figure when omitted) and return it, so that they compose in a
# notebook; the *_figure functions put every case of a study in a panel of its own.

ORDER_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")
IMPACT_COLORS = {"single": "tab:orange", "double": "tab:red"}


def _new_axes(ax, size=(6.0, 3.6)):
    if ax is None:
        _, ax = plt.subplots(figsize=size)
    return ax


def _speed_ticks(ax) -> None:
    ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(5))


def _speed(df: pd.DataFrame) -> tuple[str, str]:
    """Column and label of the speed axis: pinion speed in exact-model tables, else ω~."""
    return ("pinion_speed_rpm", "pinion speed [rpm]") if "pinion_speed_rpm" in df else ("omega", "ω~")


def _mesh_hz_axis(ax, df: pd.DataFrame) -> None:
    """A second x axis in mesh frequency [Hz] over a pinion-speed axis."""
    if "pinion_speed_rpm" not in df or "mesh_frequency_hz" not in df or not len(df):
        return
    hz_per_rpm = float(df["mesh_frequency_hz"].iloc[0] / df["pinion_speed_rpm"].iloc[0])
    top = ax.secondary_xaxis("top", functions=(lambda x: x * hz_per_rpm, lambda f: f / hz_per_rpm))
    top.set_xlabel("mesh frequency [Hz]", fontsize=8)


def _order_quantity(orders: pd.DataFrame, quantity: str) -> tuple[str, str]:
    """Column and axis label of the plotted amplitude: p or the mesh force, in physical units
    where the table has them."""
    if quantity == "force":
        return ("force_amplitude_n", "mesh force amplitude [N]") if "force_amplitude_n" in orders else \
            ("force_amplitude", "mesh force amplitude [k_mm b]")
    return ("amplitude_um", "amplitude of p [µm]") if "amplitude_um" in orders else ("amplitude", "amplitude of p~ [b]")


def _half_step(x: np.ndarray) -> float:
    """Half the spacing of a sorted frequency or speed grid (0.5 for a single point)."""
    return 0.5 * float(np.min(np.diff(x))) if len(x) > 1 else 0.5


def _runs(x: np.ndarray, mask: np.ndarray):
    """(start, stop) of each run of consecutive True in ``mask`` over the sorted grid ``x``,
    extended by half a grid step on each side (the frequencies the run stands for)."""
    half = _half_step(x)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    return [(x[a] - half, x[b - 1] + half) for a, b in zip(edges[::2], edges[1::2])]


def plot_order_tracking(orders: pd.DataFrame, ax=None, shown=(1, 2, 3), directions=("up", "down"),
                        quantity: str = "p"):  # fmt: skip
    """Amplitude of the mesh orders ``shown`` against pinion speed (ω~ for dimensionless cases),
    one colour per order, solid on the increasing and dashed on the decreasing sweep.

    ``orders``: one case's order table; ``quantity``: ``p`` (DTE relative to the kinematic
    error) or ``force`` (dynamic mesh force). Returns the Axes.
    """
    ax = _new_axes(ax)
    x, xlabel = _speed(orders)
    y, ylabel = _order_quantity(orders, quantity)
    for k, color in zip(shown, ORDER_COLORS * 4):
        for direction in directions:
            d = orders[(orders["direction"] == direction) & np.isclose(orders["order"], k)].sort_values(x)
            if len(d):
                ax.plot(d[x], d[y], LINESTYLES[direction], color=color, lw=1.0,
                        label=f"order {k:g} ({LABELS[direction]})")  # fmt: skip
    if ax.has_data():
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    _speed_ticks(ax)
    ax.set_ylabel(ylabel)
    _mesh_hz_axis(ax, orders)
    return ax


def _mark_impacts(ax, sweep: pd.DataFrame, x: str) -> None:
    """Impact regions of a sweep as coloured bars along the top of the panel."""
    d = sweep.sort_values(x)
    for cls, color in IMPACT_COLORS.items():
        for i, (a, b) in enumerate(_runs(d[x].to_numpy(), (d["impact"] == cls).to_numpy())):
            ax.axvspan(a, b, ymin=0.94, ymax=1.0, color=color, lw=0, label=None if i else f"{IMPACT_NAMES[cls]} impacts")


def order_map_grid(orders: pd.DataFrame, direction: str = "up", quantity: str = "p", resolution: int | None = None):
    """The colour map of :func:`plot_order_map` as arrays: cell edges in speed and in order,
    and the amplitude [dB re 1 µm, or re 1 b] of the strongest line in each cell (NaN: none).

    Orders are binned at 1/``resolution`` (default: the largest period of the sweep's periodic
    states, at most 8, at least 2); a state without a period contributes its record's spectrum.
    """
    d = orders[orders["direction"] == direction]
    x, _ = _speed(d)
    y, _ = _order_quantity(d, quantity)
    periods = d.loc[d["period"] > 0, "period"]
    q = resolution or min(max(int(periods.max()) if len(periods) else 1, 2), 8)
    speeds = np.sort(d[x].unique())
    half = _half_step(speeds)
    x_edges = np.concatenate([speeds - half, [speeds[-1] + half]])
    n_bins = round(float(d["order"].max()) * q)
    y_edges = (np.arange(n_bins + 1) + 0.5) / q
    level = np.full((n_bins, len(speeds)), np.nan)
    col = np.searchsorted(speeds, d[x].to_numpy())
    row = np.rint(d["order"].to_numpy() * q).astype(int) - 1
    with np.errstate(divide="ignore"):
        db = 20 * np.log10(d[y].to_numpy())
    keep = (row >= 0) & (row < n_bins) & np.isfinite(db)
    for r, c, v in zip(row[keep], col[keep], db[keep]):
        if not v <= level[r, c]:  # NaN (empty) or a weaker line
            level[r, c] = v
    return x_edges, y_edges, level


def plot_order_map(orders: pd.DataFrame, sweep: pd.DataFrame, ax=None, direction: str = "up", quantity: str = "p",
                   range_db: float = 60.0, resolution: int | None = None):  # fmt: skip
    """Waterfall as a colour map: speed × mesh order × amplitude in dB (re 1 µm for exact-model
    cases, re 1 b otherwise) of one sweep direction, the impact regions of ``sweep`` (that
    case's sweep table) marked along the top. Cells ``range_db`` below the strongest line are
    left blank. Returns the Axes; the QuadMesh is ``ax.collections[0]``.
    """
    ax = _new_axes(ax)
    x_edges, y_edges, level = order_map_grid(orders, direction, quantity, resolution)
    top = np.nanmax(level) if np.isfinite(level).any() else 0.0
    mesh = ax.pcolormesh(x_edges, y_edges, np.ma.masked_invalid(level), cmap="viridis", vmin=top - range_db, vmax=top,
                         shading="flat")  # fmt: skip
    unit = "µm" if "amplitude_um" in orders else "b"
    if quantity == "force":
        unit = "N" if "force_amplitude_n" in orders else "k_mm b"
    ax.figure.colorbar(mesh, ax=ax, label=f"dB re 1 {unit}", pad=0.02)
    x, xlabel = _speed(orders)
    ax.set_ylim(y_edges[0], y_edges[-1] + 0.08 * (y_edges[-1] - y_edges[0]))  # room for the impact bars
    _mark_impacts(ax, sweep[sweep["direction"] == direction], x)
    ax.set_xlabel(xlabel)
    _speed_ticks(ax)
    ax.set_ylabel("mesh order")
    return ax


def plot_dynamic_factor(sweep: pd.DataFrame, ax=None, directions=("up", "down", "ltv"), shade: str = "up"):
    """Dynamic factor (largest over static mesh force) against pinion speed (ω~ for
    dimensionless cases); where the ``shade`` sweep's teeth separate, and where they reach the
    back side, shaded. Returns the Axes."""
    ax = _new_axes(ax)
    x, xlabel = _speed(sweep)
    s = sweep[sweep["direction"] == shade].sort_values(x)
    for column, color, label in (("separation_fraction", "tab:blue", "teeth separate"),
                                 ("back_contact_fraction", "tab:red", "back-side contact")):  # fmt: skip
        for i, (a, b) in enumerate(_runs(s[x].to_numpy(), (s[column] > 0).to_numpy())):
            ax.axvspan(a, b, color=color, alpha=0.15, lw=0, label=None if i else f"{label} ({LABELS[shade]})")
    for direction in directions:
        d = sweep[sweep["direction"] == direction].sort_values(x)
        if len(d):
            ax.plot(d[x], d["dynamic_factor"], LINESTYLES[direction], color="k", lw=0.9, label=LABELS[direction])
    ax.axhline(1.0, color="0.5", lw=0.6, ls=":")
    # An LTV peak near a parametric instability can dwarf the NLTV response: scale to the latter.
    nltv = sweep.loc[sweep["direction"] != "ltv", "dynamic_factor"].max()
    if np.isfinite(nltv) and sweep["dynamic_factor"].max() > 1.5 * nltv:
        ax.set_ylim(min(0.9, float(sweep["dynamic_factor"].min())), 1.25 * nltv)
    ax.set_xlabel(xlabel)
    _speed_ticks(ax)
    ax.set_ylabel("dynamic factor")
    _mesh_hz_axis(ax, sweep)
    return ax


def _study_panels(study_map: pd.DataFrame, varied: list[str], title: str, draw, size=(4.6, 3.2)) -> plt.Figure:
    """One panel per case of a study, ``draw(ax, case_name, case_rows)`` drawing each; one
    legend for the figure below the panels."""
    cases = list(_case_tables(study_map, varied))
    ncols = min(3, len(cases)) or 1
    nrows = max(1, math.ceil(len(cases) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(size[0] * ncols, size[1] * nrows), squeeze=False)
    for ax, (name, values, d) in zip(axes.flat, cases):
        draw(ax, name, d)
        ax.set_title(case_label(values), fontsize=9)
    for ax in list(axes.flat)[len(cases):]:
        ax.set_visible(False)
    legend = {}
    for ax in axes.flat:
        for h, label in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(label, h)
    width = size[0] * ncols
    columns = max(1, min(len(legend), int(width // 2.1)))  # entries of up to ~25 characters
    rows = math.ceil(len(legend) / columns)
    top = 0.95 if "pinion_speed_rpm" in study_map else 0.5  # room for a mesh-frequency axis on top
    height = size[1] * nrows + top + 0.15 + 0.22 * rows
    fig.set_size_inches(width, height)
    if legend:
        fig.legend(legend.values(), legend.keys(), loc="lower center", ncol=columns, fontsize=8, frameon=False)
    fig.suptitle(title)
    # Fixed margins [in]: tight_layout costs seconds with log and secondary axes.
    fig.subplots_adjust(left=0.8 / width, right=1 - 0.25 / width, top=1 - top / height,
                        bottom=(0.65 + 0.22 * rows) / height, wspace=0.4, hspace=0.75 + top - 0.5)  # fmt: skip
    return fig


def order_tracking_figure(study_map: pd.DataFrame, orders: pd.DataFrame, varied: list[str], title: str = "",
                          quantity: str = "p") -> plt.Figure:  # fmt: skip
    """Order tracking of every case of a study (:func:`plot_order_tracking`); ``orders`` is
    the study's order tables with a ``case`` column."""
    return _study_panels(study_map, varied, title,
                         lambda ax, name, d: plot_order_tracking(orders[orders["case"] == name], ax, quantity=quantity))


def order_map_figure(study_map: pd.DataFrame, orders: pd.DataFrame, varied: list[str], title: str = "",
                     direction: str = "up") -> plt.Figure:  # fmt: skip
    """Order colour map of every case of a study (:func:`plot_order_map`), ``direction`` sweep."""
    return _study_panels(study_map, varied, title,
                         lambda ax, name, d: plot_order_map(orders[orders["case"] == name], d, ax, direction=direction),
                         size=(5.2, 3.2))  # fmt: skip


def dynamic_factor_figure(study_map: pd.DataFrame, varied: list[str], title: str = "") -> plt.Figure:
    """Dynamic factor of every case of a study (:func:`plot_dynamic_factor`)."""
    return _study_panels(study_map, varied, title, lambda ax, name, d: plot_dynamic_factor(d, ax))
