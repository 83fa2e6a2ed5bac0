"""Wall time of the default workflow: ``snakemake --cores 2`` on the shipped config, from scratch.

Runs in a temporary copy of the workflow (the project's results/ is left alone), so it includes
Python start-up and numba's first compile in each job. Prints the time of each run and the median.

Run:  python benchmarks/bench_workflow.py [--repeat N] [--cores N]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def run_once(cores: int) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        shutil.copy(ROOT / "Snakefile", work)
        for folder in ("workflow", "config", "data", "profiles"):
            shutil.copytree(ROOT / folder, work / folder)
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "snakemake", "--cores", str(cores), "--quiet"], cwd=work, check=True,
                       capture_output=True)  # fmt: skip
        elapsed = time.perf_counter() - t0
        jobs = len(list((work / "results" / "logs").rglob("*.log")))
    print(f"snakemake --cores {cores}: {elapsed:.1f} s for {jobs} jobs", flush=True)
    return elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--cores", type=int, default=2)
    args = parser.parse_args()
    times = [run_once(args.cores) for _ in range(args.repeat)]
    print(f"median of {len(times)}: {statistics.median(times):.1f} s")


if __name__ == "__main__":
    main()
