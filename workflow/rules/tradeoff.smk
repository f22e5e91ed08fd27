# The speed/accuracy trade study (issue 5, docs/tradeoff.md):
#
#     snakemake --cores 2 tradeoff
#
# Sample A over the grid of config/tradeoff.yaml: one knob at a time around the paper's settings
# (preset paper of config.yaml), plus named combinations and the engine's reductions. The grid file
# is read and checked here (workflow/schemas/tradeoff.schema.yaml, then granet.tradeoff.expand_grid:
# unknown knobs, unstable time steps, ... stop the workflow before any job), so the main config
# and its schema are untouched. Another grid file: environment variable GRANET_TRADEOFF_CONFIG.
#
# Granularity: one job per (setting, N) running every seed in sequence; a job then lasts minutes,
# so process start-up (imports, loading the compiled kernels: about 2 s) stays a few percent.

import os

import yaml
import granet.tradeoff as tradeoff


TRADEOFF_CONFIG_FILE = Path(os.environ.get("GRANET_TRADEOFF_CONFIG", "config/tradeoff.yaml"))
TRADEOFF_SCHEMA = "../schemas/tradeoff.schema.yaml"
TRADEOFF_POINT = "results/tradeoff/points/{setting}/N{n}.nc"
TRADEOFF_FIGURES = ["results/figures/tradeoff.png", "results/figures/tradeoff.pdf"]
TRADEOFF_DOC = "docs/tradeoff.md"
TRADEOFF_CODE = source_files("dem", "network", "study.py", "io.py", "tradeoff.py")


def _tradeoff_design():
    """(grid config, reference parameter record, design), or Nones without a grid file."""
    if not TRADEOFF_CONFIG_FILE.is_file():
        return None, None, None
    with open(TRADEOFF_CONFIG_FILE) as handle:
        grid = yaml.safe_load(handle) or {}
    try:
        validate(grid, TRADEOFF_SCHEMA)
    except WorkflowError as exc:
        schema = Path(workflow.current_basedir) / TRADEOFF_SCHEMA
        raise WorkflowError(
            f"{TRADEOFF_CONFIG_FILE}: " + study.schema_error_message(grid, schema, exc)
        )
    try:
        # the reference is always the paper's settings, whatever preset the study uses
        paper = study.simulation_parameters(dict(config, preset="paper"), grid.get("sample", "A"))
        reference = study.parameter_record(paper)
        design = tradeoff.expand_grid(grid, reference)
    except (study.StudyConfigError, tradeoff.TradeoffConfigError) as exc:
        raise WorkflowError(f"invalid trade-study config {TRADEOFF_CONFIG_FILE}: {exc}")
    return grid, reference, design


TRADEOFF_GRID, TRADEOFF_REFERENCE, TRADEOFF_DESIGN = _tradeoff_design()


def tradeoff_design():
    """The expanded grid; a clear error when the grid file is missing (only if targeted)."""
    if TRADEOFF_DESIGN is None:
        raise WorkflowError(
            f"the trade study needs its grid file {TRADEOFF_CONFIG_FILE} (not found); see "
            "docs/tradeoff.md"
        )
    return TRADEOFF_DESIGN


def tradeoff_points(wildcards):
    """Every (setting, N) point file of the grid."""
    return [TRADEOFF_POINT.format(setting=s, n=n) for s, n in tradeoff_design().points()]


rule tradeoff_point:
    input:
        code=TRADEOFF_CODE,
    output:
        TRADEOFF_POINT,
    params:
        parameters=lambda wildcards: tradeoff_design().parameter_record(wildcards.setting),
        seeds=lambda wildcards: list(tradeoff_design().seeds),
        thresholds=lambda wildcards: list(tradeoff_design().thresholds),
    wildcard_constraints:
        setting=r"[A-Za-z0-9_.+\-]+",
    log:
        "results/logs/tradeoff/{setting}/N{n}.log",
    benchmark:
        "results/benchmarks/tradeoff/{setting}/N{n}.tsv"
    threads: 1
    conda:
        "../envs/granet.yaml"
    script:
        "../scripts/tradeoff_point.py"


rule tradeoff_gather:
    input:
        points=tradeoff_points,
        code=TRADEOFF_CODE,
    output:
        "results/tradeoff.nc",
    params:
        config=lambda wildcards: (tradeoff_design(), TRADEOFF_GRID)[1],
        reference=lambda wildcards: (tradeoff_design(), TRADEOFF_REFERENCE)[1],
    log:
        "results/logs/tradeoff/gather.log",
    benchmark:
        "results/benchmarks/tradeoff/gather.tsv"
    conda:
        "../envs/granet.yaml"
    script:
        "../scripts/tradeoff_gather.py"


rule tradeoff_report:
    input:
        "results/tradeoff.nc",
        code=source_files("tradeoff.py"),
    output:
        png=TRADEOFF_FIGURES[0],
        pdf=TRADEOFF_FIGURES[1],
        doc=TRADEOFF_DOC,
    log:
        "results/logs/tradeoff/report.log",
    benchmark:
        "results/benchmarks/tradeoff/report.tsv"
    conda:
        "../envs/granet.yaml"
    script:
        "../scripts/tradeoff_report.py"


rule tradeoff:
    input:
        "results/tradeoff.nc",
        TRADEOFF_FIGURES,
        TRADEOFF_DOC,
