# Snakemake reads this workflow profile on every run of this workflow (from this folder).
# After a run is killed hard, running it again must just work:
# - its unfinished jobs are marked incomplete: rerun them instead of stopping;
# - its lock stays behind: Snakemake then refuses to start, and `snakemake --unlock` (after
#   making sure no other run is still going in this folder) removes it. The lock stays on, so
#   two runs in one folder never overwrite each other's results.
rerun-incomplete: true
# The greedy scheduler: the jobs take one core each and write no temporary files, so the ILP
# scheduler (the default) has nothing to optimise, and its solver run before every batch of jobs
# costs Snakemake about 0.07 s of CPU per job (benchmarks/bench_workflow.py --scheduler).
scheduler: greedy
# Snakemake's job rate limit (default 100 jobs per 1 s) also re-runs the scheduler once per
# timespan after every scheduling round, so the rounds pile up with the jobs done: the default
# config's 103 jobs made 6180 rounds and cost Snakemake 15 CPU-s (benchmarks/bench_workflow.py).
# The same rate over 3 s makes a third of the rounds; the run may end up to 3 s after its last
# job (the last timers), which costs less than the rounds saved.
max-jobs-per-timespan: 300/3s
