# Snakemake profile: the granet study on a Slurm cluster through snakemake-executor-plugin-slurm.
#
#   .venv-slurm/bin/pip install -e '.[slurm]'          # once: the plugin, in its own environment
#   .venv-slurm/bin/snakemake --profile profiles/slurm  # the study; rerun the same to resume
#
# Set your partition (and account) below, or copy this directory and edit the copy.
# Resources: docs/cluster.md says how each number was measured. runtime is in minutes,
# mem_mb in MB; both grow with the attempt, so a job killed for time or memory is retried once
# with twice the request.

executor: slurm
jobs: 100                    # Slurm jobs queued or running at once
retries: 1
latency-wait: 60             # seconds to wait for outputs to appear on a shared file system
rerun-incomplete: true
keep-going: true             # one failed packing does not stop the other seeds

# Job status from squeue: sacct needs an accounting database (and hangs without one).
# Finished jobs stay visible to squeue for the cluster's MinJobAge (300 s by default).
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 5
# No account by default. With an account: delete this line and add slurm_account below.
slurm-no-account: true

default-resources:
  slurm_partition: "debug"   # your partition
  # slurm_account: "my_account"
  mem_mb: "1000 * attempt"
  runtime: "10 * attempt"

set-threads:
  simulate: 1
  metrics: 1
  gather: 1
  figures: 1

set-resources:
  # One packing; CPU time measured at N = 64..512 and fitted, see docs/cluster.md.
  simulate:
    mem_mb: "(600 + int(wildcards.n) // 4) * attempt"
    runtime: "max(10, int(3 * 0.05 * int(wildcards.n) ** 1.5 / 60) + 1) * attempt"
  # One seed block (len(input.packings) packings) over one threshold batch.
  metrics:
    mem_mb: "(600 + int(wildcards.n) // 2) * attempt"
    runtime: "max(10, int(3 * len(input.packings) * 0.01 * int(wildcards.n) / 60) + 1) * attempt"
  gather:
    mem_mb: "2000 * attempt"
    runtime: "15 * attempt"
  figures:
    mem_mb: "2000 * attempt"
    runtime: "15 * attempt"

# Short metric jobs run several to one Slurm job (Snakemake runs them inside it in parallel,
# one core each, up to --cores if given), to keep the queue and the start-up cost small.
groups:
  metrics: metrics
group-components:
  metrics: 3
