# The study of Arévalo, Zuriguel & Maza (2007): samples A–E, the paper's sizes, 20 seeds, the
# network metrics over the force threshold f/<F>. Checked by workflow/schemas/config.schema.yaml
# and granet.study.design.study_design before any job runs. Units: m, d, tau = sqrt(d/g)
# (docs/dem.md).

# DEM settings: presets.<preset> is applied on top of dem:, then each sample's overrides.
preset: paper
presets:
  # A preset is a mapping of DEM parameters, or {overrides, samples, contract}: samples.<s> are
  # measured per-sample fixes on top of overrides; contract is what the trade study measured
  # (`snakemake --cores 2 tradeoff`, results/tradeoff.md): a study running a sample or size the
  # contract does not verify is refused, naming the measured bias (docs/study.md, "Presets").
  paper: {}
  fast:
    # the default protocol at twice the time step (half the steps, 1.90x less CPU time). The
    # contract is the trade study's (snakemake --cores 2 tradeoff, results/tradeoff.md): against
    # the accurate reference (time step 5e-5, tolerance 1e-6) at 10 seeds, fast at 20, every
    # case of the study verified. The family-wise interval of a bias is then about +-1.2 seed SD
    # wide, so the contract certifies no bias beyond that resolution; paper's own largest bias
    # is 1.60 SD (largest(1), B/1024), fast's 0.94 SD (largest(1), B/512), both inside their
    # intervals (at a 20-seed reference, the run before: 1.41 and 1.16 SD, also inside).
    overrides: {time_step: 0.0002}
    contract:
      status: measured
      reference: accurate
      tolerance: 0.25
      confidence: 0.95
      seeds: 20
      reference_seeds: 10
      source: results/tradeoff.md (dataset commit dbc4766ae7f06973cc9bdad7f5ffe46a3147cbd6)
      verified:
        A: [512, 1024, 2048]
        B: [512, 1024, 2048]
        C: [2048]
        D: [2048]
        E: [2048]
      refused: {}
  # The protocol scan's choices (snakemake --cores 2 calibration; docs/calibration.md, results/
  # calibration.md), as named protocols: the threshold rule at a lower final pressure P* with
  # the wall speed set by the quasi-static number u = v sqrt(k_n m) / (P d) at each sample's
  # own P (sample D's pressure_factor 1.5 included), the relaxation tolerance scaled with
  # (P*/3000)^2 as the scan did (granet.dem.parameters.relaxation_tolerance_at, with P* itself:
  # sample D relaxes to the tolerance of P*, not of its 1.5 P*; tests/study/test_single_source.py
  # recomputes these numbers). Not verified by a contract (the default is the reference of
  # every contract); max_steps raised: at dt = 1e-4 a packing takes about 5.8 M steps.
  # low_pressure is the scan's winner (12.5 of 18 statements at A/1024, the old default 9):
  # P(k) peaks at 3, but the study costs about 20x the default's steps (about 12 CPU-hours on
  # this project's 2-core machine: a cluster's job, profiles/slurm).
  low_pressure:
    overrides:
      target_pressure: 100.0
      kinetic_energy_tolerance: 1.0e-5
      wall_speed: 0.0015811388300841895     # u = 0.005 at P = 100
      max_steps: 12000000
    samples:
      D: {wall_speed: 0.0023717082451262844}   # u = 0.005 at D's P = 150
  # the runner-up (11 of 18 at A/1024; 9.5 of 21 over A, C, E / 2048): P* = 300, u = 0.01
  low_pressure_300:
    overrides:
      target_pressure: 300.0
      kinetic_energy_tolerance: 9.0e-5
      wall_speed: 0.009486832980505138      # u = 0.01 at P = 300
      max_steps: 8000000
    samples:
      D: {wall_speed: 0.014230249470757706}    # u = 0.01 at D's P = 450
  # the rule's default after the winner's convergence check (docs/calibration.md, "The winner's
  # checks"): at u = 0.0025 <k>(0) moved by 0.94 seed SD (beyond 2 sigma_Delta), so the rule
  # names the slower walls; about 5.9 M steps per A/1024 packing at dt = 2e-4, twice the winner's
  low_pressure_slow:
    overrides:
      target_pressure: 100.0
      kinetic_energy_tolerance: 1.0e-5
      wall_speed: 0.0007905694150420947     # u = 0.0025 at P = 100
      max_steps: 24000000
    samples:
      D: {wall_speed: 0.0011858541225631422}   # u = 0.0025 at D's P = 150

# Base DEM parameters (granet.dem.SimulationParameters field names): the paper's values.
# Protocol knobs not listed here (stopping rule, wall speeds, target pressure, tolerances) take
# the documented defaults of granet.dem.parameters (calibrated: docs/calibration.md); the
# resolved values are stored in every packing file.
dem:
  diameter_large: 1.0
  diameter_small: 0.7777777777777778   # 7/9 d
  fraction_large: 0.15
  friction: 0.5
  normal_stiffness: 1.0e+5              # k_n [m g / d]
  tangential_stiffness_ratio: 0.2857142857142857   # k_s / k_n = 2/7
  normal_damping: 150.0                 # gamma_n [m sqrt(g/d)]
  tangential_damping: 300.0             # gamma_s [m sqrt(g/d)]
  damping: absolute
  time_step: 1.0e-4                     # [tau]
  cell: square

# Samples: overrides on top of dem: (docs/architecture.md).
samples:
  A: {}
  B: {fraction_large: 1.0}
  C: {friction: 0.25}
  D: {friction: 0.25, pressure_factor: 1.5}
  E: {cell: circle}

# Sizes N (bulk grains) per sample; a sample without sizes is not run.
sizes:
  A: [512, 1024, 2048]
  B: [512, 1024, 2048]
  C: [2048]
  D: [2048]
  E: [2048]

# Seeds 0 .. seeds-1 (or an explicit list); the simulation seed is the seed itself.
seeds: 20

# Force thresholds f/<F> (exact thousandths): 0..3 every 0.05, every 0.025 around the features
# near f/<F> = 1 (drop of the largest cluster, peaks of l* and <s>, minimum of alpha at 1.5).
thresholds:
  ranges:
    - {start: 0.0, stop: 3.0, step: 0.05}
    - {start: 0.7, stop: 1.6, step: 0.025}
  values: []

# Workflow knobs: metric-job granularity (docs/study.md) and the packing drawn in Fig. 1.
workflow:
  seed_block: 20
  threshold_batch_width: 1.5
  figure_packing: {sample: A, size: 2048, seed: 0}

# The design file of each sub-study (snakemake --cores 2 calibration | percolation | tradeoff);
# another one for a run: --config studies='{percolation: config/percolation-large.yaml}'.
studies:
  calibration: config/calibration.yaml
  percolation: config/percolation.yaml
  tradeoff: config/tradeoff.yaml
