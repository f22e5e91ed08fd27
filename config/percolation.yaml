# The force-network percolation study (snakemake --cores 2 percolation; docs/percolation.md,
# granet.study.percolation). Samples A (bidisperse, mu = 0.5), C (mu = 0.25) and B
# (monodisperse) of config.yaml in a periodic box, the default protocol otherwise (the
# calibrated threshold rule at P* = 3000 m g/d), N = 1024 .. 8192, 40 seeds: finite-size scaling
# of the threshold network's percolation at f/<F> (f_c, nu, beta/nu, gamma/nu, tau).
# Cost: about 27 CPU minutes of simulation (docs/percolation.md, "The study").
name: percolation                 # files: results/percolation.nc, results/percolation.md, ...
samples: [A, C, B]
overrides: {cell: periodic}       # every grain a bulk grain; wrapping is defined
sizes: [1024, 2048, 4096, 8192]
seeds: 40
# the curves: the exact sweep read at every thousandth of f/<F> (the wrapping transitions lie
# near 1.2-1.4, with widths of a few hundredths at N = 1024)
grid:
  ranges:
    - {start: 0.0, stop: 3.0, step: 0.001}
# the census of finite clusters for tau, read at the threshold nearest f_c
cluster_thresholds:
  ranges:
    - {start: 1.0, stop: 1.6, step: 0.005}
wrapping: mean                    # R = (R_x + R_y) / 2: the two axes of the square box
evaluate_at: pseudo               # P and chi read at each size's f_L (granet.study.scaling)
critical_estimate: width          # f_c of the collapse figure and of tau: f_c^Delta, the less
                                  # noisy one in the lattice check (docs/percolation.md)
bootstrap: {resamples: 1000, seed: 0, confidence: 0.95}
