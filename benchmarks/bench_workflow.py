"""Wall time of the workflow from scratch, with a breakdown per rule and the start-up of each job.

Runs ``snakemake --cores N`` in a temporary copy of the workflow (the project's results/ is left
alone), so it includes Python start-up and numba's first compile in each job. Prints:

* the start-up of each gearpipe subcommand, measured in this process run before the workflow:
  the wall and CPU time of a job that does (almost) nothing, run with one BLAS thread as
  Snakemake runs a job, e.g. a sweep of one frequency with
  few periods, next to a bare ``python -c pass``; the machines are shared, so medians of
  ``--startup-repeat`` runs, and CPU times, which other users' load inflates less than wall;
* the workflow's wall time, once from scratch with numba's cache empty (a fresh clone) and once
  again with the kernels compiled (a rerun: results removed, the cache kept), and, per rule,
  its jobs, their total and median wall time (from Snakemake's metadata) and CPU time (from the
  ``timing`` line each gearpipe command writes to its log), and the share of the jobs' CPU
  time that is start-up (jobs × start-up CPU).

``--ref REF`` also measures the start-up of gearpipe at git commit REF (its package folder,
extracted to a temporary folder, first on PYTHONPATH), so that two versions are compared back to
back in one run.

Run:  python benchmarks/bench_workflow.py [--repeat N] [--cores N] [--config FILE] [--startup-only] [--no-rerun]
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from gearpipe.cli import TINY_CONFIG

ROOT = Path(__file__).resolve().parents[1]
TIMING = re.compile(r"\[gearpipe\] timing: (\S+) wall ([0-9.]+) s, cpu ([0-9.]+) s")


def _cpu_of_children() -> float:
    t = os.times()
    return t.children_user + t.children_system


def timed(cmd, cwd, env=None) -> tuple[float, float] | None:
    """Wall and CPU time [s] of one subprocess run of ``cmd``; None if it fails (a subcommand
    that an older version does not have), with its last line of error printed."""
    c0, t0 = _cpu_of_children(), time.perf_counter()
    r = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    wall, cpu = time.perf_counter() - t0, _cpu_of_children() - c0
    if r.returncode != 0:
        print(f"  ({' '.join(map(str, cmd[:4]))} ... failed: {(r.stderr.strip().splitlines() or [''])[-1]})")
        return None
    return wall, cpu


def startup(source: Path, repeat: int) -> dict[str, tuple[float, float]]:
    """Median wall and CPU time [s] of near-empty runs of each subcommand, with the gearpipe
    package of ``source`` (a checkout's root folder)."""
    import yaml

    # As Snakemake runs a job of one thread: it sets the thread count of the BLAS and OpenMP
    # libraries, whose idle threads otherwise add about 0.2 s of CPU to numpy's import.
    one_thread = dict.fromkeys(("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"), "1")
    env = {**os.environ, **one_thread, "PYTHONPATH": str(source)}
    py = [sys.executable]
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        (work / "config.yaml").write_text(yaml.safe_dump(TINY_CONFIG))
        gp = [*py, "-m", "gearpipe"]
        pair = json.dumps(yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["exact"]["gear_pair"])
        spec = (
            subprocess.run(
                [*gp, "cases", "--config", "config.yaml", "--json"],
                cwd=work,
                env=env,
                check=True,
                capture_output=True,
                text=True,
            )
            .stdout.split("\t")[2]
            .strip()
        )
        commands = {
            "python -c pass": [*py, "-c", "pass"],
            "compile (warm cache)": [*gp, "compile"],
            "gearpipe --version": [*gp, "--version"],
            "sweep (1 frequency)": [*gp, "sweep", "--spec", spec, "--out", "s.parquet", "--poincare", "p.parquet"],
            "map (1 table)": [*gp, "map", "s.parquet", "--out", "m.parquet"],
            "detail (1 frequency)": [
                *gp,
                "detail",
                "--spec",
                spec,
                "--poincare",
                "p.parquet",
                "--omega",
                "1.0",
                "--out-time",
                "t.parquet",
                "--out-spectrum",
                "f.parquet",
            ],
            "figure dead-zone": [*gp, "figure", "dead-zone", "--out", "d.png"],
            "condense (T125)": [
                *gp,
                "condense",
                str(ROOT / "data" / "hypoid" / "T125_drive.csv"),
                "--pair",
                pair,
                "--out",
                "c.parquet",
                "--groups",
                "g.parquet",
            ],  # --pair JSON, as the workflow runs it
        }
        times = {}
        for name, cmd in commands.items():
            if timed(cmd, work, env) is None:  # the first run warms numba's cache
                continue
            runs = [timed(cmd, work, env) for _ in range(repeat)]
            times[name] = (statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs))
    return times


def print_startup(times, label: str) -> None:
    print(f"start-up of a near-empty job ({label}): median wall, median CPU [s]")
    for name, (wall, cpu) in times.items():
        print(f"  {name:24s} {wall:6.2f} {cpu:6.2f}")


def workflow_copy(work: Path, config: Path | None) -> None:
    shutil.copy(ROOT / "Snakefile", work)
    for folder in ("workflow", "config", "data", "profiles"):
        shutil.copytree(ROOT / folder, work / folder)
    if config is not None:
        shutil.copy(config, work / "config" / "config.yaml")


def jobs_of(work: Path) -> list[dict]:
    """One record per job (rule, wall, CPU) from Snakemake's metadata and the jobs' logs."""
    jobs = {}
    for f in (work / ".snakemake" / "metadata").iterdir():
        m = json.loads(f.read_text())
        jobs[(m["rule"], m["job_hash"])] = m  # one record per output file: keep one per job
    out = []
    for (rule, _), m in jobs.items():
        cpu = None
        for log in m.get("log") or []:
            hits = TIMING.findall((work / log).read_text(errors="replace")) if (work / log).is_file() else []
            cpu = sum(float(h[2]) for h in hits) if hits else cpu
        out.append(
            {
                "rule": rule,
                "wall": m["endtime"] - m["starttime"],
                "cpu": cpu,
                "start": m["starttime"],
                "end": m["endtime"],
            }
        )
    return out


#: The subcommand whose near-empty run is the start-up of a rule's jobs.
STARTUP_OF = {
    "compile_kernels": "compile (warm cache)",
    "sweep": "sweep (1 frequency)",
    "details": "detail (1 frequency)",
    "condense": "condense (T125)",
    "sweep_and_continuation": "sweep (1 frequency)",
    "tca": "condense (T125)",
}


#: Rules defined one per details entry or study (workflow/rules/details.smk, stability.smk): summed
#: under this prefix.
PER_ITEM_RULES = ("details", "stability_figures")


def rule_group(rule: str) -> str:
    return next((p for p in PER_ITEM_RULES if rule.startswith(p + "_")), rule)


def print_breakdown(jobs, startup_times=None) -> None:
    by_rule = collections.defaultdict(list)
    for j in jobs:
        by_rule[rule_group(j["rule"])].append(j)
    print(
        f"{'rule':30s} {'jobs':>4s} {'wall total':>10s} {'median':>7s} "
        f"{'cpu total':>9s} {'median':>7s} {'start-up cpu':>12s}"
    )
    for rule, js in sorted(by_rule.items(), key=lambda kv: -sum(j["wall"] for j in kv[1])):
        walls = [j["wall"] for j in js]
        cpus = [j["cpu"] for j in js if j["cpu"] is not None]
        cpu_text = f"{sum(cpus):9.1f} {statistics.median(cpus):7.2f}" if cpus else f"{'-':>9s} {'-':>7s}"
        share = ""
        if startup_times and cpus:
            name = STARTUP_OF.get(rule, "figure dead-zone")
            if name in startup_times:
                share = f"{min(1.0, len(js) * startup_times[name][1] / sum(cpus)):11.0%}"
        print(f"{rule:30s} {len(js):4d} {sum(walls):10.1f} {statistics.median(walls):7.2f} {cpu_text} {share:>12s}")
    cpus = [j["cpu"] for j in jobs if j["cpu"] is not None]
    print(
        f"{'all jobs':30s} {len(jobs):4d} {sum(j['wall'] for j in jobs):10.1f} {'':7s} "
        f"{sum(cpus) if cpus else float('nan'):9.1f}"
    )


def run_once(cores: int, config: Path | None, startup_times=None, extra=(), cache: Path | None = None) -> float:
    """One workflow run from scratch in a temporary copy; numba's cache in ``cache`` (kept, so
    that a second run finds the kernels compiled: a rerun), or an empty one of its own (a fresh
    clone has no compiled kernels)."""
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        workflow_copy(work, config)
        env = {**os.environ, "NUMBA_CACHE_DIR": str(cache or work / "numba-cache")}
        c0, t0 = _cpu_of_children(), time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "snakemake", "--cores", str(cores), "--quiet", *extra],
            cwd=work,
            check=True,
            capture_output=True,
            env=env,
        )
        elapsed, cpu = time.perf_counter() - t0, _cpu_of_children() - c0
        jobs = jobs_of(work)
    jobs_cpu = sum(j["cpu"] for j in jobs if j["cpu"] is not None)
    print(
        f"snakemake --cores {cores} {' '.join(extra)}: {elapsed:.1f} "
        f"s wall, {cpu:.1f} s CPU (Snakemake and its jobs) for "
        f"{len(jobs)} jobs, of which {cpu - jobs_cpu:.1f} s CPU outside the jobs' gearpipe processes (Snakemake, its "
        f"scheduler, shells)",
        flush=True,
    )
    print_breakdown(jobs, startup_times)
    return elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1, help="workflow runs (default 1)")
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument(
        "--config", type=Path, help="config to run instead of config/config.yaml (e.g. .test/config/config.yaml)"
    )
    parser.add_argument("--startup-repeat", type=int, default=3, help="runs of each near-empty job (default 3)")
    parser.add_argument("--startup-only", action="store_true", help="measure the start-up only, no workflow run")
    parser.add_argument("--no-startup", action="store_true", help="run the workflow only")
    parser.add_argument("--no-rerun", action="store_true", help="only the first run, not the rerun after it")
    parser.add_argument(
        "--scheduler", choices=["ilp", "greedy"], help="Snakemake's job scheduler (default: the profile's)"
    )
    parser.add_argument(
        "--ref", action="append", default=[], help="also measure the start-up of gearpipe at this git commit"
    )
    args = parser.parse_args()
    startup_times = None if args.no_startup else startup(ROOT, args.startup_repeat)
    if startup_times:
        print_startup(startup_times, "this checkout")
    for ref in args.ref:
        with tempfile.TemporaryDirectory() as tmp:
            archive = subprocess.run(
                ["git", "archive", ref, "gearpipe"], cwd=ROOT, check=True, capture_output=True
            ).stdout
            subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
            times = startup(Path(tmp), args.startup_repeat)
        print_startup(times, f"git {ref}")
        for name, (_, cpu) in times.items():
            if name in startup_times:
                print(f"  {name:24s} CPU ratio this checkout / {ref}: {startup_times[name][1] / cpu:5.2f}")
    if args.startup_only:
        return
    extra = ["--scheduler", args.scheduler] if args.scheduler else []
    first, rerun = [], []
    for _ in range(args.repeat):
        with tempfile.TemporaryDirectory() as cache:
            print("== first run (numba's cache empty, as on a fresh clone)", flush=True)
            first.append(run_once(args.cores, args.config, startup_times, extra, Path(cache)))
            if not args.no_rerun:
                print("== rerun (results removed, kernels already compiled)", flush=True)
                rerun.append(run_once(args.cores, args.config, startup_times, extra, Path(cache)))
    print(f"first run, median of {len(first)}: {statistics.median(first):.1f} s")
    if rerun:
        print(f"rerun, median of {len(rerun)}: {statistics.median(rerun):.1f} s")


if __name__ == "__main__":
    main()
