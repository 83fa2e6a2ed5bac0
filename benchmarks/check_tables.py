"""Do two versions of gearpipe write the same tables? A check for refactors.

Runs a small config (a harmonic study with an on_divergence: mark case, an exact-model study
of one sample load case with its exact and fundamental-harmonic mesh, continuation and a
detail in each) through the ``gearpipe`` commands the workflow calls (condense, sweep,
continuation, detail, map), once with the gearpipe of a git revision (default ``main``) and
once with the working tree, each in a fresh folder of the same layout, and compares every
table: the same columns, dtypes and values (exactly, or within ``--rtol``), and the same
metadata but for the git commit and gearpipe version (the new metadata may add keys, which are
listed: a new option is recorded, with its default value).

Run:  python benchmarks/check_tables.py [--rev main] [--rtol 0]   (about a minute)
Prints one line per table and ``N identical, M differ``; exits 1 when any table differs.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import shutil
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import yaml

ROOT = Path(__file__).resolve().parents[1]
LOAD_CASE = "T125"

CONFIG = {
    "baseline": {
        "Tp": 2.0,
        "xi": 0.03,
        "eta": 0.75,
        "ea_1": 0.5,
        "phie_1": 1.5707963267948966,
        "ka_1": 0.05,
        "phik_1": -2.5132741228718345,
        "lpa_1": 0.01,
        "phip_1": 0.0,
        "lga_1": 0.01,
        "phig_1": 0.0,
    },
    "grid": {"start": 0.5, "stop": 2.2, "step": 0.05},
    "solver": {"steps_per_period": 64, "transient_periods": 60, "record_periods": 32, "max_period": 8},
    "studies": {
        "load": {"continuation": True, "vary": {"Tp": [0.2, 2.0]}},
        "unstable": {"vary": {"Tp": [2.0], "ka_1": [0.3]}, "solver": {"on_divergence": "mark"}},
        "exact": {
            "model": "exact",
            "continuation": True,
            "vary": {"load_case": [LOAD_CASE], "mesh": ["exact", "harmonic_1"]},
            "solver": {"on_divergence": "mark"},
        },
    },
    "details": {
        "light": {"study": "load", "case": {"Tp": 0.2}, "direction": "up", "omega": [0.6, 0.8]},
        "exact_detail": {"study": "exact", "case": {"mesh": "exact"}, "direction": "down", "omega": [1.5]},
    },
    "exact": {
        "gear_pair": {
            "pinion_teeth": 10,
            "gear_teeth": 43,
            "pinion_inertia": 0.002,
            "gear_inertia": 0.05,
            "backlash": 2.0e-5,
            "damping_ratio": 0.03,
            "pinion_axis": {"point": [0.0, 0.0, 0.0], "direction": [0.0, 0.0, 1.0]},
            "gear_axis": {"point": [0.0318, 0.0, 0.16798635534354062], "direction": [0.0, 1.0, 0.0]},
        },
        "load_cases": {LOAD_CASE: f"data/{LOAD_CASE}.csv"},
    },
}


def _gearpipe(src: Path, work: Path, *args: str) -> str:
    env = {**os.environ, "PYTHONPATH": str(src)}
    out = subprocess.run(
        [sys.executable, "-m", "gearpipe", *args], check=False, cwd=work, env=env, capture_output=True, text=True
    )
    if out.returncode != 0:
        raise SystemExit(f"gearpipe {' '.join(args[:1])} failed with {src}:\n{out.stderr}")
    return out.stdout


def run(src: Path, work: Path) -> None:
    """Run the small config with the gearpipe package under ``src`` in ``work``."""
    (work / "data").mkdir(parents=True)
    shutil.copy(ROOT / "tests" / "data" / "hypoid_powerlaw" / f"{LOAD_CASE}.csv", work / "data")  # the old sample table
    (work / "config.yaml").write_text(yaml.safe_dump(CONFIG))
    cfg = ["--config", "config.yaml"]
    _gearpipe(
        src,
        work,
        "condense",
        f"data/{LOAD_CASE}.csv",
        *cfg,
        "--name",
        LOAD_CASE,
        "--out",
        "condensed.parquet",
        "--groups",
        "groups.parquet",
    )
    cases = [line.split("\t") for line in _gearpipe(src, work, "cases", *cfg).splitlines()]
    for study, case in cases:
        one = [*cfg, "--study", study, "--case", case] + (
            ["--condensed", "condensed.parquet"] if study == "exact" else []
        )
        sweep, poincare = f"{study}-{case}-sweep.parquet", f"{study}-{case}-poincare.parquet"
        _gearpipe(src, work, "sweep", *one, "--out", sweep, "--poincare", poincare)
        if CONFIG["studies"][study].get("continuation"):
            _gearpipe(
                src,
                work,
                "continuation",
                *one,
                "--sweep",
                sweep,
                "--poincare",
                poincare,
                "--out",
                f"{study}-{case}-continuation.parquet",
            )
    for study in CONFIG["studies"]:
        _gearpipe(
            src,
            work,
            "map",
            *sorted(str(p.name) for p in work.glob(f"{study}-*-sweep.parquet")),
            "--out",
            f"{study}-map.parquet",
        )
    for name, (study, case, direction, omegas) in {
        "light": ("load", "Tp-0.2", "up", ["0.6", "0.8"]),
        "exact_detail": ("exact", f"load_case-{LOAD_CASE}_mesh-exact", "down", ["1.5"]),
    }.items():
        one = [*cfg, "--study", study, "--case", case] + (
            ["--condensed", "condensed.parquet"] if study == "exact" else []
        )
        _gearpipe(
            src,
            work,
            "detail",
            *one,
            "--poincare",
            f"{study}-{case}-poincare.parquet",
            "--direction",
            direction,
            "--omega",
            *omegas,
            "--out-time",
            f"{name}-time.parquet",
            "--out-spectrum",
            f"{name}-spectrum.parquet",
        )


def _metadata(path: Path) -> dict:
    meta = json.loads(pq.read_schema(path).metadata[b"gearpipe"])
    for key in ("git_commit", "gearpipe_version"):
        meta.pop(key, None)
    # Input digests differ through the inputs' own commit field: compare the names only.
    meta["inputs"] = sorted(meta.get("inputs", {}))
    return meta


def _added(old, new, where: str = "") -> tuple[list[str], list[str]]:
    """Keys ``new`` adds to ``old`` and keys whose values differ (dotted paths), recursively."""
    added, changed = [], []
    if isinstance(old, dict) and isinstance(new, dict):
        for key in sorted(set(old) | set(new)):
            path = f"{where}.{key}" if where else key
            if key not in new:
                changed.append(path + " (removed)")
            elif key not in old:
                added.append(path)
            else:
                a, c = _added(old[key], new[key], path)
                added += a
                changed += c
    elif old != new:
        changed.append(where)
    return added, changed


def compare(a: Path, b: Path, rtol: float) -> tuple[str, list[str]]:
    """("", keys the new table's metadata adds) when the tables at ``a`` and ``b`` agree (the
    new metadata may add keys), else (what differs, [])."""
    x, y = pd.read_parquet(a), pd.read_parquet(b)
    if list(x.columns) != list(y.columns):
        new, gone = [c for c in y.columns if c not in x.columns], [c for c in x.columns if c not in y.columns]
        return f"columns differ (added {new or 'none'}, removed {gone or 'none'})", []
    added, changed = _added(_metadata(a), _metadata(b))
    # pandas' own metadata (column dtypes); its "attributes" (DataFrame.attrs) are left out:
    # before the refactor the map of a one-case study carried its sweep's attrs there.
    pandas = [
        {k: v for k, v in json.loads(pq.read_schema(p).metadata[b"pandas"]).items() if k != "attributes"}
        for p in (a, b)
    ]
    if pandas[0] != pandas[1]:
        changed.append("pandas metadata")
    if changed:
        return f"metadata differ at {', '.join(changed)}", []
    if list(x.dtypes) != list(y.dtypes) or len(x) != len(y):
        return f"columns or rows differ ({list(x.columns)} vs {list(y.columns)}, {len(x)} vs {len(y)} rows)", []
    for c in x.columns:
        u, v = x[c].to_numpy(), y[c].to_numpy()
        if u.dtype.kind == "f":
            same = (
                np.isclose(u, v, rtol=rtol, atol=0.0, equal_nan=True)
                if rtol
                else (u == v) | (np.isnan(u) & np.isnan(v))
            )
            if not same.all():
                return f"column {c} differs at {int((~same).sum())} rows (largest {np.nanmax(np.abs(u - v)):.3g})", []
        elif not (u == v).all():
            return f"column {c} differs at {int((u != v).sum())} rows", []
    return "", added


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rev", default="main", help="git revision to compare with (default main)")
    parser.add_argument("--rtol", type=float, default=0.0, help="relative tolerance on floats (default 0: identical)")
    parser.add_argument("--keep", help="folder to keep the two runs in (default: a temporary one)")
    parser.add_argument("--reuse", action="store_true", help="reuse the --keep folder's run of --rev")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        top = Path(args.keep or tmp)
        old, new = top / "old", top / "new"
        if not (args.reuse and old.is_dir()):
            shutil.rmtree(old, ignore_errors=True)
            old_src = top / "old-src"
            old_src.mkdir(parents=True, exist_ok=True)
            archive = subprocess.run(
                ["git", "archive", args.rev, "gearpipe"], cwd=ROOT, capture_output=True, check=True
            ).stdout
            with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
                tar.extractall(old_src, filter="data")
            run(old_src, old)
        shutil.rmtree(new, ignore_errors=True)
        run(ROOT, new)
        names = sorted({p.name for p in old.glob("*.parquet")} | {p.name for p in new.glob("*.parquet")})
        bad = 0
        for name in names:
            a, b = old / name, new / name
            problem, added = (
                ("missing on one side", []) if not (a.exists() and b.exists()) else compare(a, b, args.rtol)
            )
            bad += bool(problem)
            print(f"{name}: {problem or 'identical'}" + (f" (metadata adds {', '.join(added)})" if added else ""))
        print(f"{len(names) - bad} identical, {bad} differ (against {args.rev}, rtol {args.rtol:g})")
        return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
