"""A small end-to-end Snakemake run (the .test configuration: two studies, a short grid),
checked tables and report, and the workflow's lint."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml
from conftest import workflow_copy

from gearpipe.classify import ATTRACTOR_CLASSES, IMPACT_CLASSES, STEADY_STATE_CLASSES
from gearpipe.tables import read_metadata

ROOT = Path(__file__).resolve().parents[1]

#: The small configuration that the tests and `snakemake --lint` share (as the
#: snakemake-workflows catalogue runs a workflow's .test folder).
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"
CONFIG = yaml.safe_load(TEST_CONFIG.read_text())


def snakemake(workdir, *args):
    return subprocess.run([sys.executable, "-m", "snakemake", *args], cwd=workdir, capture_output=True, text=True)


@pytest.fixture(scope="module")
def workflow_run(tmp_path_factory):
    work = workflow_copy(tmp_path_factory.mktemp("wf"), TEST_CONFIG.read_text())
    r = snakemake(work, "--cores", "2", "--quiet")
    assert r.returncode == 0, r.stdout + r.stderr
    return work


@pytest.mark.slow
def test_tables_of_every_stage(workflow_run):
    results = workflow_run / "results"
    for study, cases in (("mean_load", ["Tp-0.2", "Tp-2"]), ("mesh_damping", ["Tp-0.2_xi-0.03", "Tp-0.2_xi-0.12"])):
        m = pd.read_parquet(results / study / "map.parquet")
        assert sorted(m["case"].unique()) == cases
        assert len(m) == len(cases) * 3 * 5  # directions × frequencies
        assert set(m["impact"]) <= set(IMPACT_CLASSES) and m["rms"].notna().all()
        assert set(m["steady_state"]) <= set(STEADY_STATE_CLASSES) and set(m["attractor"]) <= set(ATTRACTOR_CLASSES)
        for case in cases:
            sweep = pd.read_parquet(results / study / "sweeps" / f"{case}.parquet")
            assert list(sweep.columns[:8]) == ["omega", "direction", "rms", "mean", "min", "max", "impact", "period"]
            assert set(CONFIG["baseline"]) <= set(sweep.columns)
    # The two xi cases differ only in xi, which the table carries as a column.
    m = pd.read_parquet(results / "mesh_damping" / "map.parquet")
    assert sorted(m["xi"].unique()) == [0.03, 0.12]
    meta = read_metadata(results / "mean_load" / "map.parquet")
    assert meta["table"] == "map" and meta["parameters"]["varied"] == ["Tp"]
    time = pd.read_parquet(results / "details" / "light" / "time.parquet")
    assert sorted(time["omega"].unique()) == [0.95, 1.0]
    assert len(time) == 2 * 16 * 64
    figures = sorted(p.relative_to(results).as_posix() for p in results.rglob("*.png"))
    assert figures == [
        "details/light/steady_state_omega-0.95.png",
        "details/light/steady_state_omega-1.png",
        "details/light/time_histories.png",
        "figures/dead_zone.png",
        "mean_load/dynamic_factor.png",
        "mean_load/frequency_response.png",
        "mean_load/impact_map.png",
        "mean_load/order_map.png",
        "mean_load/order_tracking.png",
        "mean_load/stability/Tp-0.2.png",
        "mean_load/stability/Tp-2.png",
        "mean_load/steady_state_map.png",
        "mesh_damping/dynamic_factor.png",
        "mesh_damping/frequency_response.png",
        "mesh_damping/impact_map.png",
        "mesh_damping/order_map.png",
        "mesh_damping/order_tracking.png",
        "mesh_damping/steady_state_map.png",
    ]
    # One log per job, in a folder per rule, named by the wildcards; the sweep jobs log their
    # progress there, and every job its timing (what benchmarks/bench_workflow.py sums).
    logs = sorted(p.relative_to(results / "logs").as_posix() for p in (results / "logs").rglob("*.log"))
    assert logs == sorted(
        [
            f"{rule}/{s}/{c}.log"
            for rule, s, c in (
                ("sweep_and_continuation", "mean_load", "Tp-0.2"),  # a study with continuation
                ("sweep_and_continuation", "mean_load", "Tp-2"),
                ("sweep", "mesh_damping", "Tp-0.2_xi-0.03"),
                ("sweep", "mesh_damping", "Tp-0.2_xi-0.12"),
            )
        ]
        + [
            "details/light.log",
            "dead_zone_figure/dead_zone.log",
            "stability_figures/mean_load.log",
            "study_figures/mean_load.log",
            "study_figures/mesh_damping.log",
            "compile_kernels/compile_kernels.log",
        ]
    )
    for log in (results / "logs").rglob("*.log"):
        assert re.search(r"\[gearpipe\] timing: \S+ wall [0-9.]+ s, cpu [0-9.]+ s", log.read_text()), log
    assert "done in" in (results / "logs" / "sweep_and_continuation" / "mean_load" / "Tp-2.log").read_text()
    # mesh_damping's xi = 0.03 case is mean_load's Tp = 0.2 (the baseline xi): its job copied
    # those tables under its own names instead of sweeping again.
    log = (results / "logs" / "sweep" / "mesh_damping" / "Tp-0.2_xi-0.03.log").read_text()
    assert "the tables of mean_load/Tp-0.2, the same case" in log and "done in" not in log
    for folder in ("sweeps", "poincare", "orders"):
        copy = results / "mesh_damping" / folder / "Tp-0.2_xi-0.03.parquet"
        pd.testing.assert_frame_equal(
            pd.read_parquet(copy), pd.read_parquet(results / "mean_load" / folder / "Tp-0.2.parquet")
        )
        meta = read_metadata(copy)
        assert (meta["parameters"]["study"], meta["parameters"]["varied"]) == ("mesh_damping", {"Tp": 0.2, "xi": 0.03})
        assert list(meta["input_paths"].values()) == [f"../../mean_load/{folder}/Tp-0.2.parquet"]
    branches = pd.read_parquet(results / "mean_load" / "continuation" / "Tp-2.parquet")
    assert {"branch", "period", "omega", "rms", "floquet_max", "stable", "bifurcation"} <= set(branches)
    assert branches["omega"].between(0.8, 1.2).all() and branches["stable"].any()  # one step past the ends at most


@pytest.mark.slow
def test_rerun_has_nothing_to_do_and_report_has_every_figure(workflow_run):
    r = snakemake(workflow_run, "-n", "--cores", "1")
    assert r.returncode == 0 and "Nothing to be done" in r.stdout + r.stderr
    r = snakemake(workflow_run, "--report", "report.html")
    assert r.returncode == 0, r.stderr
    html = (workflow_run / "report.html").read_text(errors="replace")
    for name in (
        "frequency_response.png",
        "steady_state_map.png",
        "impact_map.png",
        "time_histories.png",
        "dead_zone.png",
        "steady_state_omega-0.95.png",
        "order_tracking.png",
        "order_map.png",
        "dynamic_factor.png",
    ):
        assert name in html
    for caption in (
        "Frequency response of study",
        "Steady-state map of study",
        "Impact map of study",
        "Dead-zone restoring function",
        "Steady state of a detail of the config",
        "frequency response of the case",
        "Order tracking of study",
        "Order colour map",
        "Dynamic factor of study",
    ):
        assert caption in html, caption


@pytest.mark.slow
def test_detail_frequency_needing_seven_digits_reaches_the_cli_intact(tmp_path):
    # Reference: the grid itself. 1.0000125 is a grid point; printed with %g (6 digits) it
    # would be 1.00001, which is no grid point, and the detail job would find no Poincaré point.
    work = tmp_path
    shutil.copy(ROOT / "Snakefile", work)
    shutil.copytree(ROOT / "workflow", work / "workflow")
    (work / "config").mkdir()
    config = {
        **CONFIG,
        "grid": {"start": 1.0, "stop": 1.000025, "step": 0.0000125},
        "solver": {"steps_per_period": 32, "transient_periods": 10, "record_periods": 8, "max_period": 4},
        "studies": {"mean_load": {"vary": {"Tp": [2.0]}}},
        "details": {"d": {"study": "mean_load", "case": {"Tp": 2.0}, "omega": [1.0000125]}},
    }
    (work / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    figure = "results/details/d/steady_state_omega-1.0000125.png"
    r = snakemake(work, "-n")
    assert r.returncode == 0 and figure in r.stdout, r.stdout + r.stderr  # the name the default target asks for
    r = snakemake(work, figure, "--cores", "2")
    assert r.returncode == 0, r.stderr[-2000:]
    time = pd.read_parquet(work / "results" / "details" / "d" / "time.parquet")
    assert list(time["omega"].unique()) == [1.0000125]


def planned_jobs(output: str) -> dict[str, int]:
    """Job counts per rule from the 'Job stats' table of a dry run."""
    stats = output[output.index("Job stats:") :].splitlines()
    return {m.group(1): int(m.group(2)) for m in map(re.compile(r"^(\S+)\s+(\d+)$").match, stats[1:]) if m}


def test_configfile_merges_into_the_default_and_run_studies_keeps_only_ones_own(tmp_path):
    # Reference: Snakemake's documented merge of --configfile into the Snakefile's configfile,
    # and the config's own case list: the default config has 70 cases (62, flank_asymmetry's 4
    # and exact_flank_asymmetry's 4), this file adds 3; the five load cases of the baseline hypoid
    # by geometry (T125sym shares T125's tables) are planned as one tca job per torque and flank
    # upstream of their five condense jobs, with their two figures.
    work = tmp_path
    shutil.copy(ROOT / "Snakefile", work)
    shutil.copytree(ROOT / "workflow", work / "workflow")
    shutil.copytree(ROOT / "config", work / "config")
    (work / "data").symlink_to(ROOT / "data")
    mine = {
        "studies": {"second_harmonic_te": {"vary": {"ea_2": [0.0, 0.1, 0.2]}}},
        "details": {"mine": {"study": "second_harmonic_te", "case": {"ea_2": 0.1}, "omega": [1.0]}},
    }
    (work / "mine.yaml").write_text(yaml.safe_dump(mine))
    merged = planned_jobs(snakemake(work, "-n", "--configfile", "mine.yaml").stdout)
    assert merged["sweep"] + merged["sweep_and_continuation"] == 70 + 3 and merged["sweep_and_continuation"] == 10
    # one job per details entry: the default's three (one of a case, two of four cases each) and mine
    details = sorted(rule for rule in merged if rule.startswith("details_"))
    assert details == [
        "details_exact_damping",
        "details_exact_loads",
        "details_light_load_time_histories",
        "details_mine",
    ]
    assert merged["condense"] == 5 and all(merged[r] == 1 for r in details)
    assert (
        merged["tca"] == 4 * 2 and merged["contact_pattern_figure"] == 1 and merged["tca_mesh_parameters_figure"] == 1
    )
    (work / "mine.yaml").write_text(yaml.safe_dump({**mine, "run_studies": ["second_harmonic_te"]}))
    r = snakemake(work, "-n", "--configfile", "mine.yaml")
    assert r.returncode == 0, r.stderr
    # the study's map table and all its figures are one job, the detail's tables and figures
    # another; one job compiles the kernels for the sweeps
    assert planned_jobs(r.stdout) == {
        "compile_kernels": 1,
        "sweep": 3,
        "details_mine": 1,
        "study_figures": 1,
        "dead_zone_figure": 1,
        "all": 1,
        "total": 8,
    }


#: The one lint the workflow keeps, by design: its jobs run the interpreter that runs Snakemake
#: (common.smk puts its folder first on PATH), whose environment requirements/lock.txt pins, so
#: the rules name no conda environment or container.
ACCEPTED_LINT = "Specify a conda environment or container for each rule."


@pytest.mark.parametrize("which", ["default config", ".test config"])
def test_lint_reports_only_the_accepted_lint(which, tmp_path):
    # Reference: Snakemake's own linter (as the snakemake-workflows catalogue runs it on
    # .test), which prints one "* message:" line per lint. The accepted lint is reported for
    # every rule, so an empty list means the linter did not run over the rules.
    work = ROOT if which == "default config" else workflow_copy(tmp_path, TEST_CONFIG.read_text())
    r = snakemake(work, "--lint")
    out = r.stdout + r.stderr
    lints = re.findall(r"^\s*\* (.+?):?$", out, re.MULTILINE)
    assert lints, out
    assert set(lints) == {ACCEPTED_LINT}, out


def test_figures_in_one_process_are_those_drawn_one_by_one_and_a_failure_leaves_none(tmp_path):
    # Reference: the same figures drawn by separate 'gearpipe figure' processes (the PNG bytes
    # carry no date, so equal drawings are equal files).
    from gearpipe.cli import main

    def run(*argv):
        return subprocess.run([sys.executable, "-m", "gearpipe", *argv], cwd=tmp_path, capture_output=True, text=True)

    assert run("figure", "dead-zone", "--out", "alone.png").returncode == 0
    r = run("figures", "dead-zone --out 'one of two.png'", "dead-zone --out two.png")
    assert r.returncode == 0 and "timing: figures" in r.stderr, r.stderr
    alone = (tmp_path / "alone.png").read_bytes()
    assert (tmp_path / "one of two.png").read_bytes() == alone and (tmp_path / "two.png").read_bytes() == alone
    # The second figure has no map table: the first, drawn already, is removed, and the error is one line.
    first, missing = tmp_path / "first.png", tmp_path / "none.parquet"
    assert main(["figures", f"dead-zone --out {first}", f"impact-map {missing} --out x.png"]) == 2
    assert not first.exists() and not (tmp_path / "x.png").exists()


def test_a_batch_writes_what_its_commands_write_alone_and_a_failure_leaves_nothing(tmp_path):
    # Reference: the same commands run one by one (`gearpipe map`, then `gearpipe figure`); the
    # one-process job (`gearpipe batch`) must write the same files, and remove them all when one
    # of its commands fails.
    from gearpipe.cli import main

    c = yaml.safe_load((ROOT / ".test" / "config" / "config.yaml").read_text())
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(c))
    case = ["--config", str(tmp_path / "c.yaml"), "--study", "mean_load", "--case", "Tp-2"]
    sweep, poincare = str(tmp_path / "s.parquet"), str(tmp_path / "p.parquet")
    assert main(["sweep", *case, "--out", sweep, "--poincare", poincare]) == 0
    alone, both = tmp_path / "alone", tmp_path / "both"
    alone.mkdir(), both.mkdir()
    assert main(["map", sweep, "--out", str(alone / "map.parquet")]) == 0
    assert main(["figure", "impact-map", str(alone / "map.parquet"), "--out", str(alone / "impact.png")]) == 0
    lines = [
        f"map {sweep} --out {both / 'map.parquet'}",
        f"figure impact-map {both / 'map.parquet'} --out {both / 'impact.png'}",
    ]
    assert main(["batch", *lines]) == 0
    pd.testing.assert_frame_equal(pd.read_parquet(both / "map.parquet"), pd.read_parquet(alone / "map.parquet"))
    assert (both / "impact.png").read_bytes() == (alone / "impact.png").read_bytes()
    # A figure that cannot be drawn (no such table) leaves neither the map nor any figure.
    (both / "map.parquet").unlink(), (both / "impact.png").unlink()
    bad = f"figure impact-map {tmp_path / 'none.parquet'} --out {both / 'x.png'}"
    assert main(["batch", *lines, bad]) == 2
    assert list(both.iterdir()) == []
    # A malformed line is argparse's usage error, and leaves nothing behind either.
    with pytest.raises(SystemExit) as exit_:  # argparse's usage error, status 2
        main(["batch", *lines, "map --no-such-option"])
    assert exit_.value.code == 2 and list(both.iterdir()) == []


def test_a_batch_parses_every_line_before_running_any(monkeypatch):
    # Reference: a counter on the figure command. A batch whose last line is malformed must stop
    # at argparse's usage error before drawing the figure of its first line.
    import gearpipe.cli as cli

    drawn = []
    monkeypatch.setattr(cli, "cmd_figure", lambda args: drawn.append(args.out))
    with pytest.raises(SystemExit):
        cli.main(["batch", "figure dead-zone --out never.png", "map --no-such-option"])
    assert drawn == []
    assert cli.main(["batch", "figure dead-zone --out a.png", "figure dead-zone --out b.png"]) == 0
    assert drawn == ["a.png", "b.png"]  # the counter does see figures that run
