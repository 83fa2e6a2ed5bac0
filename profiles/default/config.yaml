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
