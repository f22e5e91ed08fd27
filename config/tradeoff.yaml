# The speed/accuracy trade study (snakemake --cores 2 tradeoff; results/tradeoff.md).
# Reference: sample A with the paper's settings (config.yaml, preset paper). Each value under
# vary: is one setting with only that knob changed; settings: are named combinations and
# reductions. Checked by workflow/schemas/tradeoff.schema.yaml and granet.study.tradeoff.grid.expand_grid.
# Sized for <= 25 min on the shared 2-core machine (loaded ~4x by other work): every knob at
# N = 512; at N = 1024 the reference, the fast-preset candidates and the single knobs they are
# made of (time step, tolerance, wall speed 5) and the cheap k_n = 1e4.
sample: A
sizes: [512, 1024]
seeds: 5
# f/<F> grid: 0 for the headline results at f = 0, fine where the largest cluster falls below N/2
thresholds:
  ranges:
    - {start: 0.5, stop: 1.5, step: 0.05}
  values: [0.0, 0.25, 1.75, 2.0]
# varying k_n scales normal_damping and tangential_damping by s = sqrt(k_n / 1e5) (same
# restitution) and divides time_step by s (same steps per contact)
scale_damping_with_stiffness: true
scale_time_step_with_stiffness: true
vary:
  # 2e-4 is the largest the engine accepts with the paper's damping (granet.dem.stability_limit:
  # 3e-4 heats up and never relaxes, results/tradeoff.md)
  time_step:
    - {values: [2.5e-5, 5.0e-5, 1.5e-4], sizes: [512]}
    - {values: [2.0e-4]}
  wall_speed:
    - {values: [0.5, 1.0, 10.0], sizes: [512]}
    - {values: [5.0]}
  kinetic_energy_tolerance:
    - {values: [1.0e-6], sizes: [512]}
    - {values: [1.0e-4, 1.0e-3]}
  normal_stiffness:
    - {values: [1.0e+4]}
    - {values: [1.0e+6], sizes: [512]}
  neighbour_skin: {values: [0.05, 0.5], sizes: [512]}
  servo_gain: {values: [0.3, 1.2], sizes: [512]}
  wall_speed_far: {values: [10.0, 40.0], sizes: [512]}
settings:
  # the engine's mu = 0 reduction (no tangential history, no rotation), compared with the same
  # frictionless scene computed in full
  mu0_full:
    kind: reduction
    sizes: [512]
    overrides: {friction: 0.0, frictionless_reduction: false}
  mu0_reduced:
    kind: reduction
    reference: mu0_full
    sizes: [512]
    overrides: {friction: 0.0, frictionless_reduction: true}
  # candidates for the fast preset, each verified as a whole
  fast_a:
    overrides: {time_step: 2.0e-4, kinetic_energy_tolerance: 1.0e-4}
  fast_b:
    overrides: {time_step: 2.0e-4, kinetic_energy_tolerance: 1.0e-3}
  fast_c:
    overrides: {time_step: 2.0e-4, kinetic_energy_tolerance: 1.0e-3, wall_speed: 5.0}
