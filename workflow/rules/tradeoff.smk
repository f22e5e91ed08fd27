# The speed/accuracy trade study (issue 5): `snakemake --cores 2 tradeoff` will run sample A over
# a grid of time step, wall speed, relaxation tolerance and stiffness and write results/tradeoff.nc.
# Its rules are added here; this file is included by the Snakefile.
