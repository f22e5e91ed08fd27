# The protocol calibration (docs/calibration.md):
#
#     snakemake --cores 2 calibration
#
# The final pressure P* x the quasi-static number u of config/calibration.yaml, on the study's
# cases of that file and the study's threshold grid: one job per (setting, sample, N) running
# every seed in sequence (simulate, keep the packing, the full analysis, the scan's
# measurements), one claims job per setting (its blocks into a study dataset, every fidelity
# claim), then the dataset, the report and the figure, all under workflow.results. The design
# file is the one studies.calibration of the study config names (default config/calibration.yaml;
# another: --config studies='{calibration: config/other.yaml}').

from functools import partial

from granet.study.calibration import CalibrationConfigError, calibration_design, read_config
# (rule files share one namespace: the trade study's point_priority and require_design differ)
from granet.study.calibration.design import point_priority as calibration_point_priority
from granet.study.calibration.design import require_design as require_calibration_design
from granet.study.calibration.gather import claim_files, claim_jobs
from granet.study.config import study_file

try:
    CALIBRATION_CONFIG_FILE = study_file(config, "calibration")
except StudyConfigError as exc:
    raise WorkflowError(f"invalid config: {exc}")
CALIBRATION_DIR = f"{RESULTS}/calibration"
CALIBRATION_POINT = f"{CALIBRATION_DIR}/points/{{setting}}/{{sample}}/N{{n}}.nc"
CALIBRATION_BLOCK = f"{CALIBRATION_DIR}/blocks/{{setting}}/{{sample}}/N{{n}}.nc"
CALIBRATION_CLAIMS = f"{CALIBRATION_DIR}/claims/{{setting}}/{{scope}}.nc"
CALIBRATION_CODE = source_files("dem", "network", "study", "io.py", "thresholds.py")

# checked against the study config only when a calibration target is asked for, so that a study
# config the scan is not made for still runs its own targets
CALIBRATION_CONFIG = read_config(CALIBRATION_CONFIG_FILE)
CALIBRATION_DESIGN = None
CALIBRATION_ERROR = None
if CALIBRATION_CONFIG is not None:
    try:
        CALIBRATION_DESIGN = calibration_design(CALIBRATION_CONFIG, config)
    except CalibrationConfigError as exc:
        CALIBRATION_ERROR = f"invalid calibration config {CALIBRATION_CONFIG_FILE}: {exc}"

# the calibration design, or the error that stops a calibration target
calibration_design_or_stop = partial(
    require_calibration_design, CALIBRATION_DESIGN, CALIBRATION_CONFIG_FILE, CALIBRATION_ERROR
)


rule calibration_point:
    input:
        code=CALIBRATION_CODE,
    output:
        point=CALIBRATION_POINT,
        block=CALIBRATION_BLOCK,
        packings=directory(f"{CALIBRATION_DIR}/packings/{{setting}}/{{sample}}/N{{n}}"),
    params:
        parameters=lambda w: calibration_design_or_stop().parameter_record(w.setting, w.sample),
        seeds=lambda w: list(calibration_design_or_stop().seeds),
        thresholds=lambda w: list(calibration_design_or_stop().thresholds),
    wildcard_constraints:
        setting=r"P[0-9.e+]+_u[0-9.e+-]+(_dt[0-9.e+-]+)?",
    # the longest points first (granet.study.calibration.design.point_priority)
    priority:
        lambda w: calibration_point_priority(
            calibration_design_or_stop(), w.setting, w.sample, w.n
        )
    log:
        f"{RESULTS}/logs/calibration/{{setting}}/{{sample}}/N{{n}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/calibration/{{setting}}/{{sample}}/N{{n}}.tsv"
    threads: 1
    script:
        "../scripts/calibration_point.py"


rule calibration_claims:
    input:
        unpack(
            lambda w: claim_files(
                calibration_design_or_stop(), w.setting, w.scope, CALIBRATION_POINT, CALIBRATION_BLOCK
            )
        ),
        code=CALIBRATION_CODE,
    output:
        CALIBRATION_CLAIMS,
    wildcard_constraints:
        setting=r"P[0-9.e+]+_u[0-9.e+-]+(_dt[0-9.e+-]+)?",
        scope=r"scan|all",
    log:
        f"{RESULTS}/logs/calibration/{{setting}}/claims-{{scope}}.log",
    script:
        "../scripts/calibration_claims.py"


rule calibration_gather:
    input:
        points=lambda w: [
            CALIBRATION_POINT.format(setting=setting, sample=sample, n=n)
            for setting, sample, n in calibration_design_or_stop().points()
        ],
        claims=lambda w: [
            CALIBRATION_CLAIMS.format(setting=setting, scope=scope)
            for setting, scope in claim_jobs(calibration_design_or_stop())
        ],
        code=CALIBRATION_CODE,
    output:
        f"{RESULTS}/calibration.nc",
    params:
        config=CALIBRATION_CONFIG,
    log:
        f"{RESULTS}/logs/calibration/gather.log",
    script:
        "../scripts/calibration_gather.py"


rule calibration_report:
    input:
        f"{RESULTS}/calibration.nc",
        code=source_files("study/calibration", "figures/calibration.py"),
    output:
        png=report(
            f"{RESULTS}/figures/calibration.png",
            caption="../report/calibration.rst",
            category="Protocol scan",
        ),
        doc=f"{RESULTS}/calibration.md",
    log:
        f"{RESULTS}/logs/calibration/report.log",
    script:
        "../scripts/calibration_report.py"


rule calibration:
    input:
        f"{RESULTS}/calibration.nc",
        f"{RESULTS}/figures/calibration.png",
        f"{RESULTS}/calibration.md",
