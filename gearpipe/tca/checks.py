"""Checks of the numeric fields of the TCA's dataclasses, derived from their annotations.

Every parameter object of the contact analysis (gear data, modifications, misalignment,
materials, solver settings, load case) calls :func:`check_fields` first in its
``__post_init__``: a field annotated ``int`` must hold a whole number, one annotated ``float``
a finite real number (``float | None`` may also be None), one annotated ``bool`` a bool. So a
string, NaN, infinity or 10.5 teeth is a one-line :class:`~gearpipe.errors.GearpipeError`
naming the field and its value, whatever the field, before any formula sees it; the range
checks of each class follow.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import fields

from ..errors import GearpipeError

#: Most teeth a member may have (as the config schema's ``maximum``): far beyond any gear, and
#: what keeps a typo such as 1e30 teeth from reaching the geometry as a huge number.
MAX_TEETH = 1000


def _kind(annotation) -> tuple[str | None, bool]:
    """(``int``, ``float``, ``bool`` or None for anything else, whether None is allowed)."""
    text = annotation if isinstance(annotation, str) else getattr(annotation, "__name__", str(annotation))
    parts = {p.strip() for p in text.split("|")}
    optional = "None" in parts or "Optional" in text
    parts.discard("None")
    kind = parts.pop() if len(parts) == 1 else None
    return (kind if kind in ("int", "float", "bool") else None), optional


def check_value(name: str, value, kind: str, optional: bool = False) -> None:
    """Raise naming ``name`` unless ``value`` is of ``kind`` (``int``: a whole number, ``float``:
    a finite real number, ``bool``), or None when ``optional``."""
    if value is None and optional:
        return
    if kind == "bool":
        if not isinstance(value, bool):
            raise GearpipeError(f"{name}: {value!r} is not true or false")
        return
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        what = "a whole number" if kind == "int" else "a number"
        raise GearpipeError(f"{name}: {value!r} ({type(value).__name__}) is not {what}")
    try:
        finite = math.isfinite(value)
    except OverflowError:  # a whole number too large for a float
        finite = False
    if not finite:
        raise GearpipeError(f"{name}: {str(value)[:20]}{'...' if len(str(value)) > 20 else ''} is not a finite number")
    if kind == "int" and value != round(value):
        raise GearpipeError(f"{name}: {value!r} is not a whole number")


def check_fields(obj, skip: tuple[str, ...] = (), real: tuple[str, ...] = ()) -> None:
    """Check every ``int``, ``float`` and ``bool`` field of the dataclass ``obj`` (but ``skip``);
    the ``real`` fields need only be finite numbers, even if annotated ``int``. A whole float in
    an ``int`` field is stored as the int."""
    for f in fields(obj):
        if f.name in skip:
            continue
        kind, optional = _kind(f.type)
        if kind is None:
            continue
        value = getattr(obj, f.name)
        check_value(f.name, value, "float" if f.name in real else kind, optional)
        if kind == "int" and f.name not in real and value is not None and not isinstance(value, int):
            object.__setattr__(obj, f.name, int(value))  # 8.0 (JSON Schema's integer) counts as 8


def check_point(name: str, value, what: str = "a point of three numbers [m]") -> tuple[float, float, float]:
    """``value``, three finite numbers, as floats; a one-line error naming ``name`` (and the
    index of a bad number) otherwise."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 3:
        raise GearpipeError(f"{name}: {value!r} is not {what}")
    for i, v in enumerate(value):
        check_value(f"{name}[{i}]", v, "float")
    return tuple(float(v) for v in value)


def check_teeth(obj, low: int, high: bool = True) -> None:
    """Raise naming ``pinion_teeth`` or ``gear_teeth`` of ``obj`` if below ``low`` or (with
    ``high``) above :data:`MAX_TEETH` (after :func:`check_fields`)."""
    for name in ("pinion_teeth", "gear_teeth"):
        z = getattr(obj, name)
        if z < low:
            raise GearpipeError(f"{name}: {z:.6g} is not a whole number of teeth ≥ {low}")
        if high and z > MAX_TEETH:
            raise GearpipeError(f"{name}: {z:.6g} teeth, more than {MAX_TEETH}: expected {low} to {MAX_TEETH}")


def check_positive(obj, names: tuple[str, ...], unit: str = "") -> None:
    """Raise naming the first of ``names`` whose value is not > 0 (after :func:`check_fields`)."""
    for name in names:
        value = getattr(obj, name)
        if value is not None and not value > 0:
            raise GearpipeError(f"{name}: {value:g}{' ' + unit if unit else ''} is not positive")
