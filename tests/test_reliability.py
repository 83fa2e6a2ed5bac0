"""Reliability: byte-identical reruns, resume after a hard kill, self-contained cluster jobs,
and provenance checks (the lint test is in test_workflow.py)."""

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from conftest import workflow_copy

ROOT = Path(__file__).resolve().parents[1]
CONFIG = {
    "baseline": {k: v for k, v in yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["baseline"].items()},
    "grid": {"start": 0.5, "stop": 1.5, "step": 0.05},
    "solver": {"steps_per_period": 64, "transient_periods": 60, "record_periods": 16, "max_period": 8},
    "studies": {"mean_load": {"vary": {"Tp": [0.1, 0.2, 1.0, 2.0]}}, "mesh_damping": {"vary": {"xi": [0.01, 0.1]}}},
    "details": {"light": {"study": "mean_load", "case": {"Tp": 0.2}, "omega": [0.7]}},
}


def workdir(path: Path) -> Path:
    return workflow_copy(path, CONFIG)


def snakemake(path, *args, **kwargs):
    return subprocess.run(
        [sys.executable, "-m", "snakemake", "--quiet", *args], cwd=path, capture_output=True, text=True, **kwargs
    )


def tables(path: Path) -> dict[str, bytes]:
    return {p.relative_to(path).as_posix(): p.read_bytes() for p in sorted((path / "results").rglob("*.parquet"))}


@pytest.fixture(scope="module")
def clean_run(tmp_path_factory):
    path = workdir(tmp_path_factory.mktemp("clean"))
    r = snakemake(path, "--cores", "2")
    assert r.returncode == 0, r.stderr
    return path, tables(path)


@pytest.mark.slow
def test_rerun_and_core_count_give_byte_identical_tables(clean_run, tmp_path):
    path, reference = clean_run
    assert len(reference) == 3 * 6 + 2 + 2  # sweep, Poincaré and order table per case, maps, detail tables
    one = workdir(tmp_path / "one")
    assert snakemake(one, "--cores", "1").returncode == 0
    assert tables(one) == reference
    assert snakemake(path, "--cores", "2", "--forceall").returncode == 0
    assert tables(path) == reference


#: Loaded into every Python process of the killed run (PYTHONPATH): the sweep job of mean_load
#: Tp-2 marks that it has started and then hangs, so the run can never finish before the kill.
HANG = """
import os, sys, time
if "sweep" in sys.argv and any('"name":"Tp-2"' in a and '"study":"mean_load"' in a for a in sys.argv):
    open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "hanging"), "w").close()
    time.sleep(3600)
"""


@pytest.mark.slow
def test_hard_kill_then_rerun_finishes_identically(clean_run, tmp_path):
    # No timing: the kill lands when one job hangs (so the run is unfinished) and another job
    # has written its table (so it is under way), whatever the speed of the machine.
    _, reference = clean_run
    path = workdir(tmp_path / "killed")
    hook = tmp_path / "hook"
    hook.mkdir()
    (hook / "sitecustomize.py").write_text(HANG)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(hook), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen(
        [sys.executable, "-m", "snakemake", "--cores", "2", "--quiet"],
        cwd=path,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        while not ((hook / "hanging").exists() and tables(path)):
            assert proc.poll() is None, "the run ended before the kill"
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # snakemake and its running jobs, mid-run
        proc.wait()
    done = tables(path)
    assert 0 < len(done) < len(reference) and "results/mean_load/sweeps/Tp-2.parquet" not in done
    for name, data in done.items():  # whatever exists under a final name is complete
        assert data == reference[name], name
    r = snakemake(path, "--cores", "2")  # the killed run's lock stops a second run
    assert r.returncode != 0 and "cannot be locked" in r.stdout + r.stderr, r.stdout + r.stderr
    assert snakemake(path, "--unlock").returncode == 0
    r = snakemake(path, "--cores", "2")  # the workflow profile reruns incomplete jobs
    assert r.returncode == 0, r.stderr
    assert tables(path) == reference
    assert not list((path / "results").rglob(".*.tmp-*"))


@pytest.mark.slow
def test_cluster_generic_executor_runs_self_contained_jobs(clean_run, tmp_path):
    # Each job script is submitted to a plain local shell: it must carry all it needs.
    _, reference = clean_run
    path = workdir(tmp_path / "cluster")
    r = snakemake(
        path,
        "--executor",
        "cluster-generic",
        "--cluster-generic-submit-cmd",
        "bash",
        "--jobs",
        "2",
        "--seconds-between-status-checks",
        "1",
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert tables(path) == reference


@pytest.mark.slow
def test_inspect_reports_provenance_and_changed_inputs(clean_run, tmp_path):
    path, _ = clean_run
    target = shutil.copytree(path / "results", tmp_path / "results")
    run = lambda *a: subprocess.run(
        [sys.executable, "-m", "gearpipe", "inspect", *a],
        cwd=tmp_path,
        capture_output=True,  # noqa: E731
        text=True,
    )
    r = run("results/mean_load/map.parquet")
    assert r.returncode == 0, r.stderr
    assert "results/mean_load/sweeps/Tp-0.2.parquet  sha256 " in r.stdout and "all present and unchanged" in r.stdout
    assert "git commit" in r.stdout and "[b]" in r.stdout
    sweep = target / "mean_load" / "sweeps" / "Tp-0.2.parquet"
    sweep.write_bytes(sweep.read_bytes() + b"x")
    r = run("results/mean_load/map.parquet")
    assert r.returncode == 2 and "input results/mean_load/sweeps/Tp-0.2.parquet has changed" in r.stderr
    (target / "mean_load" / "sweeps" / "Tp-2.parquet").unlink()
    r = run("results/mean_load/map.parquet")
    assert r.returncode == 2 and "input results/mean_load/sweeps/Tp-2.parquet is missing" in r.stderr


def test_packaging_declares_an_spdx_license_with_its_file_and_a_bounded_backend():
    # Reference: PEP 639 (license = SPDX expression, license-files) and the MIT text itself.
    tomllib = pytest.importorskip("tomllib")
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert project["project"]["license"] == "MIT"
    files = project["project"]["license-files"]
    assert [(ROOT / f).is_file() for f in files] == [True]
    text = (ROOT / files[0]).read_text()
    assert text.startswith("MIT License") and "gearpipe developers" in text
    (backend,) = [r for r in project["build-system"]["requires"] if r.startswith("setuptools")]
    assert ">=77" in backend and "<" in backend.replace("<=", "<")  # lower bound for SPDX support, upper bound
