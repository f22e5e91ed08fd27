# The protocol calibration (snakemake --cores 2 calibration; docs/calibration.md, the rule fixed
# before the scan ran; granet.study.calibration). The final pressure P* [m g/d] x the
# quasi-static number u = v sqrt(k_n m) / (P d): the wall speed of each point is set from u. The
# paper's stopping rule; the relaxation tolerance scaled as (P*/P_study)^2.
# The workflow reads the file that studies.calibration of config.yaml names (this one by
# default).
cases: [[A, 1024]]
seeds: 10
pressures: [100.0, 300.0, 1000.0, 3000.0]
quasi_static: [0.005, 0.01, 0.02, 0.05]
# every setting: the time step of the fast preset (the trade study's contract), checked once
# at the study's own by time_step_check
overrides:
  time_step: 2.0e-4
  # a bound, not physics: the slowest walls (P* = 100, u = 0.005, v = 0.0016 d/tau) need about
  # 2.6 million steps to close the cell, more than the study's 2 million allow
  max_steps: 8000000
# set once the grid was scored (results/calibration.md): the rule's runner-up at the study's
# other samples at N = 2048, and the paired time-step check at the study's own dt, of the
# runner-up (the winner's: benchmarks/study/calibration_winner_checks.py)
runner_up: {pressure: 300.0, quasi_static: 0.01, cases: [[A, 2048], [C, 2048], [E, 2048]]}
time_step_check: {pressure: 300.0, quasi_static: 0.01, time_step: 1.0e-4}
