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

    The tables carry the cell loads but not their place on the flank, so each load case
    (its torque and flank from the table) is analysed again with ``pair`` and its loads checked
    against the table's.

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
