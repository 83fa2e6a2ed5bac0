"""The engineer's contact-pattern plot (load over the flank) and the loaded TE per load.

Library-safe as :mod:`gearpipe.figures`: no backend is chosen here; functions draw into a passed
``fig`` (or a new pyplot figure) and return it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ..errors import GearpipeError
from ..figures import save_figure  # noqa: F401 - re-exported for callers
from .load_distribution import LoadedContact


def contact_pattern(result: LoadedContact) -> pd.DataFrame:
    """Line load of every loaded cell at its place on the flank.

    Returns
    -------
    DataFrame
        ``roll_angle``, ``pair``, ``s`` (roll length from T1 along the path of contact: the
        pinion's profile from root to tip) [m], ``y`` (face position) [m] and ``line_load``
        (cell load over its contact-line length) [N/m], for the cells with load.
    """
    c = result.cells
    loaded = c[c["f"] > 0]
    return pd.DataFrame(
        {
            "roll_angle": loaded["roll_angle"].to_numpy(),
            "pair": loaded["pair"].to_numpy(),
            "s": loaded["s"].to_numpy(),
            "y": loaded["y"].to_numpy(),
            "line_load": (loaded["f"] / loaded["length"]).to_numpy(),
        }
    )


def contact_pattern_figure(results: Mapping[str, LoadedContact], title: str = "", fig=None) -> plt.Figure:
    """One contact-pattern panel per load case (line load over face × profile, all roll angles
    of the mesh cycle superposed) and a panel of the loaded and unloaded TE against roll angle;
    drawn into ``fig`` (a new figure if None), which is returned."""
    n = len(results)
    fig = fig or plt.figure(figsize=(3.2 * (n + 1), 3.6), layout="constrained")
    axes = fig.subplots(1, n + 1)
    vmax = max(contact_pattern(r)["line_load"].max() for r in results.values()) / 1e3
    for ax, (label, result) in zip(axes[:-1], results.items()):
        p = contact_pattern(result)
        geom = result.geometry
        s_a, s_e = geom.path_of_contact
        sc = ax.scatter(
            p["y"] * 1e3, (p["s"] - s_a) * 1e3, c=p["line_load"] / 1e3, s=6, cmap="viridis", vmin=0, vmax=vmax
        )
        ax.set_xlim(0, geom.face_width * 1e3)
        ax.set_ylim(0, (s_e - s_a) * 1e3)
        ax.set_xlabel("face position [mm]")
        ax.set_title(label, fontsize=9)
    axes[0].set_ylabel("path of contact from its start [mm]")
    fig.colorbar(sc, ax=axes[:-1], label="line load [N/mm]", shrink=0.8)
    ax = axes[-1]
    for label, result in results.items():
        per = result.per_roll_angle
        ax.plot(np.arange(len(per)) / len(per), per["e_loaded"] * 1e6, label=label)
    first = next(iter(results.values())).per_roll_angle
    ax.plot(np.arange(len(first)) / len(first), first["e_unloaded"] * 1e6, "k--", label="unloaded")
    ax.set_xlabel("mesh cycle")
    ax.set_ylabel("TE along the line of action [µm]")
    ax.legend(fontsize=7)
    if title:
        fig.suptitle(title)
    return fig


def contact_pattern_of_tables(pair, tables: Sequence[pd.DataFrame], names: Sequence[str] = (), fig=None) -> plt.Figure:
    """:func:`contact_pattern_figure` of contact tables that gearpipe's TCA wrote for ``pair``.

    The tables of an involute or virtual-cylindrical pair carry the cell loads but not their
    place on the flank, so each load case (its torque and flank from the table) is analysed
    again with ``pair`` and its loads checked against the table's; a face-milled pair's tables
    carry their places (:func:`flank_contact_pattern_of_tables`).

    Parameters
    ----------
    pair : gearpipe.tca.pairs.TcaGearPair
    tables : sequence of DataFrame
        Contact tables as :func:`gearpipe.tca.contact.read_contact_table` returns them.
    names : sequence of str, optional
        Their file names, for error messages.

    Raises
    ------
    GearpipeError
        If a table's loads are not those of ``pair`` at its torque (another pair, resolution or
        version).
    """
    if pair.type == "face_milled":
        return flank_contact_pattern_of_tables(pair, tables, names, fig)
    results = {}
    for i, table in enumerate(tables):
        name = names[i] if i < len(names) else f"table {i + 1}"
        torque = float(table["pinion_torque"].iloc[0])
        flank = str(table["flank"].iloc[0]) if "flank" in table else "drive"
        result = pair.run(torque, flank)
        again = result.to_pandas().sort_values(["roll_angle", "cell"], kind="stable")
        f, f_table = again["f"].to_numpy(), table["f"].to_numpy(dtype=float)
        if len(f) != len(f_table) or not np.allclose(f, f_table, rtol=1e-9, atol=1e-9 * f.max()):
            raise GearpipeError(
                f"{name}: its loads are not those of gear pair {pair.name} at {torque:g} N m "
                "(another gear pair or resolution?)"
            )
        results[f"{torque:g} N m ({flank})"] = result
    return contact_pattern_figure(results, pair.name.rpartition(".")[2], fig)


# ---- face-milled pairs: the flanks' axial sections --------------------------------------------
#: Columns of the contact-pattern figure of a face-milled pair: (member, flank).
FLANK_PANELS = (("pinion", "drive"), ("gear", "drive"), ("pinion", "coast"), ("gear", "coast"))


def section_outline(frame, member: int):
    """The active flank of a member in its axial section: ℓ [m] from toe to heel and the
    lowest and highest h there (:func:`~gearpipe.tca.flanks.section_limits`)."""
    from .flanks import face_limits, section_limits

    toe, heel = face_limits(frame, member)
    ell = np.linspace(toe, heel, 41)
    bottom, top = section_limits(frame, member, ell)
    return ell, bottom, top


def _draw_outline(ax, frame, member: int) -> None:
    ell, bottom, top = section_outline(frame, member)
    x = np.concatenate([ell, ell[::-1], ell[:1]]) * 1e3
    y = np.concatenate([bottom, top[::-1], bottom[:1]]) * 1e3
    ax.plot(x, y, color="0.4", lw=0.8)
    ax.axhline(0.0, color="0.7", lw=0.5, ls=":")  # the pitch line
    ax.set_xlabel("toe → heel [mm]")


def loaded_path(table: pd.DataFrame, member: str) -> pd.DataFrame:
    """The loaded path of contact: per roll angle, the load-weighted centre of the loaded cells
    on ``member``'s axial section (``ell``, ``h`` [m], ``load`` [N]; with several tooth pairs in
    contact, a point between their contacts)."""
    loaded = table[table["f"] > 0]
    w = loaded["f"]
    g = pd.DataFrame(
        {"roll_angle": loaded["roll_angle"], "wl": w * loaded[f"{member}_ell"], "wh": w * loaded[f"{member}_h"], "w": w}
    ).groupby("roll_angle")
    s = g.sum()
    return pd.DataFrame({"roll_angle": s.index, "ell": s["wl"] / s["w"], "h": s["wh"] / s["w"], "load": s["w"]})


def flank_contact_pattern_figure(frame, tables: Mapping[str, Mapping[str, pd.DataFrame]], title: str = "", fig=None):
    """The contact pattern of a face-milled pair on its projected flanks: per load case (rows)
    the line load of every loaded cell of the mesh cycle on the axial sections of pinion and
    gear, drive and coast flank (columns; toe to heel × root to top, with the pitch line and the
    load-weighted centre of the contact per roll angle), and the loaded and unloaded TE over
    the mesh cycle (last column). ``tables`` maps a load label to ``{flank: contact table}``
    (tables with the flank columns, :data:`~gearpipe.tca.contact.FLANK_COLUMNS`)."""
    rows = list(tables)
    fig = fig or plt.figure(figsize=(2.9 * (len(FLANK_PANELS) + 1), 2.4 * len(rows) + 0.8), layout="constrained")
    axes = np.atleast_2d(fig.subplots(len(rows), len(FLANK_PANELS) + 1, squeeze=False))
    vmax = max(float((t["f"] / t["length"]).max()) for flanks in tables.values() for t in flanks.values())
    sc = None
    for r, label in enumerate(rows):
        for c, (member, flank) in enumerate(FLANK_PANELS):
            ax = axes[r, c]
            _draw_outline(ax, frame, 0 if member == "pinion" else 1)
            t = tables[label].get(flank)
            if t is None:
                ax.set_title(f"{member} {flank}: no table", fontsize=8)
                continue
            loaded = t[t["f"] > 0]
            q = loaded["f"] / loaded["length"]
            sc = ax.scatter(
                loaded[f"{member}_ell"] * 1e3, loaded[f"{member}_h"] * 1e3, c=q / 1e3, s=4, cmap="viridis",
                vmin=0, vmax=vmax / 1e3,
            )  # fmt: skip
            path = loaded_path(t, member)
            ax.plot(path["ell"] * 1e3, path["h"] * 1e3, "r.", ms=2)
            ax.set_title(f"{label}: {member}, {flank} flank", fontsize=8)
            if c == 0:
                ax.set_ylabel("root → top (pitch line 0) [mm]")
        ax = axes[r, -1]
        for flank, style in (("drive", "-"), ("coast", "--")):
            t = tables[label].get(flank)
            if t is None:
                continue
            per = t.groupby("roll_angle", sort=True)[["e_loaded", "e_unloaded"]].first()
            x = np.arange(len(per)) / len(per)
            ax.plot(x, per["e_loaded"] * 1e6, "C0" + style, label=f"{flank}, loaded")
            ax.plot(x, per["e_unloaded"] * 1e6, "k" + style, lw=0.8, label=f"{flank}, unloaded")
        ax.set_xlabel("mesh cycle")
        ax.set_ylabel("TE along the LOA [µm]")
        ax.legend(fontsize=6)
    if sc is not None:
        fig.colorbar(sc, ax=axes[:, :-1], label="line load [N/mm]", shrink=0.6)
    if title:
        fig.suptitle(title)
    return fig


def flank_design_figure(frame, sides: Mapping[str, tuple[pd.DataFrame, pd.DataFrame]], title: str = "", fig=None):
    """The design of a face-milled pair's flanks: per side (rows) the pinion's ease-off over its
    axial section (contours in µm, with the unloaded path of contact) and the unloaded TE over
    the mesh cycle. ``sides`` maps ``drive``/``coast`` to (ease-off table, unloaded TE per roll
    angle: ``e_unloaded``, ``pinion_ell``, ``pinion_h``)."""
    names = list(sides)
    fig = fig or plt.figure(figsize=(9.0, 3.2 * len(names) + 0.6), layout="constrained")
    axes = np.atleast_2d(fig.subplots(len(names), 2, squeeze=False, width_ratios=[1.6, 1]))
    for r, side in enumerate(names):
        ease, per = sides[side]
        ax = axes[r, 0]
        _draw_outline(ax, frame, 0)
        values = ease["ease_off"].to_numpy() * 1e6
        if np.ptp(values) > 1e-9:
            cs = ax.tricontourf(ease["ell"] * 1e3, ease["h"] * 1e3, values, levels=12, cmap="magma_r")
            fig.colorbar(cs, ax=ax, label="ease-off [µm]")
        else:
            ax.text(0.5, 0.5, "no ease-off (conjugate)", transform=ax.transAxes, ha="center", fontsize=8)
        ax.plot(
            per["pinion_ell"] * 1e3, per["pinion_h"] * 1e3, "c.", ms=3, label="path of contact"
        )  # points: it jumps at a change of pair
        ax.set_ylabel("root → top (pitch line 0) [mm]")
        ax.set_title(f"pinion, {side} flank ({'concave' if side == 'drive' else 'convex'})", fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
        ax = axes[r, 1]
        x = np.arange(len(per)) / len(per)
        ax.plot(x, per["e_unloaded"] * 1e6, "k.-", ms=3)
        ax.set_xlabel("mesh cycle")
        ax.set_ylabel("unloaded TE along the LOA [µm]")
        ax.set_title(f"{side}: unloaded transmission error", fontsize=9)
    if title:
        fig.suptitle(title)
    return fig


def flank_contact_pattern_of_tables(pair, tables: Sequence[pd.DataFrame], names: Sequence[str] = (), fig=None):
    """:func:`flank_contact_pattern_figure` of a face-milled pair's contact tables (drive and
    coast of each torque), from the places they carry; a table without them is refused."""
    from .contact import FLANK_COLUMNS
    from .pairs import check_table_of

    grouped: dict[str, dict[str, pd.DataFrame]] = {}
    for i, table in enumerate(tables):
        name = names[i] if i < len(names) else f"table {i + 1}"
        missing = [c for c in FLANK_COLUMNS if c not in table]
        if missing:
            raise GearpipeError(
                f"{name}: no column {missing[0]}: not a table of a face_milled pair's flanks (gearpipe tca writes them)"
            )
        check_table_of(pair, name, table.attrs.get("gearpipe", {}))
        torque = float(table["pinion_torque"].iloc[0])
        flank = str(table["flank"].iloc[0]) if "flank" in table else "drive"
        if flank in grouped.setdefault(f"{torque:g} N m", {}):
            raise GearpipeError(f"{name}: a second table of the {flank} flank at {torque:g} N m")
        grouped[f"{torque:g} N m"][flank] = table
    frame = pair.geometry_model().frame
    return flank_contact_pattern_figure(frame, grouped, pair.name.rpartition(".")[2], fig)


def _panel_row(tables: Mapping, empty: str, size: tuple[float, float], fig=None):
    """A figure (``fig`` or a new one, ``size`` inches per panel) with one row of panels, one per
    table; raise ``empty`` for no tables."""
    if not tables:
        raise GearpipeError(empty)
    fig = fig or plt.figure(figsize=(size[0] * len(tables), size[1]))
    return fig, fig.subplots(1, len(tables), squeeze=False)[0]


def compliance_comparison_figure(tables: Mapping[str, pd.DataFrame], fig=None) -> plt.Figure:
    """The analytical tooth compliance against the finite-element tooth along the profile, one
    panel per tooth form (``tables`` of :func:`~gearpipe.tca.fe.compliance_comparison` by
    name): the tooth on its body (FE, analytical), its beam part (FE on a rigid base, beam terms)
    and the body's part (FE body − rigid, the ring), in 1e-12 m²/N against the radius in mm."""
    fig, axes = _panel_row(tables, "tables: expected at least one compliance comparison", (4.2, 3.8), fig)
    for ax, (name, t) in zip(axes, tables.items()):
        r = t["radius"] * 1e3
        for fe_col, an_col, label, colour in (
            (t["fe_body"], t["analytical"], "tooth on its body", "black"),
            (t["fe_rigid"], t["beam"], "beam (rigid base)", "tab:blue"),
            (t["fe_body"] - t["fe_rigid"], t["ring"], "body", "tab:orange"),
        ):
            ax.plot(r, fe_col * 1e12, color=colour, lw=1.8, label=f"{label}: FE")
            ax.plot(r, an_col * 1e12, color=colour, lw=1.2, ls="--", label=f"{label}: analytical")
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("load radius [mm]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("compliance per unit face width [1e-12 m²/N]")
    axes[0].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig


def flank_comparison_figure(comparisons: Mapping[str, pd.DataFrame], fig=None) -> plt.Figure:
    """The 3-D tooth between real flanks against the slice model, one panel per tooth
    (``comparisons`` of :meth:`~gearpipe.tca.fe_flank.FlankComparison.to_pandas` by name): the
    force [N] each patch of the contact line takes for a uniform approach of 1 µm, against its
    cell's place along the face ℓ [mm]."""
    fig, axes = _panel_row(comparisons, "comparisons: expected at least one flank comparison", (3.6, 3.6), fig)
    for ax, (name, t) in zip(axes, comparisons.items()):
        ell = t["ell"] * 1e3
        for column, label, style in (
            ("fe", "3-D FE tooth", dict(color="black", lw=1.8, marker="o", ms=3)),
            ("coupled", "slices, coupled", dict(color="tab:blue", lw=1.2, ls="--", marker="s", ms=3)),
            ("independent", "slices, independent", dict(color="tab:orange", lw=1.0, ls=":", marker="^", ms=3)),
        ):
            ax.plot(ell, t[column] * 1e-6, label=label, **style)
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("cell's place along the face ℓ [mm]")
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("force for a uniform 1 µm approach [N]")
    axes[0].legend(fontsize=7, loc="lower center")
    fig.tight_layout()
    return fig
