"""Figures in the conventions of the source (docs/model.md §5), drawn from the tables only.

Library-safe, as python-control's plotting is: importing this module chooses no matplotlib
backend (the ``gearpipe figure`` command picks Agg); every function draws into a passed ``ax``
(or ``fig``), or into a new pyplot figure when none is given, and returns what it drew. Labels
come from the tables: symbols and units of their columns (``units`` in the metadata), the
case's parameters, and its physical scales where the table has them (``pinion_torque``,
``mesh_frequency_hz``), so nothing here knows a study.

Shared helpers for figure functions (also those of other modules): :func:`axis_label`,
:func:`case_label`, :func:`bounded_top` / :func:`bounded_range`, :func:`clip_ylim`,
:func:`mark_off_scale`, :func:`physical_axis`, :func:`style_legends` / :func:`legend_room`,
:func:`class_color`, :func:`new_axes`.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.legend_handler import HandlerTuple
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import NullLocator

from .columns import TABLES
from .eom import dead_zone

# -- labels ----------------------------------------------------------------------------------

#: Mathtext symbol of each column (docs/model.md names); units come from the table.
SYMBOLS = {
    "omega": r"$\tilde{\omega}$",
    "t": r"$\tilde{t}$",
    "p": r"$\tilde{p}$",
    "dp": r"$\mathrm{d}\tilde{p}/\mathrm{d}\tilde{t}$",
    "rms": r"$\tilde{p}_\mathrm{rms}$",
    "mean": r"$\overline{\tilde{p}}$",
    "min": r"$\tilde{p}_\min$",
    "max": r"$\tilde{p}_\max$",
    "Tp": r"$\tilde{T}_p$",
    "xi": r"$\xi$",
    "eta": r"$\eta$",
    "damping_ratio": r"$\zeta$",
    "lpa_1": r"$\lambda_{pa1}$",
    "lga_1": r"$\lambda_{ga1}$",
    "ka_1": r"$k_{a1}$",
    "ea_1": r"$e_{a1}$",
    "phip_1": r"$\phi_{p1}$",
    "phig_1": r"$\phi_{g1}$",
    "phik_1": r"$\phi_{k1}$",
    "phie_1": r"$\phi_{e1}$",
    "km": r"$\tilde{k}_m$",
    "lpm": r"$\tilde{\lambda}_{pm}$",
    "lgm": r"$\tilde{\lambda}_{gm}$",
    "floquet_max": r"largest $|\mu|$ (Floquet)",
    "pinion_torque": r"$T_p$",
    "mesh_frequency_hz": "mesh frequency",
    "pinion_speed_rpm": "pinion speed",
    "dte_um": "DTE",
    "mesh_force_n": "mesh force",
    "order": "mesh order",
    "amplitude": r"amplitude of $\tilde{p}$",
    "lambda_p_t": r"$\tilde{\lambda}_p$",
    "lambda_g_t": r"$\tilde{\lambda}_g$",
    "k_t": r"$\tilde{k}$",
    "e_t": r"$\tilde{e} = e/b$",
    "roll_angle": "pinion roll angle",
}


def column_unit(column: str, table: pd.DataFrame | None = None) -> str:
    """Unit of ``column``: from ``table``'s metadata when it has one, else the package's column list."""
    units = (getattr(table, "attrs", None) or {}).get("gearpipe", {}).get("units", {})
    if column in units:
        return units[column]
    from .tables import column_units

    return column_units([column])[column]


def symbol(column: str) -> str:
    """Mathtext symbol of a column or parameter (:data:`SYMBOLS`); ``coast.ea_1`` is ``coast`` and
    the symbol of ``ea_1``; unknown names as they are, underscores as spaces."""
    if column in SYMBOLS:
        return SYMBOLS[column]
    prefix, dot, rest = column.rpartition(".")
    if dot and rest in SYMBOLS:
        return f"{prefix} {SYMBOLS[rest]}"
    return column.replace("_", " ")


def axis_label(column: str, table: pd.DataFrame | None = None, unit: str | None = None) -> str:
    """``symbol [unit]`` of a column (:func:`symbol`; no unit if dimensionless)."""
    symbol_ = symbol(column)
    unit = column_unit(column, table) if unit is None else unit
    return f"{symbol_} [{unit}]" if unit and unit != "-" else symbol_


#: Columns of a result table that are not case parameters (those of gearpipe.columns).
RESULT_COLUMNS = frozenset(TABLES["sweep"].columns) | frozenset(TABLES["map"].columns) | {"pinion_torque"}


def _tied(table: pd.DataFrame, key: str) -> list[str]:
    """Parameter columns equal to ``key`` in every row (a study that varies them together)."""
    if table is None or key not in table or not pd.api.types.is_numeric_dtype(table[key]) or table[key].nunique() < 2:
        return []
    return [
        c
        for c in table.columns
        if c != key
        and c not in RESULT_COLUMNS
        and pd.api.types.is_numeric_dtype(table[c])
        and np.array_equal(table[c].to_numpy(), table[key].to_numpy())
    ]


def _torque(table: pd.DataFrame | None) -> str | None:
    """The case's pinion torque in N m, when the table carries it (exact-model cases): a column, or
    the ``groups`` of its metadata."""
    if table is None:
        return None
    if "pinion_torque" in table and table["pinion_torque"].nunique() == 1:
        value, unit = float(table["pinion_torque"].iloc[0]), column_unit("pinion_torque", table)
    else:
        value = (table.attrs.get("gearpipe", {}).get("parameters", {}).get("groups") or {}).get("pinion_torque")
        if value is None:
            return None
        value, unit = float(value), "N m"  # the unit of the groups' pinion_torque (gearpipe.tca.condense)
    return f"{SYMBOLS['pinion_torque']} = {value:g} {unit}"


def load_case_label(condensed: pd.DataFrame) -> str:
    """``T125 (T_p = 125 N m)``: a condensed table's load case and its torque, from its metadata."""
    name = str(condensed.attrs.get("gearpipe", {}).get("parameters", {}).get("load_case", ""))
    torque = _torque(condensed)
    return f"{name} ({torque})" if name and torque else name or torque or ""


def frequency_label(omega: float, direction: str | None = None) -> str:
    """``ω~ = 1.975 (increasing sweep)``."""
    return rf"$\tilde{{\omega}}$ = {omega:g}" + (f" ({LABELS.get(direction, direction)} sweep)" if direction else "")


def _shares_torque(study: pd.DataFrame | None, key: str, value: str) -> bool:
    """Whether ``study`` has load cases other than ``value`` at the pinion torque of ``value``."""
    if study is None or key not in study or "pinion_torque" not in study:
        return False
    torque = study.loc[study[key] == value, "pinion_torque"]
    return bool(len(torque)) and study.loc[study["pinion_torque"] == torque.iloc[0], key].nunique() > 1


def case_label(varied: dict, table: pd.DataFrame | None = None, study: pd.DataFrame | None = None) -> str:
    """Label of a case from its varied parameters, e.g. ``T~p = 0.2, ξ = 0.03``.

    A named load case (a string parameter) is shown as its pinion torque in N m when ``table`` (the
    case's rows) has it, with its name where ``study`` has other load cases at the same torque
    (e.g. symmetric and asymmetric flanks); parameters that ``study`` (the whole map) varies
    together are written ``λpa1 = λga1 = 0.1``.
    """
    parts = []
    for key, value in varied.items():
        if isinstance(value, str):
            torque = _torque(table) if key == "load_case" or key.endswith("load") else None
            if torque and _shares_torque(study, key, value):
                torque = f"{value} ({torque})"
            parts.append(torque or f"{key.replace('_', ' ')}: {value}")
            continue
        names = " = ".join(symbol(k) for k in [key, *_tied(study, key)])
        parts.append(f"{names} = {value:g}")
    return ", ".join(parts)


# -- y-limits that show the bounded states ---------------------------------------------------------


def bounded_top(values, factor: float = 7.0, quantile: float = 0.9, reference=None) -> float:
    """Top of a y-axis that shows the bounded states and leaves out a few huge ones.

    A state counts as off-scale when it exceeds ``factor`` times the ``quantile`` of the finite
    values (of ``reference`` when given, e.g. the NLTV sweeps when ``values`` also hold an LTV curve
    near a parametric resonance): a response growing towards divergence (hundreds of b) or one huge
    period-two branch would otherwise flatten all the rest. The largest resonance peaks of the
    default studies reach about six times the 90 % quantile of their NLTV sweeps, hence the factor 7.

    Returns
    -------
    float
        1.08 times the largest value kept (1 when there is none).
    """
    y = np.asarray(values, dtype=float)
    y = y[np.isfinite(y)]
    if not len(y):
        return 1.0
    ref = y if reference is None else np.asarray(reference, dtype=float)
    ref = ref[np.isfinite(ref)]
    kept = y[y <= factor * max(np.quantile(ref if len(ref) else y, quantile), 1e-300)]
    top = float(kept.max()) if len(kept) else float(y.max())
    return 1.08 * top if top > 0 else 1.0


def bounded_range(values, factor: float = 7.0, quantile: float = 0.9) -> tuple[float, float]:
    """(bottom, top) of an axis around the median, each side as :func:`bounded_top` would choose."""
    y = np.asarray(values, dtype=float)
    y = y[np.isfinite(y)]
    if not len(y):
        return -1.0, 1.0
    mid = float(np.median(y))
    return mid - bounded_top(mid - y[y < mid], factor, quantile), mid + bounded_top(y[y > mid] - mid, factor, quantile)


def clip_ylim(ax, values, bottom: float | None = 0.0, **kw) -> float:
    """Set ``ax``'s y-limits to the bounded part of ``values`` (:func:`bounded_top`); returns the top."""
    top = bounded_top(values, **kw)
    ax.set_ylim(bottom if bottom is not None else ax.get_ylim()[0], top)
    return top


OFF_SCALE_LABEL = "off scale (peak written)"


def mark_off_scale(ax, x, y, top: float, color="k", fmt: str = "{:.3g}") -> list:
    """One ▲ on the top edge of ``ax`` per run of consecutive points of (``x``, ``y``) above ``top``,
    at the run's peak, with the peak value written beside it.

    Returns
    -------
    list
        The marker lines drawn (empty when nothing is off scale); the first is labelled
        :data:`OFF_SCALE_LABEL` for a legend.
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    above = np.isfinite(y) & (y > top)
    drawn = []
    edges = np.flatnonzero(np.diff(np.concatenate(([0], above.astype(int), [0]))))
    for start, stop in zip(edges[::2], edges[1::2]):
        i = start + int(np.argmax(y[start:stop]))
        (line,) = ax.plot(
            [x[i]],
            [1.0],
            marker=10,
            ls="none",
            color=color,
            ms=7,
            clip_on=False,
            transform=ax.get_xaxis_transform(),
            label="_off_scale",
        )
        ax.annotate(
            fmt.format(y[i]),
            (x[i], 1.0),
            xycoords=ax.get_xaxis_transform(),
            xytext=(-5, -4),
            textcoords="offset points",
            ha="right",
            va="top",
            fontsize=6,
            color=color,
            bbox={"fc": "white", "ec": "none", "pad": 0.5, "alpha": 0.8},  # readable over crosses and curves
        )
        drawn.append(line)
    return drawn


#: Crosses near the top of a panel where a response is unbounded: (colour, height) of the NLTV
#: sweeps (the response diverged) and of the LTV one (its periodic state is unstable: the linear
#: part is parametrically unstable there, whatever the NLTV response does).
UNBOUNDED_MARKS = {False: ("tab:red", 0.94), True: ("0.55", 0.89)}
LTV_UNBOUNDED_LABEL = "LTV unbounded"


def _mark_unbounded(ax, d: pd.DataFrame, ltv: bool) -> list:
    """Frequencies where the response of one sweep ``d`` is unbounded, as crosses near the top of
    the panel (those of the LTV sweep, ``ltv``, grey and lower, see ``UNBOUNDED_MARKS``)."""
    sel = d[d["status"] == "unbounded"] if "status" in d else d.iloc[:0]
    if not len(sel):
        return []
    color, y = UNBOUNDED_MARKS[ltv]
    return ax.plot(sel["omega"], np.full(len(sel), y), "x", color=color, ms=4, transform=ax.get_xaxis_transform())


def physical_axis(ax, table: pd.DataFrame, column: str = "mesh_frequency_hz", x: str = "omega", where="top"):
    """A second x-axis in physical units (``mesh_frequency_hz``, ``pinion_speed_rpm``) when ``table``
    has the column and it is proportional to ``x``; else None."""
    if table is None or column not in table or x not in table:
        return None
    ratio = (table[column] / table[x]).to_numpy(dtype=float)
    ratio = ratio[np.isfinite(ratio)]
    if not len(ratio) or not np.allclose(ratio, ratio[0], rtol=1e-6) or ratio[0] <= 0:
        return None
    r = float(ratio[0])
    sec = ax.secondary_xaxis(where, functions=(lambda w: w * r, lambda f: f / r))
    sec.set_xlabel(axis_label(column, table), fontsize=8)
    sec.tick_params(labelsize=7)
    return sec


# -- legends: one for line styles, one for markers, outside the data ------------------------------


def style_legends(
    target,
    lines: dict,
    markers: dict,
    where: str = "right",
    fontsize: int = 7,
    marker_title: str = "",
    top: float | None = None,
) -> list:
    """Two legends outside the data: ``lines`` (label → handle) and ``markers`` (label → handle or
    tuple of handles, drawn side by side).

    ``target`` is an Axes (legends right of it, or ``below`` it) or a Figure (legends side by side
    hanging from ``top``, a fraction of the figure's height, or at its bottom edge; leave them room
    with ``tight_layout(rect=...)``, see :func:`legend_room`). Returns the legends drawn.
    """
    is_fig = not hasattr(target, "transAxes")
    specs = [(lines, "lines"), (markers, marker_title or "markers")]
    specs = [(h, t) for h, t in specs if h]
    drawn = []
    for i, (handles, title) in enumerate(specs):
        if is_fig:
            kw = {
                "loc": "lower center" if top is None else "upper center",
                "bbox_to_anchor": ((i + 0.5) / len(specs), top or 0.0),
                "ncol": 2 if len(handles) > 4 else 1,
            }
        elif where == "below":
            kw = {"loc": "upper center", "bbox_to_anchor": ((i + 0.5) / len(specs), -0.16), "ncol": 1}
        else:
            kw = {"loc": "upper left" if i == 0 else "lower left", "bbox_to_anchor": (1.01, 1.0 if i == 0 else 0.0)}
        leg = target.legend(
            list(handles.values()),
            list(handles.keys()),
            fontsize=fontsize,
            frameon=False,
            title=title,
            title_fontsize=fontsize,
            handler_map={tuple: HandlerTuple(ndivide=None)},
            **kw,
        )
        if not is_fig and i < len(specs) - 1:
            target.add_artist(leg)  # keep it when the next legend is drawn
        drawn.append(leg)
    return drawn


def legend_room(*handle_sets: dict) -> float:
    """Height in inches that :func:`style_legends` needs under the panels of a figure for these
    handle sets (up to four entries in one column, more in two)."""
    rows = max((math.ceil(len(h) / (2 if len(h) > 4 else 1)) for h in handle_sets if h), default=0)
    return 0.45 + 0.17 * rows


def _line(ls="-", color="k", lw=1.0) -> Line2D:
    return Line2D([], [], ls=ls, color=color, lw=lw)


def _marker(marker, filled=True, color="k", ms=5) -> Line2D:
    return Line2D([], [], ls="none", marker=marker, color=color, ms=ms, mfc=color if filled else "none", mew=0.8)


def set_margins(
    fig, nrows: int, ncols: int, left: float, right: float, top: float, bottom: float, wgap: float, hgap: float
):
    """Place a figure's grid of panels by margins and gaps in inches (``wgap`` between columns,
    ``hgap`` between rows). Multi-panel figures use fixed margins rather than ``tight_layout``,
    which lays out every tick label and title of every panel twice more before the figure is
    drawn (0.2 to 0.6 s a figure)."""
    width, height = fig.get_size_inches()
    panel_w = (width - left - right - (ncols - 1) * wgap) / ncols
    panel_h = (height - top - bottom - (nrows - 1) * hgap) / nrows
    fig.subplots_adjust(
        left=left / width,
        right=1 - right / width,
        top=1 - top / height,
        bottom=bottom / height,
        wspace=wgap / panel_w,
        hspace=hgap / panel_h,
    )


def new_axes(ax, figsize=(6, 3.6)):
    """``ax``, or the Axes of a new pyplot figure of ``figsize`` when it is None."""
    if ax is not None:
        return ax
    return plt.subplots(figsize=figsize, layout="constrained")[1]


# -- frequency response ----------------------------------------------------------------------------

LINESTYLES = {"up": "-", "down": "--", "ltv": ":"}
LABELS = {"up": "increasing", "down": "decreasing", "ltv": "LTV"}
# (marker, filled) per (class, direction); docs/model.md §5.
IMPACT_MARKERS = {
    ("none", "up"): ("*", True),
    ("none", "down"): ("s", False),
    ("single", "up"): ("o", True),
    ("single", "down"): ("o", False),
    ("double", "up"): ("+", True),
    ("double", "down"): ("v", False),
}
IMPACT_NAMES = {"none": "no impact", "single": "single-sided impact", "double": "double-sided impact"}
MESH_COLORS = ("k", "tab:blue", "tab:orange", "tab:green")


def _scatter(ax, x, y, marker, filled, size=14, color="k"):
    if marker == "+":  # a line marker: no face to fill
        return ax.scatter(x, y, s=size, marker=marker, c=color, linewidths=0.7)
    return ax.scatter(
        x, y, s=size, marker=marker, edgecolors=color, facecolors=color if filled else "none", linewidths=0.7
    )


def _top(sweeps) -> float:
    """Top of a frequency-response panel: all curves, scaled by the NLTV sweeps (:func:`bounded_top`)."""
    d = pd.concat(list(sweeps), ignore_index=True)
    return bounded_top(d["rms"], reference=d.loc[d["direction"] != "ltv", "rms"])


def plot_frequency_response(
    sweep: pd.DataFrame,
    ax=None,
    *,
    markers: bool = True,
    every: int = 2,
    color="k",
    top: float | None = None,
    legend: bool = True,
    legend_where: str = "right",
):
    """p~_rms against ω~ of one case: lines per direction, impact markers on the NLTV sweeps.

    Parameters
    ----------
    sweep : DataFrame
        A sweep table (or one case of a map table).
    ax : Axes, optional
        Where to draw; a new figure when omitted.
    markers, every : bool, int
        Impact-class markers on every ``every``-th frequency of the NLTV sweeps.
    color : color
        Colour of this case's lines (to tell cases apart on one panel).
    top : float, optional
        Top of the y-axis; by default that of the bounded states (:func:`bounded_top`). States
        above it (a response growing towards divergence, an LTV curve near a parametric
        resonance) are marked off scale.
    legend : bool
        Draw the line-style and marker legends beside (``legend_where``) the axes.

    Returns
    -------
    Axes
    """
    ax = new_axes(ax)
    top = _top([sweep]) if top is None else top
    for direction in ("up", "down", "ltv"):
        d = sweep[sweep["direction"] == direction].sort_values("omega")
        if d.empty:
            continue
        ax.plot(d["omega"], d["rms"], LINESTYLES[direction], color=color, lw=0.9)
        mark_off_scale(ax, d["omega"], d["rms"], top, color=color)
        _mark_unbounded(ax, d, direction == "ltv")
        if not markers or direction == "ltv":
            continue
        d = d.iloc[::every]
        d = d[d["rms"] <= top]
        for cls in ("none", "single", "double"):
            sel = d[d["impact"] == cls]
            if len(sel):
                marker, filled = IMPACT_MARKERS[(cls, direction)]
                _scatter(ax, sel["omega"], sel["rms"], marker, filled, color=color)
    ax.set_ylim(0, top)
    ax.set_xlabel(axis_label("omega", sweep))
    ax.set_ylabel(axis_label("rms", sweep))
    if legend:
        style_legends(ax, *frequency_response_handles([sweep], off_scale=has_off_scale(ax)), where=legend_where)
    return ax


def frequency_response_handles(
    tables, colors: dict | None = None, branches: pd.DataFrame | None = None, off_scale: bool = True
):
    """Legend handles (lines, markers) for the curves and classes present in ``tables``;
    ``colors`` maps a label (e.g. a mesh model) to its colour, ``branches`` adds continued branches,
    ``off_scale`` the off-scale mark (see :func:`has_off_scale`)."""
    d = pd.concat(list(tables), ignore_index=True)
    lines = {
        LABELS[k] + (" sweep" if branches is not None else ""): _line(LINESTYLES[k])
        for k in LINESTYLES
        if (d["direction"] == k).any()
    }
    for label, c in (colors or {}).items():
        lines[label] = _line("-", c, lw=2.5)
    if branches is not None:
        for n in sorted(branches["period"].unique()):
            for flag, ls in ((True, "-"), (False, "--")):
                if (branches[branches["period"] == n]["stable"] == flag).any():
                    lines[f"period-{n} branch, {'stable' if flag else 'unstable'}"] = _line(ls, branch_color(n))
    nltv = d[d["direction"] != "ltv"]
    markers = {}
    for cls in ("none", "single", "double"):
        dirs = [k for k in ("up", "down") if ((nltv["impact"] == cls) & (nltv["direction"] == k)).any()]
        if dirs:
            markers[IMPACT_NAMES[cls]] = tuple(_marker(*IMPACT_MARKERS[(cls, k)]) for k in dirs)
    if branches is not None:
        for kind, (marker, c) in BIFURCATION_MARKERS.items():
            if (branches["bifurcation"] == kind).any():
                markers[kind] = _marker(marker, False, c, ms=6)
    if "status" in d:
        unbounded = d["status"] == "unbounded"
        ltv = d["direction"] == "ltv"
        if (unbounded & ~ltv).any():
            markers["unbounded"] = _marker("x", True, UNBOUNDED_MARKS[False][0])
        if (unbounded & ltv).any():
            markers[LTV_UNBOUNDED_LABEL] = _marker("x", True, UNBOUNDED_MARKS[True][0])
    if off_scale:
        markers[OFF_SCALE_LABEL] = _marker(10, True, "k", ms=7)
    return lines, markers


def has_off_scale(*axes) -> bool:
    """Whether :func:`mark_off_scale` marked anything on ``axes``."""
    return any(line.get_label() == "_off_scale" for ax in axes for line in ax.get_lines())


MARKER_TITLE = "filled: increasing, open: decreasing"


def _case_tables(study_map: pd.DataFrame, varied: list[str]):
    for name, d in study_map.groupby("case", sort=False):
        yield name, {k: d[k].iloc[0] if isinstance(d[k].iloc[0], str) else float(d[k].iloc[0]) for k in varied}, d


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


def frequency_response_figure(
    study_map: pd.DataFrame, varied: list[str] | None = None, title: str | None = None, fig=None
):
    """One panel per case of a study map: increasing, decreasing and LTV curves with impact markers.

    When the study varies the mesh model with something else, the mesh models of the same gear
    pair share a panel (the first in black), so they can be compared directly. ``varied`` and
    ``title`` default to the map's metadata. Panels of exact-model cases are titled by the
    pinion torque and have a second x-axis in Hz.
    """
    meta = study_map.attrs.get("gearpipe", {}).get("parameters", {})
    varied = list(meta.get("varied", []) if varied is None else varied)
    title = meta.get("title", "") if title is None else title
    overlay = "mesh" in varied and len(varied) > 1
    keys = [k for k in varied if not (overlay and k == "mesh")]
    cases = list(_case_tables(study_map, varied))
    panels = list(dict.fromkeys(tuple((k, v[k]) for k in keys) for _, v, _ in cases))
    nrows, ncols, where = _panel_grid([dict(p) for p in panels])
    physical = "mesh_frequency_hz" in study_map
    size = (max(4.2 * ncols, 9), (3.1 if physical else 2.8) * nrows + 1.6)
    fig = fig or plt.figure(figsize=size)
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True)
    meshes = list(dict.fromkeys(v.get("mesh") for _, v, _ in cases))
    colors = {m: MESH_COLORS[i % len(MESH_COLORS)] for i, m in enumerate(meshes)} if overlay else {}
    by_panel: dict[tuple, list] = {}
    for _name, values, d in cases:
        by_panel.setdefault(tuple((k, values[k]) for k in keys), []).append((values, d))
    for panel, members in by_panel.items():
        r, c = where[panels.index(panel)]
        ax = axes[r][c]
        top = _top(d for _, d in members)
        for values, d in members:
            plot_frequency_response(d, ax, color=colors.get(values.get("mesh"), "k"), top=top, legend=False)
        ax.set_title(case_label(dict(panel), members[0][1], study_map), fontsize=9)
        if physical_axis(ax, members[0][1]) is not None and r:
            ax.secondary_xaxis("top").set_visible(False)
    for r, c in np.ndindex(nrows, ncols):
        if not axes[r][c].has_data():
            axes[r][c].set_visible(False)
        elif r + 1 < nrows and axes[r + 1][c].has_data():
            axes[r][c].set_xlabel("")  # shared with the panel below
    lines, markers = frequency_response_handles([d for _, _, d in cases], colors, off_scale=has_off_scale(*axes.flat))
    room = legend_room(lines, markers)
    style_legends(fig, lines, markers, marker_title=MARKER_TITLE, top=room / fig.get_size_inches()[1])
    fig.suptitle(title)
    # Inches: the title and the panel titles above, and every exact-model panel's axis in Hz;
    # tick labels and axis label below, the legends under all.
    set_margins(fig, nrows, ncols, 0.75, 0.25, 0.75 + 0.45 * physical, room + 0.55, 0.8, 0.45 + 0.5 * physical)
    return fig


# -- class maps: colour bands -----------------------------------------------------------------

#: Colour per class of the impact and steady-state maps (period-n: :func:`period_color`).
CLASS_COLORS = {
    "no impact": "#dcdcdc",
    "single-sided impact": "#6baed6",
    "double-sided impact": "#08306b",
    "period-1": "#dcdcdc",
    "quasi-periodic": "tab:pink",
    "chaotic": "black",
    "quasi-periodic or chaotic": "tab:purple",
    "transient": "khaki",
    "unbounded": "tab:red",
}
_PERIOD_COLORS = {
    2: "tab:blue",
    3: "tab:cyan",
    4: "tab:green",
    5: "gold",
    6: "tab:olive",
    7: "lightseagreen",
    8: "tab:orange",
    16: "tab:brown",
    32: "sienna",
}


def period_color(n: int):
    """Colour of a period-``n`` state (n ≥ 2) in the steady-state map; others from a colour map."""
    return _PERIOD_COLORS.get(int(n), plt.get_cmap("viridis")(min(math.log2(max(n, 2)) / 6, 1.0)))


def class_color(category: str):
    """Colour of a map category as :func:`map_categories` names it."""
    if category.startswith("period-") and category != "period-1":
        return period_color(int(category.split("-")[1]))
    return CLASS_COLORS[category]


def map_categories(d: pd.DataFrame, column: str = "steady_state") -> pd.Series:
    """Category of each swept state for a map: ``column`` ``impact`` gives the impact class,
    ``steady_state`` the attractor with its period (``period-2``, ...) and quasi-periodic and
    chaotic apart (from the ``attractor`` column where the table has it); ``unbounded`` where the
    response diverged."""
    if column == "impact":
        cat = d["impact"].map(IMPACT_NAMES).astype(object)
    else:
        kind = d["attractor"] if "attractor" in d else d["steady_state"]
        period = d["period"].astype(int).astype(str)
        cat = kind.astype(object).replace({"quasi-periodic-or-chaotic": "quasi-periodic or chaotic"})
        cat = cat.where(~kind.isin(["period-one", "period-n"]), "period-" + period)
    if "status" in d:
        cat = cat.where(d["status"] != "unbounded", "unbounded")
    return cat.astype(str)


def _category_order(categories) -> list[str]:
    fixed = list(IMPACT_NAMES.values()) + ["period-1"]
    periods = sorted({c for c in categories if c.startswith("period-") and c != "period-1"}, key=lambda c: int(c[7:]))
    rest = ["quasi-periodic", "quasi-periodic or chaotic", "chaotic", "transient", "unbounded"]
    return [c for c in fixed + periods + rest if c in set(categories)]


def _edges(omega: np.ndarray) -> np.ndarray:
    mid = (omega[1:] + omega[:-1]) / 2
    first = omega[0] - (mid[0] - omega[0]) if len(mid) else omega[0] - 0.5
    last = omega[-1] + (omega[-1] - mid[-1]) if len(mid) else omega[-1] + 0.5
    return np.concatenate(([first], mid, [last]))


def plot_class_bands(
    study_map: pd.DataFrame, column: str = "steady_state", ax=None, varied: list[str] | None = None, legend: bool = True
) -> dict:
    """Map of classes as colour bands against ω~: one row per case, the increasing sweep in the
    upper and the decreasing in the lower half. See :func:`map_categories` for the classes.

    Returns
    -------
    dict
        ``(case, direction)`` → the QuadMesh of that band (its colours decode with :func:`class_color`).
    """
    varied = list(
        study_map.attrs.get("gearpipe", {}).get("parameters", {}).get("varied", []) if varied is None else varied
    )
    cases = list(_case_tables(study_map, varied))
    ax = new_axes(ax, (11, 0.5 * len(cases) + 1.6))
    nltv = study_map[study_map["direction"].isin(["up", "down"])]
    order = _category_order(map_categories(nltv, column))
    cmap = ListedColormap([class_color(c) for c in order])
    norm = BoundaryNorm(np.arange(len(order) + 1) - 0.5, len(order))
    bands = {}
    for row, (name, _values, d) in enumerate(cases):
        for direction, (y0, y1) in (("up", (row - 0.42, row - 0.02)), ("down", (row + 0.02, row + 0.42))):
            s = d[d["direction"] == direction].sort_values("omega")
            if s.empty:
                continue
            codes = map_categories(s, column).map({c: i for i, c in enumerate(order)}).to_numpy(dtype=float)
            bands[(name, direction)] = ax.pcolormesh(
                _edges(s["omega"].to_numpy(dtype=float)),
                [y0, y1],
                codes[None, :],
                cmap=cmap,
                norm=norm,
                shading="flat",
                rasterized=False,
            )
    ax.set_yticks(range(len(cases)), [case_label(v, d, study_map) for _, v, d in cases], fontsize=8)
    ax.set_ylim(len(cases) - 0.5, -0.5)
    ax.set_xlabel(axis_label("omega", study_map))
    if (
        len(cases)
        and all(physical_axis(ax, d) is not None for _, _, d in cases[:1])
        and len({round(float((d["mesh_frequency_hz"] / d["omega"]).iloc[0]), 6) for _, _, d in cases}) > 1
    ):
        for sec in ax.child_axes:  # cases of different natural frequencies share no Hz scale
            sec.remove()
    if legend:
        handles = {c: Patch(facecolor=class_color(c), edgecolor="0.5", lw=0.4) for c in order}
        ax.legend(
            list(handles.values()),
            list(handles.keys()),
            loc="upper left",
            bbox_to_anchor=(1.01, 1.0),
            fontsize=7,
            frameon=False,
            title="each row: increasing sweep above,\ndecreasing below",
            title_fontsize=7,
        )
    return bands


def class_map_figure(
    study_map: pd.DataFrame,
    varied: list[str] | None = None,
    column: str = "steady_state",
    title: str | None = None,
    fig=None,
):
    """The steady-state (``column`` ``steady_state``) or impact (``impact``) map of a study as colour bands."""
    n = study_map["case"].nunique()
    fig = fig or plt.figure(figsize=(11, 0.5 * n + 1.9))
    ax = fig.add_subplot()
    plot_class_bands(study_map, column, ax, varied)
    title = study_map.attrs.get("gearpipe", {}).get("parameters", {}).get("title", "") if title is None else title
    ax.set_title(title)
    fig.tight_layout()
    return fig


# -- model figures -------------------------------------------------------------------------------------


def mesh_parameters_figure(condensed: dict[str, pd.DataFrame], fig=None):
    """λp~, λg~, k~ and e~ against pinion roll angle over one mesh cycle, one line per load case
    (``condensed`` maps a label to a condensed table)."""
    fig = fig or plt.figure(figsize=(9, 6))
    axes = fig.subplots(2, 2, sharex=True)
    styles = ["-", "--", "-.", ":", (0, (5, 1)), (0, (1, 1))]
    columns = ("lambda_p_t", "lambda_g_t", "k_t", "e_t")
    for (label, c), ls in zip(condensed.items(), styles * 4):
        x = np.degrees(c["roll_angle"] - c["roll_angle"].iloc[0])
        for ax, col in zip(axes.flat, columns):
            ax.plot(
                np.append(x, x.iloc[-1] + x.iloc[1]),
                np.append(c[col], c[col].iloc[0]),
                color="k",
                ls=ls,
                lw=1,
                label=label,
            )
    first = next(iter(condensed.values()), None)
    for ax, col in zip(axes.flat, columns):
        ax.set_ylabel(axis_label(col, first))
    for ax in axes[1]:
        ax.set_xlabel(axis_label("roll_angle", unit="deg"))
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 4), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.45 / fig.get_size_inches()[1], 1, 1))  # the legend under the panels
    return fig


def dead_zone_figure(ax=None):
    """The dead-zone restoring function f(p~) of Eq. (7)."""
    ax = new_axes(ax, (5, 3.6))
    p = np.linspace(-3, 3, 601)
    ax.plot(p, dead_zone(p), "k", lw=1.2, label=r"$f(\tilde{p})$, Eq. (7)")
    ax.plot(p, p, "k:", lw=0.8, label=r"$f(\tilde{p}) = \tilde{p}$ (LTV)")
    ax.axvspan(-1, 1, color="0.9")
    ax.text(0, 1.8, "tooth\nseparation", ha="center", fontsize=8)
    ax.text(2.1, -1.5, "drive-side\ncontact", ha="center", fontsize=8)
    ax.text(-2.1, 1.0, "back-side\ncontact", ha="center", fontsize=8)
    ax.set_xlabel(r"$\tilde{p} = (\delta - e)/b$")
    ax.set_ylabel(r"$f(\tilde{p})$")
    ax.axhline(0, color="0.5", lw=0.5)
    ax.legend(fontsize=8, loc="lower right")
    return ax.figure


# -- steady-state details --------------------------------------------------------------------------


def _last_periods(time: pd.DataFrame, n: int) -> pd.DataFrame:
    """The last ``n`` excitation periods of a detail time-history table."""
    per_period = len(time) // max(int(time["poincare"].sum()), 1)
    return time.iloc[-n * per_period :]


def detail_class(time: pd.DataFrame) -> tuple[str, int]:
    """Class and Poincaré period n of a detail time history at one frequency: those the detail
    command recorded in its metadata (the sweep's attractor class where the detail agrees with
    its sweep), else by the classifier of the sweeps (:func:`gearpipe.classify.poincare_period`)
    with the solver options of its metadata."""
    from .classify import poincare_period, steady_state_class
    from .config import omega_text

    parameters = time.attrs.get("gearpipe", {}).get("parameters", {})
    omegas = time["omega"].unique() if "omega" in time else []
    recorded = parameters.get("classes", {}).get(omega_text(float(omegas[0])), {}) if len(omegas) == 1 else {}
    if recorded:
        return recorded["attractor"], int(recorded["period"])
    solver = parameters.get("solver", {})
    pc = time.loc[time["poincare"].astype(bool), ["p", "dp"]].to_numpy(dtype=float)
    n = poincare_period(pc, int(solver.get("max_period", 32)), float(solver.get("period_tol", 1e-5)))
    return steady_state_class(n), n


def _backlash_edges(ax, vertical: bool) -> None:
    for level in (1, -1):
        (ax.axvline if vertical else ax.axhline)(level, color="0.6", lw=0.6, ls=":")


def plot_steady_state_detail(
    time: pd.DataFrame,
    spectrum: pd.DataFrame,
    axes=None,
    periods_shown: int = 10,
    max_order: float = 4.0,
    period: int | None = None,
):
    """Time history, phase plane, Poincaré map and amplitude spectrum of one steady state and, when
    the table has them (exact-model cases), the DTE [µm] and the mesh force [N] against time.

    The Poincaré map shares the phase plane's limits, shows the orbit in grey and says its class
    and period n (``period``, or found by :func:`detail_class`); the spectrum is on a log scale.

    Returns
    -------
    list of Axes
    """
    physical = [c for c in ("dte_um", "mesh_force_n") if c in time]
    if axes is None:
        fig = plt.figure(figsize=(8, 6 + 2.6 * math.ceil(len(physical) / 2)), layout="constrained")
        axes = fig.subplots(2 + math.ceil(len(physical) / 2), 2).flat
    axes = list(axes)
    ax_t, ax_ph, ax_pc, ax_f = axes[:4]
    tail = _last_periods(time, periods_shown)
    t0 = tail["t"] - tail["t"].iloc[0]
    ax_t.plot(t0, tail["p"], "k", lw=0.8)
    ax_t.set_xlabel(axis_label("t", time))
    ax_t.set_ylabel(axis_label("p", time))
    for ax in (ax_ph, ax_pc):
        ax.plot(time["p"], time["dp"], color="k" if ax is ax_ph else "0.8", lw=0.4)
        ax.set_xlabel(axis_label("p", time))
        ax.set_ylabel(axis_label("dp", time))
        _backlash_edges(ax, vertical=True)
    _backlash_edges(ax_t, vertical=False)
    pc = time[time["poincare"].astype(bool)]
    ax_pc.plot(pc["p"], pc["dp"], "o", color="k", ms=4, mfc="tab:red", mew=0.6)
    ax_pc.set_xlim(ax_ph.get_xlim())
    ax_pc.set_ylim(ax_ph.get_ylim())
    ax_pc.ticklabel_format(useOffset=False)
    if period is None:
        cls, n = detail_class(time)
    else:
        from .classify import steady_state_class

        cls, n = steady_state_class(period), period
    ax_pc.text(
        0.03,
        0.95,
        f"{cls}, n = {n}" if n else cls,
        transform=ax_pc.transAxes,
        va="top",
        fontsize=8,
        bbox={"fc": "white", "ec": "0.7", "lw": 0.5},
    )
    s = spectrum[(spectrum["order"] > 0) & (spectrum["order"] <= max_order)]
    peak = float(s["amplitude"].max()) if len(s) else 1.0
    floor = peak * 1e-5
    s = s[s["amplitude"] > floor]
    ax_f.vlines(s["order"], floor, s["amplitude"], color="k", lw=0.8)
    ax_f.set_yscale("log")
    ax_f.set_ylim(floor, peak * 2)
    ax_f.set_xlim(0, max_order + 0.2)
    ax_f.set_xlabel(axis_label("order", spectrum))
    ax_f.set_ylabel(axis_label("amplitude", spectrum))
    omega_n = time.attrs.get("gearpipe", {}).get("parameters", {}).get("groups", {}).get("omega_n")
    for ax, column in zip(axes[4:], physical):
        t_ms = t0 / omega_n * 1e3 if omega_n else t0
        ax.plot(t_ms, tail[column], "k", lw=0.8)
        ax.set_xlabel("$t$ [ms]" if omega_n else axis_label("t", time))  # physical time t~/ωn
        ax.set_ylabel(axis_label(column, time))
    for ax in axes[4 + len(physical) :]:
        ax.set_visible(False)
    return axes


DETAIL_TITLES = ("time history", "phase plane", "Poincaré map", "spectrum", "dynamic transmission error", "mesh force")


def steady_state_detail_figure(time: pd.DataFrame, spectrum: pd.DataFrame, title: str = "", fig=None):
    """The four-panel steady-state figure of the source for one frequency (six panels with the
    physical DTE and mesh force of an exact-model case)."""
    rows = 2 + math.ceil(sum(c in time for c in ("dte_um", "mesh_force_n")) / 2)
    fig = fig or plt.figure(figsize=(8, 3 * rows))
    axes = plot_steady_state_detail(time, spectrum, fig.subplots(rows, 2).flat)
    for ax, t in zip(axes, DETAIL_TITLES):
        ax.set_title(t, fontsize=9)
    fig.suptitle(title)
    # Inches: title and panel titles above, tick labels and axis labels below and left of each.
    set_margins(fig, rows, 2, 0.8, 0.2, 0.75, 0.55, 0.9, 0.8)
    return fig


def time_histories_figure(sweep: pd.DataFrame, time: pd.DataFrame, title: str = "", periods_shown: int = 10, fig=None):
    """Frequency response of a case beside its time histories at the detail frequencies."""
    omegas = sorted(time["omega"].unique())
    fig = fig or plt.figure(figsize=(11, max(1.5 * len(omegas), 3.2) + 1.6))
    grid = fig.add_gridspec(len(omegas), 2, width_ratios=(1.1, 1))
    ax_fr = fig.add_subplot(grid[:, 0])
    plot_frequency_response(sweep, ax_fr, legend=False)
    physical_axis(ax_fr, sweep)
    up = sweep[sweep["direction"] == time["direction"].iloc[0]].set_index("omega")["rms"]
    for w in omegas:
        ax_fr.annotate(
            f"{w:g}",
            (w, min(up.get(w, np.nan), ax_fr.get_ylim()[1])),
            xytext=(0, 14),
            textcoords="offset points",
            ha="center",
            fontsize=7,
            arrowprops={"arrowstyle": "-", "lw": 0.5},
        )
    style_legends(ax_fr, *frequency_response_handles([sweep], off_scale=has_off_scale(ax_fr)), where="below")
    ax_fr.set_title(title, fontsize=10)
    for i, w in enumerate(omegas):
        ax = fig.add_subplot(grid[i, 1])
        d = _last_periods(time[time["omega"] == w], periods_shown)
        ax.plot(d["t"] - d["t"].iloc[0], d["p"], "k", lw=0.8)
        _backlash_edges(ax, vertical=False)
        ax.set_ylabel(axis_label("p", time) + rf", $\tilde{{\omega}}$ = {w:g}", fontsize=8)
        if i == len(omegas) - 1:
            ax.set_xlabel(axis_label("t", time))
    fig.tight_layout()  # makes room for the legends below the left panel too
    return fig


# -- stability ----------------------------------------------------------------------------------------

BIFURCATION_MARKERS = {
    "fold": ("^", "tab:red"),
    "period-doubling": ("D", "tab:green"),
    "neimark-sacker": ("s", "tab:purple"),
}
_BRANCH_COLORS = {1: "tab:blue", 2: "tab:orange", 4: "tab:green", 8: "tab:purple"}


def branch_color(period: int):
    """Colour of a continued period-``period`` branch."""
    return _BRANCH_COLORS.get(int(period), "tab:brown")


def plot_branches(branches: pd.DataFrame, ax=None, column: str = "rms", top: float | None = None) -> object:
    """Continued branches: stable parts solid, unstable dashed; bifurcation points marked.

    ``top`` (default: the axes' current top) is where a branch leaving the panel is marked
    off scale with its peak value. Returns the Axes.
    """
    ax = new_axes(ax)
    top = ax.get_ylim()[1] if top is None else top
    for _, b in branches.groupby("branch"):
        color = branch_color(b["period"].iloc[0])
        stable = b["stable"].to_numpy()
        for flag, ls in ((True, "-"), (False, "--")):
            y = np.where(stable == flag, b[column], np.nan)
            # extend each piece by one point so stable and unstable parts meet
            y = np.where(np.isnan(y) & np.roll(stable == flag, 1), b[column], y)
            ax.plot(b["omega"], y, ls, color=color, lw=1.1)
        mark_off_scale(ax, b["omega"], b[column], top, color=color)
    for kind, (marker, color) in BIFURCATION_MARKERS.items():
        sel = branches[(branches["bifurcation"] == kind) & (branches[column] <= top)]
        if len(sel):
            ax.plot(sel["omega"], sel[column], marker, color=color, ms=6, mfc="none")
    ax.set_ylim(ax.get_ylim()[0], top)
    return ax


def stability_figure(
    sweep: pd.DataFrame, poincare: pd.DataFrame, branches: pd.DataFrame, title: str | None = None, fig=None
):
    """Frequency response with the continued branches over the sweep markers; bifurcation
    diagram (Poincaré points of p~ against ω~); largest Floquet multiplier against ω~.

    The y-axes show the bounded swept states; branches and states beyond are marked off scale.
    """
    if title is None:
        m = sweep.attrs.get("gearpipe", {}).get("parameters", {})
        title = f"{m.get('study', '')}: {case_label(m.get('varied', {}), sweep)}"
    fig = fig or plt.figure(figsize=(12, 11))
    ax_fr, ax_bd, ax_fl = fig.subplots(3, 1, sharex=True)
    nltv = sweep[sweep["direction"] != "ltv"]
    plot_frequency_response(nltv, ax_fr, every=1, legend=False)
    plot_branches(branches, ax_fr, top=ax_fr.get_ylim()[1])
    handles = frequency_response_handles([nltv], branches=branches, off_scale=has_off_scale(ax_fr))
    style_legends(ax_fr, *handles, marker_title=MARKER_TITLE)
    physical_axis(ax_fr, sweep)
    ax_fr.set_title(title)
    for direction, style in (
        ("down", {"marker": "o", "color": "tab:red", "ms": 2.5, "mfc": "none", "mew": 0.5}),
        ("up", {"marker": ".", "color": "k", "ms": 1.5}),
    ):
        d = poincare[poincare["direction"] == direction]
        ax_bd.plot(d["omega"], d["p"], ls="none", **style)
    ax_bd.set_ylim(*bounded_range(poincare["p"]))
    ax_bd.set_ylabel(axis_label("p", poincare) + "\nat mesh phase 0 (Poincaré points)")
    style_legends(
        ax_bd,
        {},
        {
            f"{LABELS[k]} sweep": _marker(m, f, c, ms=4)
            for k, m, f, c in (("up", ".", True, "k"), ("down", "o", False, "tab:red"))
        },
    )
    for _, b in branches.groupby("branch"):
        ax_fl.plot(b["omega"], b["floquet_max"], "-", lw=0.9, color=branch_color(b["period"].iloc[0]))
    for direction, marker in (("up", "*"), ("down", "s")):
        d = sweep[sweep["direction"] == direction]
        ax_fl.plot(d["omega"], d["floquet_max"], marker, color="k", ms=3, mfc="none")
    ax_fl.axhline(1, color="0.5", lw=0.8, ls=":")
    top = min(3.0, float(np.nanmax(branches["floquet_max"])) * 1.05 + 0.05) if len(branches) else 3.0
    ax_fl.set_ylim(0, top)
    for _, b in branches.groupby("branch"):
        mark_off_scale(ax_fl, b["omega"], b["floquet_max"], top, color=branch_color(b["period"].iloc[0]))
    ax_fl.set_ylabel(axis_label("floquet_max", sweep))
    ax_fl.set_xlabel(axis_label("omega", sweep))
    ax_fr.set_xlabel("")  # the x-axis is shared: labelled once, at the bottom
    lines = {f"period-{n} branch": _line("-", branch_color(n)) for n in sorted(branches["period"].unique())}
    style_legends(ax_fl, lines, {f"swept ({k})": _marker(m, False) for k, m in (("up", "*"), ("down", "s"))})
    fig.tight_layout()
    return fig


def save_figure(fig, path: str | Path, dpi: int = 130) -> Path:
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
SYMBOLS.update(
    {
        "amplitude_um": "amplitude of $p$",
        "force_amplitude": r"amplitude of $\tilde{F}$",
        "force_amplitude_n": "amplitude of the mesh force",
        "dynamic_factor": "dynamic factor",
    }
)


def _speed_axis(ax, df: pd.DataFrame, x: str) -> None:
    """Label the speed axis; over pinion speed, a second axis in mesh frequency."""
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.set_xlabel(axis_label(x, df))
    if x == "pinion_speed_rpm":
        physical_axis(ax, df, "mesh_frequency_hz", x=x)


def _speed(df: pd.DataFrame) -> str:
    """Column of the speed axis: pinion speed in exact-model tables, else ω~."""
    return "pinion_speed_rpm" if "pinion_speed_rpm" in df else "omega"


def _order_quantity(orders: pd.DataFrame, quantity: str) -> str:
    """Column of the plotted amplitude: of p or (``force``) of the mesh force, in physical units
    where the table has them."""
    if quantity == "force":
        return "force_amplitude_n" if "force_amplitude_n" in orders else "force_amplitude"
    return "amplitude_um" if "amplitude_um" in orders else "amplitude"


def _half_step(x: np.ndarray) -> float:
    """Half the spacing of a sorted frequency or speed grid (0.5 for a single point)."""
    return 0.5 * float(np.min(np.diff(x))) if len(x) > 1 else 0.5


def _runs(x: np.ndarray, mask: np.ndarray):
    """(start, stop) of each run of consecutive True in ``mask`` over the sorted grid ``x``,
    extended by half a grid step on each side (the frequencies the run stands for)."""
    half = _half_step(x)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    return [(x[a] - half, x[b - 1] + half) for a, b in zip(edges[::2], edges[1::2])]


def plot_order_tracking(orders: pd.DataFrame, ax=None, shown=(1, 2, 3), directions=("up", "down"), quantity: str = "p"):
    """Amplitude of the mesh orders ``shown`` against pinion speed (ω~ for dimensionless cases),
    one colour per order, solid on the increasing and dashed on the decreasing sweep.

    ``orders``: one case's order table; ``quantity``: ``p`` (DTE relative to the kinematic
    error) or ``force`` (dynamic mesh force). Returns the Axes.
    """
    ax = new_axes(ax)
    x, y = _speed(orders), _order_quantity(orders, quantity)
    for k, color in zip(shown, ORDER_COLORS * 4):
        for direction in directions:
            d = orders[(orders["direction"] == direction) & np.isclose(orders["order"], k)].sort_values(x)
            if len(d):
                ax.plot(
                    d[x], d[y], LINESTYLES[direction], color=color, lw=1.0, label=f"order {k:g} ({LABELS[direction]})"
                )
    if ax.has_data():
        ax.set_yscale("log")
        # Decade ticks only: the amplitudes span many decades, and the 8 minor ticks of each
        # cost a third of the figure's drawing time.
        ax.yaxis.set_minor_locator(NullLocator())
    ax.set_ylabel(axis_label(y, orders))
    _speed_axis(ax, orders, x)
    return ax


def _mark_impacts(ax, sweep: pd.DataFrame, x: str) -> None:
    """Impact regions of a sweep as coloured bars along the top of the panel."""
    d = sweep.sort_values(x)
    for cls, color in IMPACT_COLORS.items():
        for i, (a, b) in enumerate(_runs(d[x].to_numpy(), (d["impact"] == cls).to_numpy())):
            ax.axvspan(a, b, ymin=0.94, ymax=1.0, color=color, lw=0, label=None if i else f"{IMPACT_NAMES[cls]}s")


def order_map_grid(orders: pd.DataFrame, direction: str = "up", quantity: str = "p", resolution: int | None = None):
    """The colour map of :func:`plot_order_map` as arrays: cell edges in speed and in order,
    and the amplitude [dB re 1 µm, or re 1 b] of the strongest line in each cell (NaN: none).

    Orders are binned at 1/``resolution`` (default: the largest period of the sweep's periodic
    states, at most 8, at least 2); a state without a period contributes its record's spectrum.
    """
    d = orders[orders["direction"] == direction]
    x, y = _speed(d), _order_quantity(d, quantity)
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


def plot_order_map(
    orders: pd.DataFrame,
    sweep: pd.DataFrame,
    ax=None,
    direction: str = "up",
    quantity: str = "p",
    range_db: float = 60.0,
    resolution: int | None = None,
):
    """Waterfall as a colour map: speed × mesh order × amplitude in dB (re 1 µm for exact-model
    cases, re 1 b otherwise) of one sweep direction, the impact regions of ``sweep`` (that
    case's sweep table) marked along the top. Cells ``range_db`` below the strongest line are
    left blank. Returns the Axes; the QuadMesh is ``ax.collections[0]``.
    """
    ax = new_axes(ax)
    x_edges, y_edges, level = order_map_grid(orders, direction, quantity, resolution)
    top = np.nanmax(level) if np.isfinite(level).any() else 0.0
    # A line far below the strongest (the vanishing sub-orders of a period-2 state that is all
    # but period one) is left blank, as an absent one, rather than drawn in the lowest colour.
    faint = np.isnan(level) | (level < top - range_db)
    mesh = ax.pcolormesh(
        x_edges,
        y_edges,
        np.ma.masked_where(faint, level),
        cmap="viridis",
        vmin=top - range_db,
        vmax=top,
        shading="flat",
    )
    unit = "µm" if "amplitude_um" in orders else "b"
    if quantity == "force":
        unit = "N" if "force_amplitude_n" in orders else "k_mm b"
    ax.figure.colorbar(mesh, ax=ax, label=f"dB re 1 {unit}", pad=0.02)
    x = _speed(orders)
    ax.set_ylim(y_edges[0], y_edges[-1] + 0.08 * (y_edges[-1] - y_edges[0]))  # room for the impact bars
    _mark_impacts(ax, sweep[sweep["direction"] == direction], x)
    ax.set_ylabel("mesh order")
    _speed_axis(ax, orders, x)
    return ax


def plot_dynamic_factor(sweep: pd.DataFrame, ax=None, directions=("up", "down", "ltv"), shade: str = "up"):
    """Dynamic factor (largest over static mesh force) against pinion speed (ω~ for
    dimensionless cases); where the ``shade`` sweep's teeth separate, and where they reach the
    back side, shaded. Returns the Axes."""
    ax = new_axes(ax)
    x = _speed(sweep)
    s = sweep[sweep["direction"] == shade].sort_values(x)
    for column, color, label in (
        ("separation_fraction", "tab:blue", "teeth separate"),
        ("back_contact_fraction", "tab:red", "back-side contact"),
    ):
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
    ax.set_ylabel("dynamic factor")
    _speed_axis(ax, sweep, x)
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
        ax.set_title(case_label(values, d, study_map), fontsize=9)
    for ax in list(axes.flat)[len(cases) :]:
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
    fig.subplots_adjust(
        left=0.8 / width,
        right=1 - 0.25 / width,
        top=1 - top / height,
        bottom=(0.65 + 0.22 * rows) / height,
        wspace=0.4,
        hspace=0.75 + top - 0.5,
    )
    return fig


def order_tracking_figure(
    study_map: pd.DataFrame, orders: pd.DataFrame, varied: list[str], title: str = "", quantity: str = "p"
) -> plt.Figure:
    """Order tracking of every case of a study (:func:`plot_order_tracking`); ``orders`` is
    the study's order tables with a ``case`` column."""
    return _study_panels(
        study_map,
        varied,
        title,
        lambda ax, name, d: plot_order_tracking(orders[orders["case"] == name], ax, quantity=quantity),
    )


def order_map_figure(
    study_map: pd.DataFrame, orders: pd.DataFrame, varied: list[str], title: str = "", direction: str = "up"
) -> plt.Figure:
    """Order colour map of every case of a study (:func:`plot_order_map`), ``direction`` sweep."""
    return _study_panels(
        study_map,
        varied,
        title,
        lambda ax, name, d: plot_order_map(orders[orders["case"] == name], d, ax, direction=direction),
        size=(5.2, 3.2),
    )


def dynamic_factor_figure(study_map: pd.DataFrame, varied: list[str], title: str = "") -> plt.Figure:
    """Dynamic factor of every case of a study (:func:`plot_dynamic_factor`)."""
    return _study_panels(study_map, varied, title, lambda ax, name, d: plot_dynamic_factor(d, ax))
