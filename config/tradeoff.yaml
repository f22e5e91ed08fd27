# The speed/accuracy trade study (snakemake --cores 2 tradeoff; docs/tradeoff.md).
# Reference: sample A with the paper's settings (config.yaml, preset paper). Each value under
# vary: is one setting with only that knob changed; settings: are named combinations and
# reductions. Checked by workflow/schemas/tradeoff.schema.yaml and granet.tradeoff.expand_grid.
# Sized for <= 25 min on the shared 2-core machine: the costliest single knobs (the smallest
# time steps, k_n = 1e6, the smallest tolerance) and the protocol-only knobs run at N = 512 only.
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
  # 2.5e-4 is the largest stable value measured (3e-4 never relaxes: docs/tradeoff.md)
  time_step:
    - {values: [2.5e-5, 5.0e-5], sizes: [512]}
    - {values: [1.5e-4, 2.0e-4, 2.5e-4]}
  wall_speed: [0.5, 1.0, 5.0, 10.0]
  kinetic_energy_tolerance:
    - {values: [1.0e-6], sizes: [512]}
    - {values: [1.0e-4, 1.0e-3]}
  normal_stiffness:
    - {values: [1.0e+4]}
    - {values: [1.0e+6], sizes: [512]}
  neighbour_skin: [0.05, 0.5]
  servo_gain: {values: [0.3, 1.2], sizes: [512]}
  wall_speed_far: {values: [10.0, 40.0], sizes: [512]}
settings:
  # the engine's mu = 0 reduction (no tangential history, no rotation), compared with the same
  # frictionless scene computed in full
  mu0_full:
    kind: reduction
    overrides: {friction: 0.0, frictionless_reduction: false}
  mu0_reduced:
    kind: reduction
    reference: mu0_full
    overrides: {friction: 0.0, frictionless_reduction: true}
  # candidates for the fast preset, each verified as a whole
  fast_a:
    overrides: {time_step: 2.0e-4, kinetic_energy_tolerance: 1.0e-4}
  fast_b:
    overrides: {time_step: 2.5e-4, kinetic_energy_tolerance: 1.0e-4}
  fast_c:
    overrides: {time_step: 2.5e-4, kinetic_energy_tolerance: 1.0e-3, wall_speed: 5.0}
