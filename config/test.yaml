# A small complete study that runs the same DAG as config.yaml in well under 2 minutes:
#   snakemake --cores 2 --configfile config/test.yaml
# Samples A and E (A at two sizes, E at one: the dataset has a combination that is not run),
# 2 seeds, a coarse threshold grid, and DEM settings that trade accuracy for speed.
preset: quick
presets:
  paper: {}
  quick:
    time_step: 2.0e-4
dem:
  diameter_large: 1.0
  diameter_small: 0.7777777777777778
  fraction_large: 0.15
  friction: 0.5
  normal_stiffness: 1.0e+5
  tangential_stiffness_ratio: 0.2857142857142857
  normal_damping: 150.0
  tangential_damping: 300.0
  damping: absolute
  time_step: 1.0e-4
  cell: square
samples:
  A: {}
  E: {cell: circle}
sizes:
  A: [64, 128]
  E: [128]
seeds: 2
thresholds:
  ranges:
    - {start: 0.0, stop: 2.0, step: 0.25}
  values: [1.2]
workflow:
  # the test study writes under results/test/, leaving the shipped results/ alone
  results: results/test
  seed_block: 2
  threshold_batch_width: 1.0
  figure_packing: {sample: A, size: 128, seed: 0}
