# The protocol calibration (snakemake --cores 2 calibration; docs/calibration.md,
# granet.study.calibration). Sample A of config.yaml at N = 1024 and 2048, 10 seeds, over the
# target wall pressure P* for both stopping rules, plus a wall-speed line at P* = 100, N = 1024.
# Mean overlap ~1e-5 .. 7e-2 d at k_n = 1e5: the nodes/N slope rises with P*, so the scan goes
# on past 1e-2 d to see where it would reach the paper's 1.9.
sample: A
sizes: [1024, 2048]
seeds: 10
pressures: [1.0, 10.0, 100.0, 1000.0, 3000.0, 10000.0]   # P* [m g / d]
# the kinetic-energy tolerance of config.yaml holds at this pressure and scales as (P*/P_ref)^2
reference_pressure: 100.0
rules:
  servo: {wall_speed: 2.0}       # the study's wall speed: the servo takes over near the target
  threshold: {wall_speed: 0.05}  # the paper's rule needs slow walls (docs/calibration.md)
# every setting: the time step of the fast preset, within seed error of 1e-4 on sample A in the
# trade study (results/tradeoff.md, time_step-0.0002), halves the cost
overrides: {time_step: 2.0e-4}
wall_speed_line:
  pressure: 100.0
  N: 1024
  speeds: {servo: [0.5, 5.0], threshold: [0.02, 0.2]}
thresholds:
  ranges:
    - {start: 0.5, stop: 2.0, step: 0.05}
  values: [0.0]
