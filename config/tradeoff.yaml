# The speed/accuracy trade study (snakemake --cores 2 tradeoff; docs/tradeoff.md).
# Reference: sample A with the paper's settings (config.yaml, preset paper). Each value under
# vary: is one setting with only that knob changed; settings: are named combinations and
# reductions. Checked by workflow/schemas/tradeoff.schema.yaml and granet.tradeoff.expand_grid.
sample: A
sizes: [512, 1024]
seeds: 5
# f/<F> grid: 0 for the headline results at f = 0, finer where the largest cluster falls below N/2
thresholds:
  ranges:
    - {start: 0.0, stop: 0.5, step: 0.1}
    - {start: 0.5, stop: 1.6, step: 0.025}
    - {start: 1.6, stop: 2.0, step: 0.1}
  values: []
# varying k_n scales normal_damping and tangential_damping by s = sqrt(k_n / 1e5) (same
# restitution) and divides time_step by s (same steps per contact)
scale_damping_with_stiffness: true
scale_time_step_with_stiffness: true
vary:
  time_step: [2.5e-5, 5.0e-5, 2.0e-4, 2.5e-4]
  wall_speed: [0.5, 1.0, 5.0, 10.0]
  kinetic_energy_tolerance: [1.0e-6, 1.0e-4, 1.0e-3]
  normal_stiffness: [1.0e+4, 1.0e+6]
  neighbour_skin: [0.05, 0.5]
settings:
  # the engine's mu = 0 reduction (no tangential history, no rotation): compared with the same
  # frictionless scene computed in full
  mu0_full:
    kind: reduction
    overrides: {friction: 0.0, frictionless_reduction: false}
  mu0_reduced:
    kind: reduction
    reference: mu0_full
    overrides: {friction: 0.0, frictionless_reduction: true}
  fast:
    overrides: {time_step: 2.0e-4, kinetic_energy_tolerance: 1.0e-4}
