# The fidelity report: every quantitative statement of the paper against the dataset.


rule fidelity:
    input:
        dataset=f"{RESULTS}/dataset.nc",
        code=source_files("study/fidelity.py"),
    output:
        f"{RESULTS}/fidelity.md",
    log:
        f"{RESULTS}/logs/fidelity.log",
    script:
        "../scripts/fidelity.py"
