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
  diagram_distances: 1
  gather: 1
  figures: 1
  fidelity: 1

set-resources:
  # One packing. CPU time measured here (docs/cluster.md): 3.2 s at N = 512, 11.8 s (A) to
  # 16.0 s (B) at N = 2048, RSS 210-280 MB at every N (Python + numba; 280 while compiling).
  # Cost ~ N^1.5 (steps grow like the cell's side): 2e-4 N^1.5 s (16 s at 2048, ~20 min at
  # 32768), plus 180 s for start-up and a cold numba cache, times 2 for slower or busy cores.
  simulate:
    mem_mb: "(500 + int(wildcards.n) // 32) * attempt"
    runtime: "max(10, int(2 * (180 + 2e-4 * int(wildcards.n) ** 1.5) / 60) + 1) * attempt"
  # One seed block (len(input.packings) packings) over one threshold batch. CPU time per
  # packing over the batch 0-1.5: 1.1 s at N = 512, 5.3 s at 2048 (A and B), 224 MB.
  # All-pairs distances make it ~N^2: 1.3e-6 N^2 s per packing, plus start-up, times 2.
  metrics:
    mem_mb: "(500 + int(wildcards.n) // 32) * attempt"
    runtime: "max(10, int(2 * (180 + len(input.packings) * 1.3e-6 * int(wildcards.n) ** 2) / 60) + 1) * attempt"
  # The persistence-diagram distances of one pair of samples (20 x 20 seeds at the largest N):
  # exact distances, about 10 CPU-s a pair in the full study (docs/topology.md); reading the
  # blocks dominates. A fixed request with room.
  diagram_distances:
    mem_mb: "2000 * attempt"
    runtime: "10 * attempt"
  # 3.8 s, 116 MB for the test study; the full dataset is larger: a generous fixed request.
  gather:
    mem_mb: "4000 * attempt"
    runtime: "15 * attempt"
  # 19 s wall, 9 s CPU, 192 MB for the test study.
  figures:
    mem_mb: "2000 * attempt"
    runtime: "15 * attempt"
  # the fidelity report reads the dataset and bootstraps seeds: seconds, the dataset in memory
  fidelity:
    mem_mb: "2000 * attempt"
    runtime: "10 * attempt"

# Short jobs share a Slurm job: three metric jobs per group job (they run side by side, one core
# each, so the group asks for 3 cores unless --cores caps it: then they run in turn), and gather
# with figures and the fidelity report (one after the other). Fewer, longer jobs: less queueing
# and start-up.
groups:
  metrics: metrics
  gather: finish
  figures: finish
  fidelity: finish
group-components:
  metrics: 3
