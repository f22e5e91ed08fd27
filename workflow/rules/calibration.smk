# The protocol calibration (issue 11, docs/calibration.md):
#
#     snakemake --cores 2 calibration
#
# Sample A over the target pressure P* and the two stopping rules of config/calibration.yaml, on
# the shared sweep (granet.study.sweep): one job per (setting, N), every seed in sequence.
# Another config file: environment variable GRANET_CALIBRATION_CONFIG.

import os

from granet.study.calibration import (
    CalibrationConfigError,
    calibration_design,
    read_config,
    require_design,
)

CALIBRATION_CONFIG_FILE = os.environ.get("GRANET_CALIBRATION_CONFIG", "config/calibration.yaml")
CALIBRATION_POINT = "results/calibration/points/{setting}/N{n}.nc"
CALIBRATION_CODE = source_files("dem", "network", "study/calibration.py", "study/sweep.py", "io.py")

CALIBRATION_CONFIG = read_config(CALIBRATION_CONFIG_FILE)
CALIBRATION_DESIGN = None
if CALIBRATION_CONFIG is not None:
    try:
        CALIBRATION_DESIGN = calibration_design(CALIBRATION_CONFIG, config)
    except CalibrationConfigError as exc:
        raise WorkflowError(f"invalid calibration config {CALIBRATION_CONFIG_FILE}: {exc}")


rule calibration_point:
    input:
        code=CALIBRATION_CODE,
    output:
        CALIBRATION_POINT,
    params:
        parameters=lambda w: require_design(CALIBRATION_DESIGN, CALIBRATION_CONFIG_FILE).parameter_record(w.setting),
        seeds=lambda w: list(require_design(CALIBRATION_DESIGN, CALIBRATION_CONFIG_FILE).seeds),
        thresholds=lambda w: list(require_design(CALIBRATION_DESIGN, CALIBRATION_CONFIG_FILE).thresholds),
    wildcard_constraints:
        setting=r"[A-Za-z0-9_.+\-]+",
    log:
        "results/logs/calibration/{setting}/N{n}.log",
    benchmark:
        "results/benchmarks/calibration/{setting}/N{n}.tsv"
    threads: 1
    script:
        "../scripts/calibration_point.py"


rule calibration_gather:
    input:
        points=lambda w: [
            CALIBRATION_POINT.format(setting=setting, n=n)
            for setting, n in require_design(CALIBRATION_DESIGN, CALIBRATION_CONFIG_FILE).points()
        ],
        code=CALIBRATION_CODE,
    output:
        "results/calibration.nc",
    params:
        config=CALIBRATION_CONFIG,
    log:
        "results/logs/calibration/gather.log",
    script:
        "../scripts/calibration_gather.py"


rule calibration_report:
    input:
        "results/calibration.nc",
        code=source_files("study/calibration.py"),
    output:
        png="results/figures/calibration.png",
        doc="results/calibration.md",
    log:
        "results/logs/calibration/report.log",
    script:
        "../scripts/calibration_report.py"


rule calibration:
    input:
        "results/calibration.nc",
        "results/figures/calibration.png",
        "results/calibration.md",
