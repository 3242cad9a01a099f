# Slurm profile (Snakemake 7 generic cluster submission; the Snakefile is unchanged):
#   snakemake -s validation/campaign/Snakefile --profile validation/campaign/slurm
# One sbatch job per rule instance; threads and resources come from the rules (runtime in minutes).
# Site specifics (partition, account) go into the sbatch line below, or SBATCH_* environment variables.
cluster: >-
  mkdir -p logs/slurm &&
  sbatch --parsable
  --job-name=clump2d-{rule}
  --cpus-per-task={threads}
  --mem={resources.mem_mb}
  --time={resources.runtime}
  --output=logs/slurm/{rule}-%j.out
cluster-cancel: scancel
cluster-status: status.py      # resolved against this profile directory
jobs: 100
latency-wait: 60
restart-times: 1
rerun-incomplete: true
keep-going: true
max-jobs-per-second: 5
default-resources:
  - mem_mb=1000
  - runtime=60
