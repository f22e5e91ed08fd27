# The force-network percolation study (docs/percolation.md, results/percolation.md):
#
#     snakemake --cores 2 percolation
#
# Samples of config/percolation.yaml in a periodic box at sizes N over seeds, on the shared sweep
# over cases (granet.study.sweep): one job per (sample, N), every seed in sequence, each packing
# measured by the exact percolation sweep on the config's grid f/<F>; then the finite-size
# scaling per sample (granet.study.percolation), the report and the figures
# (granet.figures.percolation), all under workflow.results. The design file is studies.percolation
# of the study config; another one for a run (config/percolation-large.yaml: the large sizes, for
# a cluster):
#
#     snakemake --cores 2 percolation --config studies='{percolation: config/percolation-large.yaml}'
#
# The design is checked against the study config only when a percolation target is asked for, so
# that a study config without its samples (config/test.yaml) still runs its own targets.

from functools import partial

from granet.study.percolation import (
    PercolationConfigError,
    percolation_design,
    point_resources,
    read_config as read_percolation_config,
    require_design as require_percolation_design,
)
from granet.study.config import study_file

PERCOLATION_CONFIG_FILE = study_file(config, "percolation")
PERCOLATION_CODE = source_files(
    "dem", "network", "study/percolation", "study/scaling.py", "study/sweep.py", "io.py"
)

PERCOLATION_CONFIG = read_percolation_config(PERCOLATION_CONFIG_FILE)
PERCOLATION_DESIGN = None
PERCOLATION_ERROR = None
if PERCOLATION_CONFIG is not None:
    try:
        PERCOLATION_DESIGN = percolation_design(PERCOLATION_CONFIG, config)
    except PercolationConfigError as exc:
        PERCOLATION_ERROR = f"invalid percolation config {PERCOLATION_CONFIG_FILE}: {exc}"
percolation_study = partial(
    require_percolation_design, PERCOLATION_DESIGN, PERCOLATION_CONFIG_FILE, PERCOLATION_ERROR
)
# the study's files carry its name (results/percolation.nc, results/percolation-large.nc, ...),
# under the study's results folder
PERCOLATION_NAME = (PERCOLATION_CONFIG or {}).get("name", "percolation")
PERCOLATION_POINT = f"{RESULTS}/{PERCOLATION_NAME}/points/{{sample}}/N{{n}}.nc"
PERCOLATION_DATASET = f"{RESULTS}/{PERCOLATION_NAME}.nc"
PERCOLATION_REPORT = f"{RESULTS}/{PERCOLATION_NAME}.md"
PERCOLATION_FIGURE = f"{RESULTS}/figures/{PERCOLATION_NAME}_{{figure}}.png"
PERCOLATION_OUTPUTS = [
    PERCOLATION_DATASET,
    PERCOLATION_REPORT,
    PERCOLATION_FIGURE.format(figure="wrapping"),
    PERCOLATION_FIGURE.format(figure="collapse"),
]


rule percolation_point:
    input:
        code=PERCOLATION_CODE,
    output:
        PERCOLATION_POINT,
    params:
        parameters=lambda w: percolation_study().record(w.sample),
        seeds=lambda w: list(percolation_study().seeds),
        grid=lambda w: percolation_study().grid.tolist(),
        cluster_thresholds=lambda w: percolation_study().cluster_thresholds.tolist(),
    log:
        f"{RESULTS}/logs/{PERCOLATION_NAME}/{{sample}}/N{{n}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/{PERCOLATION_NAME}/{{sample}}/N{{n}}.tsv"
    threads: 1
    resources:
        # measured cost and peak RSS: docs/percolation.md
        # (granet.study.percolation.measure.point_resources)
        mem_mb=lambda w, attempt: point_resources(int(w.n), len(percolation_study().seeds), attempt)["mem_mb"],
        runtime=lambda w, attempt: point_resources(int(w.n), len(percolation_study().seeds), attempt)["runtime"],
    script:
        "../scripts/percolation_point.py"


rule percolation_gather:
    input:
        points=lambda w: [
            PERCOLATION_POINT.format(sample=sample, n=n) for sample, n in percolation_study().cases
        ],
        code=PERCOLATION_CODE,
    output:
        PERCOLATION_DATASET,
    params:
        config=PERCOLATION_CONFIG,
    log:
        f"{RESULTS}/logs/{PERCOLATION_NAME}/gather.log",
    benchmark:
        f"{RESULTS}/benchmarks/{PERCOLATION_NAME}/gather.tsv"
    resources:
        mem_mb=lambda w, attempt: 4000 * attempt,
        runtime=lambda w, attempt: 30 * attempt,
    script:
        "../scripts/percolation_gather.py"


rule percolation_report:
    input:
        PERCOLATION_DATASET,
        code=source_files("study/percolation", "figures/base.py", "figures/percolation.py"),
    output:
        doc=PERCOLATION_REPORT,
        wrapping=report(
            PERCOLATION_FIGURE.format(figure="wrapping"),
            caption="../report/percolation.rst",
            category="Percolation study",
        ),
        collapse=report(
            PERCOLATION_FIGURE.format(figure="collapse"),
            caption="../report/percolation.rst",
            category="Percolation study",
        ),
    log:
        f"{RESULTS}/logs/{PERCOLATION_NAME}/report.log",
    resources:
        mem_mb=lambda w, attempt: 2000 * attempt,
        runtime=lambda w, attempt: 15 * attempt,
    script:
        "../scripts/percolation_report.py"


rule percolation:
    input:
        PERCOLATION_OUTPUTS,
