# The percolation study with the large sizes, for a cluster (docs/percolation.md, "Large sizes"):
#
#     .venv-slurm/bin/snakemake --profile profiles/slurm percolation \
#         --config studies='{percolation: config/percolation-large.yaml}'
#
# config/percolation.yaml plus N = 16384 and 32768, 40 seeds at every size; its own files
# (results/percolation-large.nc, ...). About 2.8 CPU hours; one job per (sample, N), the
# longest (N = 32768) about 35 CPU minutes.
name: percolation-large
samples: [A, C, B]
overrides: {cell: periodic}
sizes: [1024, 2048, 4096, 8192, 16384, 32768]
seeds: 40
grid:
  ranges:
    - {start: 0.0, stop: 3.0, step: 0.001}
cluster_thresholds:
  ranges:
    - {start: 1.0, stop: 1.6, step: 0.005}
wrapping: mean
evaluate_at: pseudo
critical_estimate: width
bootstrap: {resamples: 1000, seed: 0, confidence: 0.95}
