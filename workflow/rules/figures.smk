# The paper's ten figures from the dataset (and one packing for Fig. 1), PNG and PDF, the
# topology figure (Betti curves, diagram distances) and the rigidity figure (rigid clusters
# beside Fig. 5's connected ones, floppy modes).


rule figures:
    input:
        dataset=f"{RESULTS}/dataset.nc",
        packing=PACKING.format(sample=FIGURE_SAMPLE, n=FIGURE_N, seed=FIGURE_SEED),
        code=FIGURES_CODE,
    output:
        [
            report(
                f"{RESULTS}/figures/fig{number}.png",
                caption=f"../report/fig{number}.rst",
                category="Figures",
            )
            for number in FIGURE_NUMBERS
        ],
        [f"{RESULTS}/figures/fig{number}.pdf" for number in FIGURE_NUMBERS],
        # beyond the paper: persistent homology of the force filtration (docs/topology.md), every
        # estimator of d_M and d_B for the reference sample, the rigidity of the threshold
        # networks (docs/rigidity.md)
        [
            report(
                f"{RESULTS}/figures/{name}.png",
                caption=f"../report/{name}.rst",
                category="Beyond the paper",
            )
            for name in ("topology", "dimensions", "rigidity")
        ],
        [f"{RESULTS}/figures/{name}.pdf" for name in ("topology", "dimensions", "rigidity")],
    params:
        reference_sample=FIGURE_SAMPLE,
    log:
        f"{RESULTS}/logs/figures.log",
    benchmark:
        f"{RESULTS}/benchmarks/figures.tsv"
    script:
        "../scripts/figures.py"
