# The fidelity report: every quantitative statement of the paper against the dataset.


rule fidelity:
    input:
        dataset=f"{RESULTS}/dataset.nc",
        code=source_files("study/fidelity.py"),
    output:
        report(f"{RESULTS}/fidelity.md", caption="../report/fidelity.rst", category="Fidelity"),
    log:
        f"{RESULTS}/logs/fidelity.log",
    script:
        "../scripts/fidelity.py"
