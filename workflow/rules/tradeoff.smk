# The speed/accuracy trade study (issue 5, results/tradeoff.md):
#
#     snakemake --cores 2 tradeoff
#
# Sample A over the grid of config/tradeoff.yaml: one knob at a time around the paper's settings
# (preset paper of config.yaml), plus named combinations and the engine's reductions. The grid file
# is read and checked here (workflow/schemas/tradeoff.schema.yaml, then granet.study.tradeoff.grid: unknown
# knobs, unstable time steps, ... stop the workflow before any job), so the main config and its
# schema are untouched. Another grid file: environment variable GRANET_TRADEOFF_CONFIG.
#
# Granularity: one job per (setting, N) running every seed in sequence, so that process start-up
# (imports, loading the compiled kernels: a few seconds) stays small against the simulations.

import os

from granet.study.tradeoff.grid import (
    TradeoffConfigError,
    read_grid,
    require_design,
    workflow_design,
)


TRADEOFF_CONFIG_FILE = os.environ.get("GRANET_TRADEOFF_CONFIG", "config/tradeoff.yaml")
TRADEOFF_POINT = "results/tradeoff/points/{setting}/N{n}.nc"
TRADEOFF_FIGURES = ["results/figures/tradeoff.png", "results/figures/tradeoff.pdf"]
TRADEOFF_CODE = source_files("dem", "network", "study", "thresholds.py", "io.py")

TRADEOFF_GRID = read_grid(TRADEOFF_CONFIG_FILE)
TRADEOFF_DESIGN = None
if TRADEOFF_GRID is not None:
    try:
        validate(TRADEOFF_GRID, "../schemas/tradeoff.schema.yaml")
    except WorkflowError as exc:
        raise WorkflowError(
            f"{TRADEOFF_CONFIG_FILE}: "
            f"{schema_error_message(TRADEOFF_GRID, 'workflow/schemas/tradeoff.schema.yaml', exc)}"
        )
    try:
        TRADEOFF_DESIGN = workflow_design(TRADEOFF_GRID, config)
    except TradeoffConfigError as exc:
        raise WorkflowError(f"invalid trade-study grid {TRADEOFF_CONFIG_FILE}: {exc}")


rule tradeoff_point:
    input:
        code=TRADEOFF_CODE,
    output:
        TRADEOFF_POINT,
    params:
        parameters=lambda w: require_design(
            TRADEOFF_DESIGN, TRADEOFF_CONFIG_FILE
        ).parameter_record(w.setting),
        seeds=lambda w: list(require_design(TRADEOFF_DESIGN, TRADEOFF_CONFIG_FILE).seeds),
        thresholds=lambda w: list(
            require_design(TRADEOFF_DESIGN, TRADEOFF_CONFIG_FILE).thresholds
        ),
    wildcard_constraints:
        setting=r"[A-Za-z0-9_.+\-]+",
    log:
        "results/logs/tradeoff/{setting}/N{n}.log",
    benchmark:
        "results/benchmarks/tradeoff/{setting}/N{n}.tsv"
    threads: 1
    script:
        "../scripts/tradeoff_point.py"


rule tradeoff_gather:
    input:
        points=lambda w: [
            TRADEOFF_POINT.format(setting=setting, n=n)
            for setting, n in require_design(
                TRADEOFF_DESIGN, TRADEOFF_CONFIG_FILE
            ).points()
        ],
        code=TRADEOFF_CODE,
    output:
        "results/tradeoff.nc",
    params:
        grid=TRADEOFF_GRID,
        reference=lambda w: require_design(
            TRADEOFF_DESIGN, TRADEOFF_CONFIG_FILE
        ).reference_parameters,
    log:
        "results/logs/tradeoff/gather.log",
    benchmark:
        "results/benchmarks/tradeoff/gather.tsv"
    script:
        "../scripts/tradeoff_gather.py"


rule tradeoff_report:
    input:
        "results/tradeoff.nc",
        code=source_files("study/tradeoff", "study/sweep.py", "figures.py"),
        # the same-moment paper/fast timing, when it was measured (a declared input, so that a
        # new measurement rewrites the document)
        timing=lambda wildcards: (
            ["results/tradeoff_timing.txt"] if Path("results/tradeoff_timing.txt").is_file() else []
        ),
    output:
        png=TRADEOFF_FIGURES[0],
        pdf=TRADEOFF_FIGURES[1],
        doc="results/tradeoff.md",
    log:
        "results/logs/tradeoff/report.log",
    benchmark:
        "results/benchmarks/tradeoff/report.tsv"
    script:
        "../scripts/tradeoff_report.py"


rule tradeoff:
    input:
        "results/tradeoff.nc",
        TRADEOFF_FIGURES,
        "results/tradeoff.md",
