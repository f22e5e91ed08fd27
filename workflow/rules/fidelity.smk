# The fidelity report: every quantitative statement of the paper against the dataset.


rule fidelity:
    input:
        dataset=f"{RESULTS}/dataset.nc",
        code=source_files("study/fidelity.py", "study/fidelity_report.py", "study/paper.py"),
    output:
        doc=f"{RESULTS}/fidelity.md",
        # the same, rendered for snakemake --report
        html=report(
            f"{RESULTS}/fidelity.html", caption="../report/fidelity.rst", category="Fidelity"
        ),
    log:
        f"{RESULTS}/logs/fidelity.log",
    script:
        "../scripts/fidelity.py"
