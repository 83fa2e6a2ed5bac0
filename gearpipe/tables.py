"""Parquet table I/O: units, parameters and version in the schema metadata; atomic writes.

Every table gearpipe writes carries, under the schema metadata key ``gearpipe``, a JSON object
with its provenance: the table kind, the gearpipe version, the git commit of the gearpipe
source when it is a git checkout, the versions of the numerical libraries, the unit of every
column, the parameters that produced it and the SHA-256 of each input file, under the path it
was read from and relative to the table's folder (so the inputs are found from any directory).
Files are written to a temporary name in the same folder and renamed, so a crash never leaves a
truncated file under the final name. Nothing in the metadata depends on the time or the machine,
so the same inputs and libraries give byte-identical files.

A table is written from a pandas DataFrame or from its columns (a mapping of name to 1-d numpy
array). Its columns are written without pandas, which pyarrow would otherwise load to check its
input: the harmonic sweep jobs of the workflow, many and short, never load it (about 0.2 s a
process). Tables are read as DataFrames.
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
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Union

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from . import __version__
from .columns import TABLES, describe, nan_allowed
from .errors import GearpipeError

if TYPE_CHECKING:
    import pandas as pd

METADATA_KEY = b"gearpipe"

#: What :func:`write_table` writes: a DataFrame, a mapping of column name to 1-d array (all of
#: one length), or a pyarrow Table.
TableData = Union["pd.DataFrame", Mapping[str, np.ndarray], pa.Table]

#: Columns that hold NaN by design (where a response diverged, no period-n state exists, or an
#: audit value is undefined in the table's frame), by table kind: those marked ``nan`` in
#: :mod:`gearpipe.columns`. Every other number gearpipe writes must be finite: a NaN or infinity
#: elsewhere is a wrong result and the table is not written.
NAN_ALLOWED: dict[str, tuple[str, ...]] = {kind: nan_allowed(kind) for kind in TABLES}


def non_finite(node, where: str = "") -> tuple[str, float] | None:
    """First non-finite float in nested mappings and sequences: (its key path, the value), or None."""
    if isinstance(node, Mapping):
        items = ((f"{where}.{k}" if where else str(k), v) for k, v in node.items())
    elif isinstance(node, (list, tuple)):
        items = ((f"{where}[{i}]", v) for i, v in enumerate(node))
    else:
        return (where, node) if isinstance(node, float) and not math.isfinite(node) else None
    return next((hit for key, v in items if (hit := non_finite(v, key)) is not None), None)


def check_finite(table: TableData, parameters: Mapping, path, kind: str) -> None:
    """Raise :class:`GearpipeError` naming the column, row and value if ``table`` or ``parameters``
    hold a number that is not finite (NaN allowed only in the :data:`NAN_ALLOWED` columns)."""
    for c, values in _float_columns(table):
        bad = np.isinf(values) if c in NAN_ALLOWED.get(kind, ()) else ~np.isfinite(values)
        if bad.any():
            i = int(np.argmax(bad))
            raise GearpipeError(
                f"{path}: not written: column {c}, row {i}: {values[i]} is not a finite number "
                f"(a {kind} table computed from finite input)"
            )
    hit = non_finite(dict(parameters))
    if hit:
        raise GearpipeError(f"{path}: not written: parameter {hit[0]} is {hit[1]}, not a finite number")


def _float_columns(table: TableData):
    """(name, values) of the floating-point columns of ``table``, as numpy arrays (a mapping's
    without pyarrow or pandas)."""
    if isinstance(table, pa.Table):
        columns = ((c, table.column(c).to_numpy()) for c in table.column_names)
    elif isinstance(table, Mapping):
        columns = ((c, np.asarray(v)) for c, v in table.items())
    else:
        columns = ((c, table[c].to_numpy()) for c in table.columns)
    return ((c, v) for c, v in columns if v.dtype.kind in "fc")


def to_arrow(data: TableData) -> pa.Table:
    """``data`` as a pyarrow Table (a DataFrame without its index)."""
    if isinstance(data, pa.Table):
        return data
    if isinstance(data, Mapping):
        return pa.Table.from_arrays([arrow_array(v, name) for name, v in data.items()], names=list(data))
    return pa.Table.from_pandas(data, preserve_index=False)


def arrow_array(values, name: str = "") -> pa.Array:
    """A 1-d numpy array (numbers, booleans or strings) as a pyarrow Array, built from its
    buffers: ``pa.array`` would import pandas to check whether ``values`` is a pandas object."""
    values = np.asarray(values)
    if values.ndim != 1:
        raise GearpipeError(f"column {name}: {values.ndim}-d values; a table column is 1-d")
    kind = values.dtype.kind
    if kind in "fiu":
        v = np.ascontiguousarray(values)
        return pa.Array.from_buffers(pa.from_numpy_dtype(v.dtype), len(v), [None, pa.py_buffer(v)])
    if kind == "b":
        bits = np.packbits(values, bitorder="little")
        return pa.Array.from_buffers(pa.bool_(), len(values), [None, pa.py_buffer(bits)])
    if kind in "OU" and all(isinstance(v, str) for v in values.tolist()):
        encoded = [v.encode() for v in values.tolist()]
        offsets = np.zeros(len(encoded) + 1, dtype=np.int64)  # large_string, as pandas' strings are written
        np.cumsum([len(b) for b in encoded], out=offsets[1:])
        data = pa.py_buffer(b"".join(encoded))
        return pa.Array.from_buffers(pa.large_string(), len(encoded), [None, pa.py_buffer(offsets), data])
    raise GearpipeError(f"column {name}: values of dtype {values.dtype} cannot be written to a table")


def column_units(columns, kind: str | None = None) -> dict[str, str]:
    """Unit of each column of a ``kind`` table, from :mod:`gearpipe.columns` ("" if undocumented)."""
    return {c: describe(kind, c).unit for c in columns}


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
        dirty = subprocess.run(
            ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no", "--", "."],
            capture_output=True,
            text=True,
            timeout=10,
        ).stdout.strip()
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
    df: TableData,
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
    df : DataFrame, mapping of column name to 1-d array, or pyarrow Table
        Table to write (a DataFrame's index is not written).
    path : path
        Destination; parent folders are created.
    kind : str
        Table kind: a key of :data:`gearpipe.columns.TABLES` (``sweep``, ``poincare``, ``map``, ...),
        which gives the unit recorded for each column.
    parameters : mapping, optional
        Parameters that produced the table (JSON-serialisable).
    inputs : paths
        Files the table was computed from; their SHA-256 is recorded under their path as given,
        and that path relative to the table's folder under ``input_paths``.
    """
    path = Path(path)
    check_finite(df, parameters or {}, path, kind)
    return _write_arrow(to_arrow(df), path, kind, parameters, inputs)


def _write_arrow(table: pa.Table, path: Path, kind: str, parameters: Mapping | None, inputs) -> Path:
    """Write ``table`` at ``path`` with the gearpipe metadata of :func:`write_table`, atomically."""
    inputs = list(inputs)
    meta = {
        "table": kind,
        "gearpipe_version": __version__,
        "git_commit": git_commit(),
        "units": column_units(table.column_names, kind),
        "parameters": dict(parameters or {}),
        "inputs": {str(p): file_sha256(p) for p in inputs},
        "input_paths": {str(p): _relative_to(p, path.parent) for p in inputs},
        "versions": library_versions(),
    }
    schema_meta = {k: v for k, v in (table.schema.metadata or {}).items() if k != METADATA_KEY}
    schema_meta[METADATA_KEY] = json.dumps(meta, sort_keys=True).encode()
    table = table.replace_schema_metadata(schema_meta)
    return atomic_write(path, lambda tmp: pq.write_table(table, tmp))


def copy_table(source: str | os.PathLike, path: str | os.PathLike, kind: str, parameters: Mapping) -> Path:
    """Write the rows of the ``kind`` table at ``source`` to ``path`` with new ``parameters`` in
    its metadata and ``source`` as its input, atomically (without pandas). For a case whose
    tables are those of another case under other names (``gearpipe copy-sweep``)."""
    source, path = Path(source), Path(path)
    read_metadata(source, kind)  # a one-line error for a missing table or one of another kind
    check_finite({}, parameters, path, kind)
    return _write_arrow(pq.ParquetFile(source).read(), path, kind, parameters, [source])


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
        host, pid, _ = (tmp.name[len(path.name) + 6 :].rsplit("-", 2) + ["", "", ""])[:3]
        if host == _host() and pid.isdigit() and not _alive(int(pid)):
            tmp.unlink(missing_ok=True)
            removed.append(tmp)
    return removed


#: Every file this process has written through :func:`atomic_write`, in order (so that a batch
#: of commands can remove what it wrote when one of them fails, ``gearpipe batch``).
WRITTEN: list[Path] = []


def check_output_path(path: str | os.PathLike, suffixes: tuple[str, ...] | None = None, option: str = "") -> None:
    """Raise :class:`GearpipeError` if ``path`` cannot be an output file: it is an existing
    directory, a parent of it is an existing file, or (with ``suffixes``) its suffix is not one
    of those. The one output-path rule of every writer (:func:`atomic_write` and
    ``gearpipe.cli.check_outputs``, before any computation)."""
    name = f"{option} {path}" if option else str(path)
    p = Path(path)
    if p.is_dir():
        raise GearpipeError(f"{name}: is a directory; give a file path")
    for parent in p.parents:
        if parent.exists():
            if not parent.is_dir():
                raise GearpipeError(f"{name}: {parent} is a file, not a directory")
            break
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise GearpipeError(f"{name}: must end in {' or '.join(suffixes)}, got {p.suffix or 'no suffix'!r}")


def atomic_write(path: str | os.PathLike, write: Callable[[Path], object]) -> Path:
    """Create ``path`` by ``write(temporary)`` and an atomic rename, so that no reader ever sees a
    partial file and concurrent writers of one path never share or remove each other's temporary
    (each has a name unique to its host, process and call). Parent folders are created; stale
    temporaries of killed writers are removed first (:func:`remove_stale_temporaries`)."""
    path = Path(path)
    check_output_path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path)
    tmp = path.with_name(f".{path.name}.tmp-{_host()}-{os.getpid()}-{uuid.uuid4().hex}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    WRITTEN.append(path)
    return path


def read_metadata(path: str | os.PathLike, kind: str | None = None) -> dict:
    """gearpipe metadata of a Parquet file (empty dict for a foreign file). With ``kind``, a
    missing file, or a table of another kind, is a one-line error saying what it is."""
    if kind is not None:
        meta = _read_or_fail(path, read_metadata)
        _check_kind(path, meta, kind)
        return meta
    meta = pq.read_schema(path).metadata or {}
    return json.loads(meta[METADATA_KEY]) if METADATA_KEY in meta else {}


def _read_or_fail(path, read: Callable):
    """``read(path)``, with a one-line error for a missing or unreadable Parquet file."""
    if Path(path).is_dir():
        raise GearpipeError(f"{path}: is a directory, not a table")
    if not Path(path).is_file():
        raise GearpipeError(f"{path}: no such table")
    try:
        return read(path)
    except (pa.ArrowInvalid, OSError) as exc:
        raise GearpipeError(f"{path}: not a readable Parquet file ({exc})") from None


def _check_kind(path, meta: Mapping, kind: str) -> None:
    found = meta.get("table")
    if found != kind:
        raise GearpipeError(
            f"{path}: {f'a {found} table' if found else 'not a gearpipe table'}; expected a {kind} table"
        )


class TableMetadata(dict):
    """The metadata of a table as read, kept in ``df.attrs['gearpipe']``: read, never changed.

    pandas deep-copies a frame's ``attrs`` into the result of every operation (a filter, a
    column, a sort); for a table whose metadata holds its case and solver settings that copying
    took a tenth of a figure job's time. Copies of this dict are the dict itself.
    """

    def __deepcopy__(self, memo):
        return self

    def __copy__(self):
        return self


def read_table(path: str | os.PathLike, kind: str | None = None) -> pd.DataFrame:
    """Read a gearpipe Parquet table; its metadata is in ``df.attrs['gearpipe']`` (a
    :class:`TableMetadata`, shared by the frames derived from it). With ``kind``, a table of
    another kind is a one-line error saying what it is."""
    path = Path(path)
    df = _read_or_fail(path, lambda p: pq.read_table(p).to_pandas())
    df.attrs["gearpipe"] = TableMetadata(read_metadata(path))
    if kind is not None:
        _check_kind(path, df.attrs["gearpipe"], kind)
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
