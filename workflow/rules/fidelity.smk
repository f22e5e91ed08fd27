# The fidelity report: every quantitative statement of the paper against the dataset.


rule fidelity:
    input:
        dataset="results/dataset.nc",
        code=source_files("study/fidelity.py"),
    output:
        "results/fidelity.md",
    log:
        "results/logs/fidelity.log",
    conda:
        "../envs/granet.yaml"
    script:
        "../scripts/fidelity.py"
