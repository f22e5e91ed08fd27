# The speed/accuracy trade study on the study's own ground (snakemake --cores 2 tradeoff;
# results/tradeoff.md). Every setting is applied to config.yaml the way a preset is (dem: <- the
# setting <- the sample's overrides) and run at the study's cases with its 20 seeds; every one is
# compared with the accurate reference, paper included. Checked by
# workflow/schemas/tradeoff.schema.yaml and granet.study.tradeoff.design.expand_grid. The
# workflow reads the file that studies.tradeoff of config.yaml names (this one by default).
#
# At the calibrated protocol (walls at 0.05 d/tau until P* = 3000, docs/calibration.md) nearly
# every step is compression at the wall speed (A/512 seed 0: 198600 steps, 49 of them after the
# walls stop), so the cost of a setting is its simulated time over its time step: the reference
# (half the time step) costs 2.0x paper (A/512 seed 0: 394300 steps, 6.1 against 3.2 CPU-s),
# fast 0.5x. paper's points are the study's own packings (same parameters and seeds: analysed,
# not simulated again; workflow/rules/tradeoff.smk). Cost (workflow/scripts/tradeoff_cost.py):
# with every setting at 20 seeds, 174 CPU-min (1 h 42 min measured); the reference and its
# convergence check at 10 seeds (they are not candidates) bring it to about 110 CPU-min, under
# the 60 min wall on 2 cores the study is sized for (+35 min from a clone without the study's
# packings). Kept to what the contract needs: fast's one knob (the time step) is fast itself,
# one reduction is probed on the cheapest cases (the last setting), and no candidate fixes are
# run (a sample fast fails is refused by the contract, naming its bias).
cases:
  A: [512, 1024, 2048]
  B: [512, 1024, 2048]
  C: [2048]
  D: [2048]
  E: [2048]
seeds: 20
reference: accurate
# a headline passes when |bias| < 0.25 SD of the reference's seeds, or its 95 % family-wise
# interval (Bonferroni over the 8 headlines of a case) holds 0 (granet.study.tradeoff.gather)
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
  # 4x) and a tighter relaxation tolerance once the walls have stopped (residual speed of a
  # large disc sqrt(2 E/m) of 1.4e-3 instead of 0.13 d/tau at 9e-3)
  accurate:
    overrides: {time_step: 5.0e-5, kinetic_energy_tolerance: 1.0e-6}
    # the reference is not a candidate: its seed error enters every bias as SEM_ref, so its
    # first 10 seeds (half its cost, 2x paper's per packing) widen every interval by
    # sqrt(1/20 + 1/10) / sqrt(2/20) = 1.22 and bring the study under 60 min on 2 cores
    seeds: 10
  # the reference's own error: halved again on the cheapest case (4x the steps of paper)
  accurate_check:
    kind: convergence
    overrides: {time_step: 2.5e-5, kinetic_energy_tolerance: 1.0e-7}
    cases: {A: [512]}
    # against the reference's own 10 seeds (it is not a candidate either)
    seeds: 10
  # the preset as config.yaml defines it (with its per-sample overrides, if any): twice the
  # paper's time step, the only knob of fast at the calibrated protocol
  fast:
    preset: fast
  # 'model only what the scene requires': the walls sweep the gas fast (wall_speed_far) until
  # the cell's bulk packing fraction reaches far_packing_fraction (0.7), then approach jamming
  # (about 0.86) at the slow wall_speed: 95 % of the steps. Starting the slow approach later
  # keeps it only where grains touch (A/512 seed 0 at 0.75: 138450 steps against 198600). A
  # probe of two seeds (A/512, seeds 0 and 1) found the final packing fraction 0.860-0.866 at
  # 0.75 and 0.869-0.875 at 0.78, against 0.856 +- 0.004 (seed SD) for paper: the structure is
  # set during the approach, so only the mildest value is measured, on the cheapest cases. A
  # reduction is judged against what it reduces, paper, at the same 20 seeds: the comparison
  # that isolates its own effect, at the study's resolution (against the 10-seed reference its
  # intervals are 22 % wider); kept only if it meets the contract there
  far_packing_fraction-0.75:
    kind: reduction
    overrides: {far_packing_fraction: 0.75}
    reference: paper
    cases: {A: [512], B: [512]}
