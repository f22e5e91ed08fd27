# The speed/accuracy trade study (results/tradeoff.md):
#
#     snakemake --cores 2 tradeoff
#
# The settings of config/tradeoff.yaml (an accurate reference, paper, the presets of config.yaml,
# candidate per-sample fixes, single knobs) at the study's cases (sample, N), each applied to
# config.yaml the way a preset is. The grid file, the one studies.tradeoff of the study config
# names (default config/tradeoff.yaml; another: --config studies='{tradeoff: config/other.yaml}'),
# is read and checked here (workflow/schemas/tradeoff.schema.yaml, then
# granet.study.tradeoff.design: unknown knobs or samples, unstable time steps, ... stop the
# workflow before any job). Every output goes under workflow.results. Its cost before running it:
# workflow/scripts/tradeoff_cost.py --grid config/tradeoff.yaml.
#
# Granularity: one job per (setting, sample, N) running every seed in sequence, so that process
# start-up (imports, loading the compiled kernels: a few seconds) stays small against the
# simulations.

from functools import partial

from granet.study.config import plain_config, study_file
from granet.study.tradeoff.cost import point_priority
from granet.study.tradeoff.design import (
    TradeoffConfigError,
    read_grid,
    require_design as require_tradeoff_design,
    study_parts,
    workflow_design,
)
from granet.study.tradeoff.measure import study_packings


try:
    TRADEOFF_CONFIG_FILE = study_file(config, "tradeoff")
except StudyConfigError as exc:
    raise WorkflowError(f"invalid config: {exc}")
TRADEOFF_POINT = f"{RESULTS}/tradeoff/points/{{setting}}/{{sample}}/N{{n}}.nc"
TRADEOFF_DATASET = f"{RESULTS}/tradeoff.nc"
TRADEOFF_DOCUMENT = f"{RESULTS}/tradeoff.md"
TRADEOFF_FIGURES = [f"{RESULTS}/figures/tradeoff.png", f"{RESULTS}/figures/tradeoff.pdf"]
# the same-moment paper/fast timing (benchmarks/study/tradeoff_timing.py --out), when measured
TRADEOFF_TIMING = f"{RESULTS}/tradeoff_timing.txt"
TRADEOFF_CODE = source_files("dem", "network", "study", "thresholds.py", "io.py")

# the grid's form is checked at once; its settings against the study config (its samples,
# presets) only when a trade-study target is asked for, so that a study config the grid is not
# made for (config/test.yaml) still runs its own targets
TRADEOFF_GRID = read_grid(TRADEOFF_CONFIG_FILE)
TRADEOFF_DESIGN = None
TRADEOFF_ERROR = None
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
        TRADEOFF_ERROR = f"invalid trade-study grid {TRADEOFF_CONFIG_FILE}: {exc}"

# the trade design, or the error that stops a trade-study target (no grid, a bad grid); the rule
# files share one namespace, and calibration.smk has a require_design of its own
tradeoff_design = partial(
    require_tradeoff_design, TRADEOFF_DESIGN, TRADEOFF_CONFIG_FILE, TRADEOFF_ERROR
)


rule tradeoff_point:
    input:
        code=TRADEOFF_CODE,
        # the study's own packings where the setting is the study's (paper): analysed, not
        # simulated again (granet.study.tradeoff.measure.study_packings); else none
        packings=lambda w: study_packings(
            tradeoff_design(), w.setting, w.sample, w.n, SAMPLE_PARAMETERS, DESIGN.sizes,
            DESIGN.seeds, PACKING,
        ),
    output:
        TRADEOFF_POINT,
    params:
        parameters=lambda w: tradeoff_design().parameter_record(w.setting, w.sample),
        seeds=lambda w: list(tradeoff_design().setting_seeds(w.setting)),
        thresholds=lambda w: list(
            tradeoff_design().thresholds
        ),
    wildcard_constraints:
        setting=r"[A-Za-z0-9_.+\-]+",
    # the longest points first (granet.study.tradeoff.cost.point_priority), so that no core
    # waits at the end for a long reference point started last
    # (a point with the study's packings as input only analyses them)
    priority:
        lambda w, input: point_priority(
            tradeoff_design(), w.setting, w.sample, w.n, simulated=not input.packings
        )
    log:
        f"{RESULTS}/logs/tradeoff/{{setting}}/{{sample}}/N{{n}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/tradeoff/{{setting}}/{{sample}}/N{{n}}.tsv"
    threads: 1
    script:
        "../scripts/tradeoff_point.py"


rule tradeoff_gather:
    input:
        points=lambda w: [
            TRADEOFF_POINT.format(setting=setting, sample=sample, n=n)
            for setting, sample, n in tradeoff_design().points()
        ],
        code=TRADEOFF_CODE,
    output:
        TRADEOFF_DATASET,
    params:
        grid=TRADEOFF_GRID,
        # the blocks of config.yaml the settings are resolved from (dem, samples, presets)
        study=plain_config(study_parts(config)),
    log:
        f"{RESULTS}/logs/tradeoff/gather.log",
    benchmark:
        f"{RESULTS}/benchmarks/tradeoff/gather.tsv"
    script:
        "../scripts/tradeoff_gather.py"


rule tradeoff_report:
    input:
        TRADEOFF_DATASET,
        code=source_files(
            "study/tradeoff",
            "study/sweep.py",
            "study/statistics.py",
            "study/config.py",
            "figures/base.py",
            "figures/tradeoff.py",
        ),
        # the same-moment paper/fast timing, when it was measured (a declared input, so that a
        # new measurement rewrites the document)
        timing=lambda wildcards: [TRADEOFF_TIMING] if Path(TRADEOFF_TIMING).is_file() else [],
    output:
        png=report(
            TRADEOFF_FIGURES[0], caption="../report/tradeoff.rst", category="Trade study"
        ),
        pdf=TRADEOFF_FIGURES[1],
        doc=TRADEOFF_DOCUMENT,
    log:
        f"{RESULTS}/logs/tradeoff/report.log",
    benchmark:
        f"{RESULTS}/benchmarks/tradeoff/report.tsv"
    script:
        "../scripts/tradeoff_report.py"


rule tradeoff:
    input:
        TRADEOFF_DATASET,
        TRADEOFF_FIGURES,
        TRADEOFF_DOCUMENT,
