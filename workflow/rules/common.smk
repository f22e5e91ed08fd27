# Shared definitions: config check, the study design, code dependencies, file names.

from pathlib import Path

import granet
from granet.study.config import (
    StudyConfigError,
    check_results_location,
    coerce_config_numbers,
    config_record,
    parameter_record,
    schema_error_message,
    simulation_parameters,
)
from granet.study.design import figure_packing, study_design
from granet.thresholds import THRESHOLD_RESOLUTION
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate


# 0. numbers coerced as granet simulate --config reads them (1e5, a string in YAML 1.1, is a
# number: DEM parameters, seeds, sizes, limits), 1. JSON schema (fills in the workflow defaults),
# 2. semantic check (limits, stable time steps, the results folder inside the project directory,
# not an existing file): all before any job runs.
coerce_config_numbers(config)
try:
    validate(config, "../schemas/config.schema.yaml")
except WorkflowError as exc:
    raise WorkflowError(schema_error_message(config, "workflow/schemas/config.schema.yaml", exc))
try:
    DESIGN = study_design(config)
    # relative results folders are relative to the working directory (snakemake --directory)
    check_results_location(DESIGN.results, Path.cwd())
except StudyConfigError as exc:
    raise WorkflowError(f"invalid config: {exc}")


# The granet source each step depends on is declared as its input, so that edits rerun it
# (Snakemake does not track modules imported by scripts). The tree next to the Snakefile is the
# one tracked; without it, the installed package.
SOURCE = Path(workflow.basedir) / "src" / "granet"
if not SOURCE.is_dir():
    SOURCE = Path(granet.__file__).resolve().parent


def source_files(*names):
    """The .py files of the given granet subpackages or modules, sorted."""
    found = []
    for name in names:
        path = SOURCE / name
        found.extend(sorted(path.rglob("*.py")) if path.is_dir() else [path])
    return [str(p) for p in found if p.exists()]


DEM_CODE = source_files("dem")
# dem/parameters.py: the DEM parameters a metric block records and gather checks
NETWORK_CODE = source_files(
    "network", "thresholds.py", "study/__init__.py", "study/blocks.py", "dem/parameters.py"
)
GATHER_CODE = source_files(
    "thresholds.py",
    "io.py",
    "dem/parameters.py",
    *(f"study/{name}.py" for name in ("__init__", "config", "design", "blocks", "statistics", "dataset")),
    "study/topology.py",
    "network/topology.py",
)
FIGURES_CODE = source_files(
    *(f"figures/{name}.py" for name in ("__init__", "base", "curves", "paper", "beyond", "study")),
    "study/paper.py",
)

SAMPLE_PARAMETERS = {
    sample: parameter_record(simulation_parameters(config, sample))
    for sample in DESIGN.samples
}
SEED_BLOCKS = DESIGN.seed_blocks()
BATCHES = DESIGN.batches()

# the folder of every output of the study (config workflow.results, default "results"),
# normalised (results/ and ./results are results)
RESULTS = DESIGN.results
PACKING = f"{RESULTS}/packings/{{sample}}/N{{n}}/seed{{seed}}.nc"
METRICS = f"{RESULTS}/metrics/{{sample}}/N{{n}}/block{{block}}/f{{batch}}.nc"


def block_packings(wildcards):
    """Packing files of the seed block of a metric job."""
    return [
        PACKING.format(sample=wildcards.sample, n=wildcards.n, seed=seed)
        for seed in SEED_BLOCKS[int(wildcards.block)]
    ]


def batch_thresholds(wildcards):
    """Thresholds f/<F> of a batch (exact thousandths, as floats)."""
    return [milli / THRESHOLD_RESOLUTION for milli in BATCHES[wildcards.batch]]


METRIC_FILES = [
    METRICS.format(sample=sample, n=n, block=block, batch=batch)
    for sample, n, block, batch in DESIGN.metric_jobs()
]
FIGURE_SAMPLE, FIGURE_N, FIGURE_SEED = figure_packing(config, DESIGN)
FIGURE_NUMBERS = [f"{number:02d}" for number in range(1, 11)]
FIGURES = [f"{RESULTS}/figures/fig{number}.{ext}" for number in FIGURE_NUMBERS for ext in ("png", "pdf")]
FIGURES += [f"{RESULTS}/figures/topology.{ext}" for ext in ("png", "pdf")]
FIGURES += [f"{RESULTS}/figures/dimensions.{ext}" for ext in ("png", "pdf")]
FIGURES += [f"{RESULTS}/figures/rigidity.{ext}" for ext in ("png", "pdf")]
