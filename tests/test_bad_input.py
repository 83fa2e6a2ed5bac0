"""Bad input of the kinds real files have (exports from other programs, merges, typos): a clear
one-line error and nothing written, never a silent wrong or stale result; and two writers of one
file never destroy each other's work."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from gearpipe import sample_data as sd
from gearpipe.errors import GearpipeError
from test_config_and_cli import gearpipe, small_config

ROOT = Path(__file__).resolve().parents[1]


def one_line_error(r, start: str, message: str) -> str:
    """The single stderr line of a failed gearpipe call, checked to start and contain as given."""
    assert r.returncode == 2, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"gearpipe: {start}"), r.stderr
    assert message in lines[0], lines[0]
    return lines[0]


def workdir(path: Path, config: dict | str) -> Path:
    """A copy of the workflow in ``path`` with ``config`` (a dict, or YAML text as is)."""
    path.mkdir(parents=True, exist_ok=True)
    shutil.copy(ROOT / "Snakefile", path)
    shutil.copytree(ROOT / "workflow", path / "workflow")
    shutil.copytree(ROOT / "profiles", path / "profiles")
    (path / "config").mkdir()
    (path / "config" / "config.yaml").write_text(config if isinstance(config, str) else yaml.safe_dump(config))
    return path


def snakemake(path, *args):
    return subprocess.run([sys.executable, "-m", "snakemake", *args], cwd=path, capture_output=True, text=True)


# ---- class 1: duplicate keys ----------------------------------------------------------------

SMALL = yaml.safe_dump(small_config(), sort_keys=False)
DUPLICATES = [
    # a second xi: in baseline, as a hand edit leaves it
    (SMALL.replace("  xi: 0.03\n", "  xi: 0.03\n  xi: 0.06\n"), "duplicate key 'xi'"),
    # a second grid: block, as a merge leaves it
    (SMALL + "grid:\n  start: 0.5\n  stop: 0.6\n  step: 0.025\n", "duplicate key 'grid'"),
    # in a flow mapping on one line
    (SMALL.replace("grid:\n", "grid: {step: 0.05, step: 0.1}\nx_grid:\n"), "duplicate key 'step'"),
]


@pytest.mark.parametrize("text, message", DUPLICATES, ids=["baseline.xi", "grid block", "flow mapping"])
def test_duplicate_yaml_key_is_refused_with_key_and_line(tmp_path, text, message):
    cfg = tmp_path / "dup.yaml"
    cfg.write_text(text)
    line = one_line_error(gearpipe("cases", "--config", cfg), f"{cfg}: line ", message)
    # The line named is the one with the second key.
    n = int(line.split("line ")[1].split(":")[0])
    assert message.split("'")[1] + ":" in text.splitlines()[n - 1].replace(" ", "")


def test_yaml_merge_key_override_is_not_a_duplicate(tmp_path):
    c = small_config()
    text = yaml.safe_dump(c, sort_keys=False).replace("grid:\n", "grid: &g\n")
    text += "x_studies_grid:\n  <<: *g\n  step: 0.025\n"  # overriding a merged key is allowed YAML
    from gearpipe.config import read_yaml

    (tmp_path / "m.yaml").write_text(text)
    assert read_yaml(tmp_path / "m.yaml")["x_studies_grid"] == {"start": 0.5, "stop": 0.6, "step": 0.025}


def test_duplicate_json_key_in_spec_and_pair_is_refused(tmp_path):
    r = gearpipe("cases", "--config", _write(tmp_path / "c.yaml", SMALL), "--json")
    spec = r.stdout.splitlines()[0].split("\t")[2]
    assert json.loads(spec)["parameters"]["xi"] == 0.03
    dup = spec.replace('"xi":0.03', '"xi":0.03,"xi":0.06')
    out = tmp_path / "s.parquet"
    r = gearpipe("sweep", "--spec", dup, "--out", out, "--poincare", tmp_path / "p.parquet")
    one_line_error(r, "case spec", "duplicate key 'xi'")
    pair = sd.involute_pair_json().replace('"backlash":', '"backlash": 1.0, "backlash":', 1)
    r = gearpipe("condense", "x.csv", "--pair", pair, "--out", out, "--groups", tmp_path / "g.parquet")
    one_line_error(r, "--pair", "duplicate key 'backlash'")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"]


def test_snakemake_refuses_duplicate_key_in_its_config(tmp_path):
    work = workdir(tmp_path, DUPLICATES[0][0])
    r = snakemake(work, "-n", "--cores", "1")
    out = r.stdout + r.stderr
    assert r.returncode != 0 and "config/config.yaml: line 4: duplicate key 'xi'" in out, out


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


# ---- class 2: harmonics beyond what the coefficient table resolves --------------------------


def test_aliased_harmonic_is_refused_with_the_limit(tmp_path):
    import numpy as np

    from gearpipe.eom import GearPairParameters, eq6a_coefficients
    from gearpipe.mesh import HarmonicMeshModel
    from gearpipe.sweep import FrequencyGrid, SolverOptions, frequency_response

    # Why: on the 64 table phases of 32 steps per period, ka_1000 is indistinguishable from ka_24.
    theta = np.pi * np.arange(64) / 32
    pair = GearPairParameters(2.0, 0.03, 0.75)
    high, low = (eq6a_coefficients(HarmonicMeshModel.from_parameters({k: 0.1}), pair, theta) for k in ("ka_1000", "ka_24"))
    np.testing.assert_allclose(high.stiffness, low.stiffness, atol=1e-12)
    c = small_config()
    c["baseline"]["ka_1000"] = 0.01
    cfg = _write(tmp_path / "c.yaml", yaml.safe_dump(c))
    one_line_error(gearpipe("cases", "--config", cfg), f"{cfg}: studies.mean_load case Tp-0.2: ka_1000: ",
                   "needs steps_per_period ≥ 4000 (4 RK4 steps per period of the harmonic), got 32, "
                   "and the coefficient table of 64 mesh phases would alias it onto harmonic 24")
    # The solver itself refuses too (a hand-written --spec never passes through the config).
    options = SolverOptions(steps_per_period=32, transient_periods=2, record_periods=8, max_period=4)
    with pytest.raises(GearpipeError, match="ka_9: harmonic 9 needs steps_per_period ≥ 36"):
        frequency_response(HarmonicMeshModel.from_parameters({"ka_1": 0.1, "ka_9": 1e-3}), pair, FrequencyGrid(1, 1, 1), options)
    frequency_response(HarmonicMeshModel.from_parameters({"ka_8": 0.1}), pair, FrequencyGrid(1, 1, 1), options)  # at the limit


def test_exact_study_harmonic_truncation_beyond_the_table_is_refused(tmp_path):
    c = small_config()
    c["studies"]["ex"] = {"model": "exact", "vary": {"load_case": ["T125"], "mesh": ["harmonic_8", "harmonic_12"]}}
    cfg = _write(tmp_path / "c.yaml", yaml.safe_dump(c))
    one_line_error(gearpipe("cases", "--config", cfg), f"{cfg}: studies.ex.vary.mesh: harmonic_12: ",
                   "harmonic 12 needs steps_per_period ≥ 48")


# ---- class 4: an input that disappears ------------------------------------------------------


def test_missing_load_case_fails_whatever_is_in_results(tmp_path):
    c = small_config()
    c["exact"]["load_cases"] = {"T125": "data/T125.csv"}
    work = workdir(tmp_path, c)
    (work / "data").mkdir()
    shutil.copy(ROOT / "data" / "hypoid" / "T125.csv", work / "data")
    target = "results/exact/condensed/T125.parquet"
    assert snakemake(work, "--cores", "1", target).returncode == 0
    (work / "data" / "T125.csv").unlink()
    for args in (["-n"], []):
        r = snakemake(work, "--cores", "1", *args, target)
        out = r.stdout + r.stderr
        assert r.returncode != 0 and "config: exact.load_cases.T125: no such file data/T125.csv" in out, out
