"""Parquet table I/O: units, parameters and version in the schema metadata; atomic writes.

Every table gearpipe writes carries, under the schema metadata key ``gearpipe``, a JSON object
with its provenance: the table kind, the gearpipe version, the git commit of the gearpipe
source when it is a git checkout, the versions of the numerical libraries, the unit of every
column, the parameters that produced it and the SHA-256 of each input file, under the path it
was read from and relative to the table's folder (so the inputs are found from any directory).
Files are written to a temporary name in the same folder and renamed, so a crash never leaves a
truncated file under the final name. Nothing in the metadata depends on the time or the machine,
so the same inputs and libraries give byte-identical files.
"""

from __future__ import annotations

import functools
import glob
import hashlib
import json
import math
import os
import socket
import subprocess
import uuid
from pathlib import Path
from typing import Callable, Iterable, Mapping

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from . import __version__
from .errors import GearpipeError

METADATA_KEY = b"gearpipe"

#: Unit and meaning of every column gearpipe writes; "-" marks a dimensionless quantity.
COLUMNS: dict[str, tuple[str, str]] = {
    "omega": ("-", "mesh frequency over the natural frequency, ω~ = ω/ωn"),
    "direction": ("", "sweep: up (increasing ω~), down (decreasing ω~), ltv (no backlash, increasing)"),
    "rms": ("b", "rms of p~ over the recorded periods, mean removed"),
    "mean": ("b", "mean of p~ over the recorded periods"),
    "min": ("b", "minimum of p~ over the recorded periods"),
    "max": ("b", "maximum of p~ over the recorded periods"),
    "impact": ("", "tooth impact class: none, single (p~ < 1), double (p~ ≤ −1); for ltv rows none (p~ ≥ 0) "
                   "or single (p~ < 0: the NLTV model would separate)"),
    "period": ("", "Poincaré period n; 0 when no period up to max_period was found"),
    "status": ("", "ok, or unbounded where the response diverged (statistics NaN)"),
    "steady_state": ("", "period-one, period-n, quasi-periodic-or-chaotic, unbounded, or transient (no steady state)"),
    "floquet_max": ("-", "largest modulus of the Floquet multipliers of the period-n state (stable < 1)"),
    "floquet_kind": ("", "kind of that multiplier: real-positive, real-negative or complex"),
    "lyapunov": ("ωn", "largest Lyapunov exponent, per unit t~ (tangent vector burnt in, then record_periods periods)"),
    "lyapunov_error": ("ωn", "standard error of the Lyapunov exponent from block averages"),
    "attractor": ("", "period-one, period-n, quasi-periodic, chaotic (Lyapunov exponent beyond lyapunov_tol by 2 standard "
                      "errors), quasi-periodic-or-chaotic (within), unbounded, or transient (still leaving an unstable "
                      "orbit)"),
    "study": ("", "study name from the config"),
    "case": ("", "case name within its study"),
    "point": ("", "index of the Poincaré point in the record (one per excitation period)"),
    "p": ("b", "dynamic transmission error minus kinematic error, p~ = (δ − e)/b"),
    "dp": ("b", "dp~/dt~ (time in units of 1/ωn)"),
    "t": ("1/ωn", "dimensionless time t~ = ωn t from the start of the record"),
    "poincare": ("", "true at the samples of the Poincaré section (mesh phase 0)"),
    "order": ("-", "frequency over the mesh frequency (mesh order)"),
    "amplitude": ("b", "one-sided amplitude of p~ at that order"),
    # order tables and mesh-force columns of the sweep tables (gearpipe.orders, docs/nvh.md)
    "phase": ("rad", "phase φ of p~ ≈ mean + Σ amplitude cos(order·θ + φ), θ = ω~ t~ from the record's start (mesh phase 0)"),
    "force_amplitude": ("k_mm b", "one-sided amplitude of the dynamic mesh force F~ = k~ f(p~) + 2ξ(1+η) dp~/dt~ at that order"),
    "force_phase": ("rad", "phase of the dynamic mesh force at that order, as phase"),
    "mesh_force_max": ("k_mm b", "largest dynamic mesh force F~ = k~ f(p~) + 2ξ(1+η) dp~/dt~ over the recorded periods"),
    "mesh_force_rms": ("k_mm b", "rms of the dynamic mesh force over the recorded periods, mean removed"),
    "dynamic_factor": ("-", "largest dynamic mesh force over the static one, Tp~(1+η) (T_p/λpm in N)"),
    "separation_fraction": ("-", "fraction of the record with the teeth separated, |p~| < 1 (ltv rows: p~ < 0)"),
    "back_contact_fraction": ("-", "fraction of the record in back-side contact, p~ ≤ −1 (ltv rows: NaN)"),
    "amplitude_um": ("µm", "one-sided amplitude of p = b p~ = δ − e at that order"),
    "force_amplitude_n": ("N", "one-sided amplitude of the dynamic mesh force at that order"),
    "mesh_force_max_n": ("N", "largest dynamic mesh force over the recorded periods"),
    "mesh_force_rms_n": ("N", "rms of the dynamic mesh force over the recorded periods, mean removed"),
    "frequency_hz": ("Hz", "frequency of the order line: order × mesh frequency"),
    "mesh_frequency_hz": ("Hz", "mesh frequency ω~ ωn / 2π"),
    "pinion_speed_rpm": ("rpm", "pinion speed: mesh frequency × 60 / N_p"),
    "pinion_torque": ("N m", "pinion torque of the load case"),
    "omega_n": ("rad/s", "natural frequency ωn = sqrt(k_mm/m_em), Eq. (6b)"),
    "dte_um": ("µm", "dynamic transmission error δ = b (p~ + e~)"),
    "mesh_force_n": ("N", "dynamic mesh force k_m b f(p~) + c_m b ωn dp~/dt~ along the LOA"),
    "roll_angle": ("rad", "pinion roll angle"),
    "theta": ("rad", "mesh phase N_p × roll angle (0 at roll angle 0; the Poincaré section)"),
    "total_force": ("N", "|Σ f_i n_i|, Eq. (20)"),
    "loa_x": ("-", "line of action F/|F|, Eq. (21)"), "loa_y": ("-", "line of action"), "loa_z": ("-", "line of action"),
    "mesh_x": ("m", "audit: mesh point of Eq. (23) in the table's frame (NaN where F_x or F_y ≈ 0)"),
    "mesh_y": ("m", "audit: mesh point of Eq. (23)"), "mesh_z": ("m", "audit: mesh point of Eq. (23)"),
    "lambda_p": ("m", "pinion directional rotation radius λp: moment of the cell forces about the pinion axis / F_total"),
    "lambda_g": ("m", "gear directional rotation radius λg: moment of the cell forces about the gear axis / F_total"),
    "k_m": ("N/m", "mesh stiffness F_total/(e_loaded − e), Eq. (24)"),
    "e": ("m", "unloaded (kinematic) transmission error along the LOA"),
    "e_loaded": ("m", "loaded transmission error along the LOA"),
    "lambda_p_t": ("-", "λp~ = λp/λpm, Eq. (25)"), "lambda_g_t": ("-", "λg~ = λg/λgm, Eq. (26)"),
    "k_t": ("-", "k~ = k_m/k_mm, Eq. (27)"), "e_t": ("-", "e~ = e/b, Eq. (28)"),
    "coast_lambda_p_t": ("-", "coast flank's λp over the drive flank's λpm"),
    "coast_lambda_g_t": ("-", "coast flank's λg over the drive flank's λgm"),
    "coast_k_t": ("-", "coast flank's k_m over the drive flank's k_mm"), "coast_e_t": ("-", "coast flank's e/b, drive sense"),
    "n_loaded": ("", "number of cells with load > 0"),
    "wrench_pitch": ("m", "audit: F·M/F_total², couple of the cell forces along the LOA per unit force (0: one force)"),
    "fx_fraction": ("-", "|F_x|/F_total, a divisor of Eq. (23)"), "fy_fraction": ("-", "|F_y|/F_total, a divisor of Eq. (23)"),
    "lambda_pm": ("m", "mean λp"), "lambda_gm": ("m", "mean λg"), "k_mm": ("N/m", "mean k_m"),
    "m_em": ("kg", "equivalent mass, Eq. (6c)"), "c_m": ("N s/m", "mesh damping 2ζ sqrt(k_mm m_em)"),
    "b": ("m", "backlash half-width"),
    # contact-cell tables (gearpipe.tca.contact; written by gearpipe tca)
    "cell": ("", "contact cell index within its roll angle"),
    "rx": ("m", "cell position"), "ry": ("m", "cell position"), "rz": ("m", "cell position"),
    "nx": ("-", "unit normal: direction of the load on the pinion"), "ny": ("-", "unit normal"), "nz": ("-", "unit normal"),
    "f": ("N", "normal load of the cell"),
    "e_unloaded": ("m", "unloaded (kinematic) transmission error along the LOA"),
    "flank": ("", "loaded flank: drive (pinion driving) or coast"),
}


_FORCE = ("mesh_force_max", "mesh_force_rms", "dynamic_factor", "separation_fraction", "back_contact_fraction",
          "mesh_force_max_n", "mesh_force_rms_n")
_STATISTICS = ("rms", "mean", "min", "max", "floquet_max", "lyapunov", "lyapunov_error") + _FORCE
#: Columns that hold NaN by design (where a response diverged, no period-n state exists, or an
#: audit value is undefined in the table's frame), by table kind. Every other number gearpipe
#: writes must be finite: a NaN or infinity elsewhere is a wrong result and the table is not written.
NAN_ALLOWED: dict[str, tuple[str, ...]] = {"sweep": _STATISTICS, "map": _STATISTICS, "poincare": ("p", "dp"),
                                           "condensed": ("mesh_x", "mesh_y", "mesh_z"),
                                           "orders": ("amplitude", "phase", "force_amplitude", "force_phase", "amplitude_um",
                                                      "force_amplitude_n")}


def non_finite(node, where: str = "") -> tuple[str, float] | None:
    """First non-finite float in nested mappings and sequences: (its key path, the value), or None."""
    if isinstance(node, Mapping):
        items = ((f"{where}.{k}" if where else str(k), v) for k, v in node.items())
    elif isinstance(node, (list, tuple)):
        items = ((f"{where}[{i}]", v) for i, v in enumerate(node))
    else:
        return (where, node) if isinstance(node, float) and not math.isfinite(node) else None
    return next((hit for key, v in items if (hit := non_finite(v, key)) is not None), None)


def check_finite(df: pd.DataFrame, parameters: Mapping, path, kind: str) -> None:
    """Raise :class:`GearpipeError` naming the column, row and value if ``df`` or ``parameters``
    hold a number that is not finite (NaN allowed only in the :data:`NAN_ALLOWED` columns)."""
    for c in df.columns:
        if not pd.api.types.is_float_dtype(df[c]) and not pd.api.types.is_complex_dtype(df[c]):
            continue
        values = df[c].to_numpy()
        bad = np.isinf(values) if c in NAN_ALLOWED.get(kind, ()) else ~np.isfinite(values)
        if bad.any():
            i = int(np.argmax(bad))
            raise GearpipeError(f"{path}: not written: column {c}, row {i}: {values[i]} is not a finite number "
                                f"(a {kind} table computed from finite input)")  # fmt: skip
    hit = non_finite(dict(parameters))
    if hit:
        raise GearpipeError(f"{path}: not written: parameter {hit[0]} is {hit[1]}, not a finite number")


def describe_parameter(name: str) -> tuple[str, str]:
    """Unit and meaning of a case-parameter column (``Tp``, ``xi``, ``ka_1``, ...)."""
    from .config import PARAMETER_DOCS

    family = name.split("_")[0]
    doc = PARAMETER_DOCS.get(name) or PARAMETER_DOCS.get(family)
    if doc is None:
        return "", "case parameter"
    return doc


def column_units(columns) -> dict[str, str]:
    """Unit of each column, known columns first, case parameters from their documentation."""
    return {c: (COLUMNS[c][0] if c in COLUMNS else describe_parameter(c)[0]) for c in columns}


def file_sha256(path: str | os.PathLike) -> str:
    """SHA-256 of a file's bytes, hex."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@functools.lru_cache(maxsize=1)
def git_commit() -> str | None:
    """Commit of the gearpipe source checkout (``+modified`` if it has changes), or None."""
    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10)
        if head.returncode != 0:
            return None
        dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no", "--", "."],
                               capture_output=True, text=True, timeout=10).stdout.strip()  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("+modified" if dirty else "")


#: Libraries whose versions decide the numbers in a table (recorded in its provenance).
NUMERIC_LIBRARIES = ("numpy", "scipy", "numba")


@functools.lru_cache(maxsize=1)
def library_versions() -> dict[str, str | None]:
    """Installed versions of :data:`NUMERIC_LIBRARIES` (None for one that is not installed)."""
    from importlib.metadata import PackageNotFoundError, version

    versions = {}
    for name in NUMERIC_LIBRARIES:
        try:
            versions[name] = version(name)
        except PackageNotFoundError:
            versions[name] = None
    return versions


def _relative_to(path: str | os.PathLike, folder: Path) -> str | None:
    """``path`` relative to ``folder`` (POSIX separators), or None where there is no such path."""
    try:
        return Path(os.path.relpath(os.path.abspath(path), os.path.abspath(folder))).as_posix()
    except ValueError:  # another drive (Windows)
        return None


def write_table(
    df: pd.DataFrame,
    path: str | os.PathLike,
    kind: str,
    parameters: Mapping | None = None,
    inputs: Iterable[str | os.PathLike] = (),
) -> Path:
    """Write ``df`` as Parquet at ``path`` with gearpipe metadata, atomically.

    Nothing is written if a number in ``df`` or ``parameters`` is not finite
    (:func:`check_finite` raises :class:`GearpipeError`).

    Parameters
    ----------
    df : DataFrame
        Table to write (the index is not written).
    path : path
        Destination; parent folders are created.
    kind : str
        Table kind (``sweep``, ``poincare``, ``orders``, ``map``, ``detail-time``, ``detail-spectrum``).
    parameters : mapping, optional
        Parameters that produced the table (JSON-serialisable).
    inputs : paths
        Files the table was computed from; their SHA-256 is recorded under their path as given,
        and that path relative to the table's folder under ``input_paths``.
    """
    path = Path(path)
    check_finite(df, parameters or {}, path, kind)
    path.parent.mkdir(parents=True, exist_ok=True)
    table = pa.Table.from_pandas(df, preserve_index=False)
    meta = {
        "table": kind,
        "gearpipe_version": __version__,
        "git_commit": git_commit(),
        "units": column_units(df.columns),
        "parameters": dict(parameters or {}),
        "inputs": {str(p): file_sha256(p) for p in inputs},
        "input_paths": {str(p): _relative_to(p, path.parent) for p in inputs},
        "versions": library_versions(),
    }
    schema_meta = dict(table.schema.metadata or {})
    schema_meta[METADATA_KEY] = json.dumps(meta, sort_keys=True).encode()
    table = table.replace_schema_metadata(schema_meta)
    return atomic_write(path, lambda tmp: pq.write_table(table, tmp))


def _host() -> str:
    return "".join(ch if ch.isalnum() or ch in "._" else "_" for ch in socket.gethostname()) or "host"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def remove_stale_temporaries(path: str | os.PathLike) -> list[Path]:
    """Remove the temporaries of ``path`` that a dead writer left behind; return them.

    A temporary is named ``.NAME.tmp-HOST-PID-TOKEN``; it is stale only if HOST is this machine
    and no process PID runs here. A live writer's temporary (this process's or another's, or one
    of another machine sharing the folder) is never touched.
    """
    path = Path(path)
    removed = []
    for tmp in path.parent.glob(f".{glob.escape(path.name)}.tmp-*"):
        host, pid, _ = (tmp.name[len(path.name) + 6:].rsplit("-", 2) + ["", "", ""])[:3]
        if host == _host() and pid.isdigit() and not _alive(int(pid)):
            tmp.unlink(missing_ok=True)
            removed.append(tmp)
    return removed


def atomic_write(path: str | os.PathLike, write: Callable[[Path], object]) -> Path:
    """Create ``path`` by ``write(temporary)`` and an atomic rename, so that no reader ever sees a
    partial file and concurrent writers of one path never share or remove each other's temporary
    (each has a name unique to its host, process and call). Parent folders are created; stale
    temporaries of killed writers are removed first (:func:`remove_stale_temporaries`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path)
    tmp = path.with_name(f".{path.name}.tmp-{_host()}-{os.getpid()}-{uuid.uuid4().hex}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def read_metadata(path: str | os.PathLike) -> dict:
    """gearpipe metadata of a Parquet file (empty dict for a foreign file)."""
    meta = pq.read_schema(path).metadata or {}
    return json.loads(meta[METADATA_KEY]) if METADATA_KEY in meta else {}


def read_table(path: str | os.PathLike) -> pd.DataFrame:
    """Read a gearpipe Parquet table; its metadata is in ``df.attrs['gearpipe']``."""
    path = Path(path)
    if not path.is_file():
        raise GearpipeError(f"{path}: no such table")
    try:
        df = pq.read_table(path).to_pandas()
    except (pa.ArrowInvalid, OSError) as exc:
        raise GearpipeError(f"{path}: not a readable Parquet file ({exc})") from None
    df.attrs["gearpipe"] = read_metadata(path)
    return df


def input_location(path: str | os.PathLike, name: str, meta: Mapping | None = None) -> Path:
    """Where the recorded input ``name`` of the table at ``path`` is now.

    The path relative to the table's folder comes first, so a project's tables find their inputs
    from any working directory and after the project is moved; an absolute path as given comes
    next. A relative path as given (against the working directory) is used only by tables that
    recorded no relative path.
    """
    meta = read_metadata(path) if meta is None else meta
    relative = meta.get("input_paths", {}).get(name)
    candidates = [] if relative is None else [Path(path).parent / relative]
    if relative is None or Path(name).is_absolute():
        candidates.append(Path(name))
    return next((c for c in candidates if c.is_file()), candidates[0])


def verify_inputs(path: str | os.PathLike) -> list[str]:
    """Problems with the recorded inputs of a table: missing files or changed hashes."""
    problems = []
    meta = read_metadata(path)
    for name, digest in meta.get("inputs", {}).items():
        where = input_location(path, name, meta)
        if not where.is_file():
            problems.append(f"input {name} is missing")
        elif file_sha256(where) != digest:
            problems.append(f"input {name} has changed (SHA-256 {file_sha256(where)[:12]}, recorded {digest[:12]})")
    return problems
