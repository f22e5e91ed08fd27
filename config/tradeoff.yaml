# The speed/accuracy trade study on the study's own ground (snakemake --cores 2 tradeoff;
# results/tradeoff.md). Every setting is applied to config.yaml the way a preset is (dem: <- the
# setting <- the sample's overrides) and run at the study's cases with its 20 seeds; every one is
# compared with the accurate reference, paper included. Checked by
# workflow/schemas/tradeoff.schema.yaml and granet.study.tradeoff.grid.expand_grid.
#
# Cost estimate (workflow/scripts/tradeoff_cost.py --packings <the study's packings> --tradeoff
# <the earlier trade dataset>: paper's CPU time per packing of the study's own packings, the step
# ratios of the earlier trade): 100.9 CPU-min over 69 points, 50.5-53.6 min wall on 2 cores.
# Trimmed to fit 60 min by knobs, not seeds: no longer check_interval (the energy check is part
# of the few % the protocol adds to a step, docs/benchmarks-dem.md section 5, and a longer
# interval can only add steps at the end), no smaller skin (5-8 % per step at rest only).
cases:
  A: [512, 1024, 2048]
  B: [512, 1024, 2048]
  C: [2048]
  D: [2048]
  E: [2048]
seeds: 20
reference: accurate
# a headline passes when |bias| < 0.25 SD of the reference's seeds, or its 95 % family-wise
# interval (Bonferroni over the 8 headlines of a case) holds 0 (granet.study.tradeoff.dataset)
contract: {tolerance: 0.25, confidence: 0.95}
# f/<F> grid: 0, 0.5 and 1 for the headline results, fine where the largest cluster falls
# below N/2 (f_half)
thresholds:
  ranges:
    - {start: 0.5, stop: 1.5, step: 0.05}
  values: [0.0, 0.25, 1.75, 2.0]
settings:
  # the reference: half the paper's time step (a contact of two small discs, pi/omega = 5.5e-3
  # tau undamped, spans ~110 steps instead of ~55; the velocity-Verlet error per contact falls
  # 4x) and a tenth of its relaxation tolerance (a residual speed sqrt(2 E/m) of a large disc of
  # 1.4e-3 instead of 4.5e-3 d/tau). The earlier trade (sample A, 5 seeds) found each half within
  # seed error of paper; together 2.3x the steps of paper (A/512 seed 0: 80650 against 34600)
  accurate:
    overrides: {time_step: 5.0e-5, kinetic_energy_tolerance: 1.0e-6}
  # the reference's own error: halved again on the cheapest cases (~5x the steps of paper)
  accurate_check:
    kind: convergence
    overrides: {time_step: 2.5e-5, kinetic_energy_tolerance: 1.0e-7}
    cases: {A: [512], B: [512]}
  # the preset as config.yaml defines it (with its per-sample overrides, if any)
  fast:
    preset: fast
  # candidate per-sample fixes where fast is expected to fail (the low-friction C and D): the
  # preset with the paper's wall speed, or with a tighter relaxation tolerance
  fast_wall_speed-2:
    preset: fast
    overrides: {wall_speed: 2.0}
    cases: {C: [2048], D: [2048]}
  fast_kinetic_energy_tolerance-0.0001:
    preset: fast
    overrides: {kinetic_energy_tolerance: 1.0e-4}
    cases: {C: [2048], D: [2048]}
# the single knobs the fast preset is made of, one at a time around paper
vary:
  time_step: [2.0e-4]
  kinetic_energy_tolerance: [1.0e-3]
  wall_speed: [5.0]
  # 'model only what the scene requires': a coarser Verlet skin (fewer list rebuilds while the
  # walls move; more listed pairs at rest)
  neighbour_skin: [0.4]
