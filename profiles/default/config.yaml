# Snakemake reads this workflow profile on every run of this workflow (from this folder).
# After a run is killed hard, running it again must just work:
# - its unfinished jobs are marked incomplete: rerun them instead of stopping;
# - its lock would stay behind: do not lock the working directory. gearpipe writes every
#   table under a temporary name and renames it, so no truncated file is ever taken as
#   valid; do not start two runs in the same directory at once.
rerun-incomplete: true
nolock: true
