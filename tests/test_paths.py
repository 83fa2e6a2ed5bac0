"""Paths as users have them: spaces, non-ASCII letters and shell metacharacters in every path
the workflow touches; provenance that resolves from any directory."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import numba
import numpy
import pandas as pd
import pytest
import scipy
import yaml

from gearpipe.tables import read_metadata

ROOT = Path(__file__).resolve().parents[1]
ODD = "prøject 'α' $HOME; a & b"  # a project folder a shell would split, expand and run
ODD_TABLE = "my dåta; $x & 'y'/T 125 ünï's.csv"
ODD_TITLE = "Tom's $HOME; load & more"
#: Final tables of the small workflow; the other tables and the figures lead to or come from them.
TABLES = (
    "results/exact/map.parquet",
    "results/harmonic/map.parquet",
    "results/exact/continuation/load_case-T125.parquet",
    "results/details/one-load_case-T125/time.parquet",
)


def project(path: Path, table: str, title: str, *targets: str) -> Path:
    """A project at ``path``: one exact load case read from ``table`` and one harmonic case,
    run up to ``targets`` (default: everything)."""
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    cfg["grid"] = {"start": 1.9, "stop": 2.0, "step": 0.05}
    cfg["solver"] = {"steps_per_period": 32, "transient_periods": 20, "record_periods": 8, "max_period": 4}
    cfg["studies"] = {
        "exact": {
            "title": title,
            "model": "exact",
            "vary": {"load_case": ["T125"]},
            "continuation": True,
            "solver": {"on_divergence": "mark"},
        },
        "harmonic": {"title": title, "vary": {"Tp": [0.2]}},
    }
    cfg["details"] = {"one": {"study": "exact", "omega": [1.95, 2.0]}}
    cfg["exact"]["load_cases"] = {"T125": table}  # relative: to the project (working) directory
    del cfg["exact"]["tca_load_cases"]  # the same name, computed by gearpipe's TCA
    path.mkdir(parents=True)
    shutil.copy(ROOT / "Snakefile", path)
    shutil.copytree(ROOT / "workflow", path / "workflow")
    (path / "config").mkdir()
    (path / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, allow_unicode=True), encoding="utf-8")
    (path / table).parent.mkdir(parents=True, exist_ok=True)
    shutil.copy(ROOT / "data" / "hypoid" / "T125_drive.csv", path / table)
    r = subprocess.run(
        [sys.executable, "-m", "snakemake", "--cores", "2", *targets, "--quiet"],
        cwd=path,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    return path


def files(path: Path) -> list[str]:
    return sorted(
        p.relative_to(path).as_posix() for p in path.rglob("*") if p.is_file() and ".snakemake" not in p.parts
    )


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("paths")
    plain = project(base / "plain", "data/T125.csv", "Plain", *TABLES)  # the tables (and their jobs' figures)
    odd = project(base / ODD, ODD_TABLE, ODD_TITLE)
    return base, plain, odd


@pytest.mark.slow
def test_odd_paths_give_the_tables_of_plain_paths_and_no_stray_file(runs):
    base, plain, odd = runs
    assert sorted(p.name for p in base.iterdir()) == sorted(["plain", ODD])
    # Every file of the odd project is one of the plain run, or a figure and its log.
    # (the logs of a figure rule are in a folder named by the rule: results/logs/*_figure(s)/)
    figure = lambda name: name.endswith(".png") or re.match(r"results/logs/\w+_figures?/", name)  # noqa: E731
    assert [f.replace(ODD_TABLE, "data/T125.csv") for f in files(odd) if not figure(f)] == [
        f for f in files(plain) if not figure(f)
    ]
    assert len([f for f in files(odd) if f.endswith(".png")]) == 12 + 2 * 3  # and 3 NVH figures per study
    tables = [f for f in files(plain) if f.endswith(".parquet")]
    assert (
        len(tables) == 13
    )  # condensed + groups, 2 × (sweep + Poincaré + orders), continuation, 2 maps, 2 detail tables
    for name in tables:
        pd.testing.assert_frame_equal(pd.read_parquet(odd / name), pd.read_parquet(plain / name), check_exact=True)
    assert read_metadata(odd / "results" / "exact" / "map.parquet")["parameters"]["title"] == ODD_TITLE
    condensed = read_metadata(odd / "results" / "exact" / "condensed" / "T125.parquet")
    assert list(condensed["inputs"]) == [ODD_TABLE] and condensed["parameters"]["source"] == ODD_TABLE


@pytest.mark.slow
def test_tables_record_the_numerical_library_versions(runs):
    _, plain, _ = runs
    meta = read_metadata(plain / "results" / "harmonic" / "sweeps" / "Tp-0.2.parquet")
    assert meta["versions"] == {"numpy": numpy.__version__, "scipy": scipy.__version__, "numba": numba.__version__}


@pytest.mark.slow
@pytest.mark.parametrize(
    "table", ["exact/condensed/T125.parquet", "exact/map.parquet", "details/one-load_case-T125/time.parquet"]
)
def test_inspect_finds_the_inputs_from_another_directory(runs, table, tmp_path):
    _, _, odd = runs
    inspect = lambda: subprocess.run(
        [sys.executable, "-m", "gearpipe", "inspect", str(odd / "results" / table)],  # noqa: E731
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    r = inspect()
    assert r.returncode == 0 and "inputs: all present and unchanged" in r.stdout, r.stderr
    moved = shutil.copytree(odd, tmp_path / "moved")  # the whole project elsewhere: still found
    table_path = moved / "results" / table
    r = subprocess.run(
        [sys.executable, "-m", "gearpipe", "inspect", str(table_path)], cwd=ROOT, capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    first_input = next(iter(read_metadata(table_path)["inputs"]))
    (moved / first_input).unlink()  # from the original project, the moved table checks its own inputs
    r = subprocess.run(
        [sys.executable, "-m", "gearpipe", "inspect", str(table_path)], cwd=odd, capture_output=True, text=True
    )
    assert r.returncode == 2 and f"input {first_input} is missing" in r.stderr
