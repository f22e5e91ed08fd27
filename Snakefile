"""The granet study: simulate packings, compute their contact-network metrics over force
thresholds, gather them into results/dataset.nc and draw the paper's ten figures.

    snakemake --cores 2                                   # the full study (config.yaml)
    snakemake --cores 2 --configfile config/test.yaml     # the small test study (results/test/)

A --configfile replaces config.yaml (layer several with --configfile config.yaml extra.yaml).
See docs/study.md for the DAG, the job granularity and the dataset.
"""

from snakemake.utils import min_version

min_version("9.0")


if not workflow.overwrite_configfiles:

    configfile: "config.yaml"


include: "workflow/rules/common.smk"


# the report's front page (snakemake --report report.zip): what the workflow does
report: "workflow/report/workflow.rst"


wildcard_constraints:
    sample=r"[A-Za-z][A-Za-z0-9_]*",
    n=r"\d+",
    seed=r"\d+",
    block=r"\d+",
    batch=r"\d+\.\d{3}-\d+\.\d{3}",


include: "workflow/rules/simulate.smk"
include: "workflow/rules/analyze.smk"
include: "workflow/rules/topology.smk"
include: "workflow/rules/gather.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/fidelity.smk"
include: "workflow/rules/tradeoff.smk"
include: "workflow/rules/calibration.smk"
include: "workflow/rules/percolation.smk"


rule all:
    input:
        f"{RESULTS}/dataset.nc",
        FIGURES,
        f"{RESULTS}/fidelity.md",
        f"{RESULTS}/fidelity.html",
    default_target: True
