"""The Makefile: its targets, the check of the Python that creates the environment, and the
stamp that keeps a second set-up from reinstalling anything."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MAKE = shutil.which("make")
pytestmark = pytest.mark.skipif(MAKE is None, reason="make is not installed")


def make(*args, path=None):
    # Not the settings of a make that may be running these tests (make test).
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MAKELEVEL", "MFLAGS")}
    if path is not None:
        env["PATH"] = path
    return subprocess.run(
        [MAKE, "--no-print-directory", "-C", str(ROOT), *args], capture_output=True, text=True, env=env
    )


def test_every_target_says_what_it_runs(tmp_path):
    venv = tmp_path / "venv"
    r = make("-n", f"VENV={venv}", "ARGS=--dry-run", "run", "test", "report", "lock", "clean")
    assert r.returncode == 0, r.stderr
    for command in (
        "-m venv",
        "install --quiet -r requirements/lock.txt",
        "install --quiet --no-deps -e .",
        f"{venv}/bin/snakemake --cores 2 --dry-run",
        f"{venv}/bin/python -m pytest --dry-run",
        f"{venv}/bin/snakemake --report results/report.html",
        "uv pip compile pyproject.toml --extra test",
        f"rm -rf results .snakemake {venv}",
    ):
        assert command in r.stdout, command
    assert not venv.exists()


def test_too_old_or_missing_python_stops_with_one_clear_line(tmp_path):
    venv = tmp_path / "venv"
    old = tmp_path / "python3.9"  # answers as Python 3.9 does: its version, and False to the check
    old.write_text('#!/bin/sh\nif [ "$1" = --version ]; then echo "Python 3.9.18"; exit 0; fi\nexit 1\n')
    old.chmod(0o755)
    for python, message in (
        ("false", "PYTHON=false is not Python >= 3.11"),
        (str(old), f"PYTHON={old} is not Python >= 3.11 (Python 3.9.18)"),
    ):
        r = make(f"VENV={venv}", f"PYTHON={python}", "setup")
        assert r.returncode != 0 and message in r.stderr, r.stderr
    empty = tmp_path / "bin"
    empty.mkdir()
    r = make(f"VENV={venv}", "setup", path=str(empty))  # no Python at all on PATH
    assert r.returncode != 0 and "error: no Python >= 3.11 on PATH" in r.stderr, r.stderr
    assert not venv.exists()


def test_second_setup_installs_nothing(tmp_path):
    venv = tmp_path / "venv"
    (venv / "bin").mkdir(parents=True)
    (venv / "bin" / "python").symlink_to(sys.executable)
    first = make("-n", f"VENV={venv}", "setup").stdout
    assert "pip --disable-pip-version-check install" in first and "-m venv" not in first
    stamp = re.search(r"touch (\S+/\.installed-\d+)", first).group(1)
    Path(stamp).touch()  # what the first set-up leaves
    second = make("-n", f"VENV={venv}", "setup").stdout
    assert "-m pip" not in second and "is ready" in second
