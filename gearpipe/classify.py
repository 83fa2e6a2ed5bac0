"""Classification of steady states: tooth impacts and Poincaré periodicity (docs/model.md §5)."""

from __future__ import annotations

import numpy as np

IMPACT_CLASSES = ("none", "single", "double")
STEADY_STATE_CLASSES = ("period-one", "period-n", "quasi-periodic-or-chaotic", "unbounded", "transient")


def impact_class(p_min: float) -> str:
    """Tooth impact class from the minimum of p~ over the steady state.

    ``none``: p~ ≥ 1 throughout (teeth stay in drive-side contact); ``single``: p~ drops below 1
    but stays above −1 (separation, no back-side contact); ``double``: p~ reaches −1 (back-side
    impacts).
    """
    if p_min >= 1.0:
        return "none"
    if p_min > -1.0:
        return "single"
    return "double"


def poincare_period(section: np.ndarray, max_period: int, tol: float) -> int:
    """Smallest n ≤ ``max_period`` with x[k+n] = x[k] on the Poincaré section, or 0.

    Parameters
    ----------
    section : (n_points, 2) array
        Successive Poincaré points (p~, p~'), one per excitation period.
    max_period : int
        Largest period looked for; needs at least 2·max_period points so that every point of
        a period-n orbit is seen to repeat.
    tol : float
        Points match when their distance is below ``tol * (1 + spread)``, with spread the
        largest extent of the section in p~ or p~'.

    Returns
    -------
    int
        The period n, or 0 when no period up to ``max_period`` fits (quasi-periodic or chaotic).
    """
    x = np.asarray(section, dtype=float)
    if len(x) < 2:
        return 0
    spread = float(np.max(np.ptp(x, axis=0)))
    threshold = tol * (1.0 + spread)
    for n in range(1, min(max_period, len(x) // 2) + 1):
        if np.max(np.hypot(*(x[n:] - x[:-n]).T)) <= threshold:
            return n
    return 0


def steady_state_class(period: int, unbounded: bool = False, transient: bool = False) -> str:
    """``period-one``, ``period-n`` or ``quasi-periodic-or-chaotic`` from a Poincaré period,
    ``unbounded`` where the response diverged, ``transient`` where the sweep found the record
    still leaving an unstable periodic orbit (not a steady state, whatever its section shows)."""
    if unbounded:
        return "unbounded"
    if transient:
        return "transient"
    if period == 1:
        return "period-one"
    if period > 1:
        return "period-n"
    return "quasi-periodic-or-chaotic"


#: ``transient`` (set by the sweep): a record still leaving an unstable periodic orbit.
ATTRACTOR_CLASSES = (
    "period-one",
    "period-n",
    "quasi-periodic",
    "chaotic",
    "quasi-periodic-or-chaotic",
    "unbounded",
    "transient",
)


#: Exponents within this of zero [per unit t~] count as zero: a contraction at that rate takes
#: 10⁵ t~, thousands of excitation periods, to show (RK4's own damping of an undamped
#: oscillation is about 1e-11).
ZERO_EXPONENT = 1e-5


def exponent_class(lyapunov: float, error: float, tol: float = 0.01) -> str:
    """What the largest Lyapunov exponent of a state without a period says, with its error
    bar (twice its standard ``error``): ``chaotic`` (above ``tol`` beyond the error bar),
    ``zero`` (the error bar, or ``ZERO_EXPONENT``, includes zero: a torus), ``contracting``
    (negative beyond both: the state is periodic by definition) or ``unresolved`` (positive
    beyond the error bar but not beyond ``tol``, or no estimate)."""
    if not (np.isfinite(lyapunov) and np.isfinite(error)):
        return "unresolved"
    margin = 2.0 * error
    if lyapunov - margin > tol:
        return "chaotic"
    if abs(lyapunov) <= max(margin, ZERO_EXPONENT):
        return "zero"
    if lyapunov + margin < -ZERO_EXPONENT:
        return "contracting"
    return "unresolved"


def attractor_class(
    period: int, lyapunov: float, unbounded: bool = False, tol: float = 0.01, error: float = 0.0
) -> str:
    """Steady-state class with quasi-periodic and chaotic told apart by the largest Lyapunov
    exponent and its error bar (:func:`exponent_class`).

    A state without a period (the sweep found no orbit of period up to ``max_period`` that
    attracts it) is ``chaotic`` when the exponent exceeds ``tol`` (per unit t~) beyond its
    error bar, ``quasi-periodic`` when the error bar includes zero (a torus has a zero
    exponent), and ``quasi-periodic-or-chaotic`` when the estimate cannot tell (or there is
    none). One negative beyond its error bar contracts, so it is periodic by definition, of a
    period above ``max_period`` or not reached: ``period-n`` with period 0.
    """
    if unbounded:
        return "unbounded"
    if period >= 1:
        return steady_state_class(period)
    return {"chaotic": "chaotic", "zero": "quasi-periodic", "contracting": "period-n"}.get(
        exponent_class(lyapunov, error, tol), "quasi-periodic-or-chaotic"
    )


def study_map(sweeps, sources, title: str | None = None):
    """The map table of a study from the sweep tables of its cases (as :func:`gearpipe.tables.read_table`
    returns them; ``sources`` name them in errors): their rows with the ``study`` and ``case``
    columns in front and each row's ``steady_state`` class, and the map's metadata (study,
    varied keys, ``title``, default the study's name, and the cases in order)."""
    import pandas as pd

    from .errors import GearpipeError
    from .status import Status

    frames, meta, cases = [], None, {}
    for df, path in zip(sweeps, sources):
        m = df.attrs["gearpipe"]["parameters"]
        if meta is not None and m["study"] != meta["study"]:
            raise GearpipeError(f"{path}: belongs to study {m['study']}, not {meta['study']}")
        if m["case"] in cases:
            raise GearpipeError(f"{path}: a sweep table of case {m['case']} again (also {cases[m['case']]})")
        cases[m["case"]] = path
        meta = meta or {"study": m["study"], "varied": list(m["varied"])}
        df = df.copy()
        df.insert(0, "case", m["case"])
        df.insert(0, "study", m["study"])
        frames.append(df)
    if not frames:
        raise GearpipeError("no sweep tables given")
    table = pd.concat(frames, ignore_index=True)
    table.attrs = {}  # not the metadata of a sweep table (concat keeps that of one input)
    table["steady_state"] = [
        steady_state_class(n, s == Status.UNBOUNDED.value, a == "transient")
        for n, s, a in zip(table["period"], table["status"], table["attractor"])
    ]
    meta["title"] = title or meta["study"]
    meta["cases"] = list(dict.fromkeys(table["case"]))
    return table, meta
