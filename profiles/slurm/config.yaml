# Run the workflow on a SLURM cluster:
#   pip install snakemake-executor-plugin-slurm
#   snakemake --workflow-profile profiles/slurm
# Every job is one self-contained "python -m gearpipe ..." command; the cluster nodes need the
# same Python environment (e.g. the project's virtual environment on a shared file system).
executor: slurm
jobs: 100                 # jobs queued at once
latency-wait: 30          # shared file systems can be slow to show a job's outputs
rerun-incomplete: true
retries: 1
default-resources:
  mem_mb: 1000
  runtime: 10             # minutes
  # slurm_partition: your_partition
  # slurm_account: your_account
set-resources:
  sweep:
    mem_mb: 1000
    runtime: 30
