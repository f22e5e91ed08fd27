"""The protocol calibration: final pressure P* × quasi-static number u, every fidelity claim at
every point, the default chosen by the rule of docs/calibration.md (``snakemake --cores 2
calibration``, config/calibration.yaml).

Arévalo, Zuriguel & Maza (2007) compress "until a certain predefined threshold of force is
attained" and state neither the threshold nor the wall speed. The study's modules, in the order
the workflow uses them:

- :mod:`.design`: the config into a sweep of settings (P*, u) over cases;
- :mod:`.measure`: one point job (simulate, keep, analyze, measure every seed) and one setting's
  fidelity claims;
- :mod:`.gather`: every point and claim into results/calibration.nc;
- :mod:`.choice`: the rule (ranking, winner, convergence in u, Pareto front, time-step check);
- :mod:`.report`: results/calibration.md; its figure, results/figures/calibration.png, is drawn
  by :mod:`granet.figures.calibration` (the top layer: nothing here imports matplotlib).
"""

from granet.study.calibration.choice import choose, default_point, pareto_front, ranking
from granet.study.calibration.design import (
    CalibrationConfigError,
    CalibrationDesign,
    calibration_design,
    read_config,
    require_design,
    setting_name,
    wall_speed,
)
from granet.study.calibration.gather import DATASET_KIND, gather, write_dataset
from granet.study.calibration.measure import (
    load_claims,
    load_point,
    run_point,
    setting_claims,
    write_claims,
    write_point,
)
from granet.study.calibration.report import report

__all__ = [
    "DATASET_KIND",
    "CalibrationConfigError",
    "CalibrationDesign",
    "calibration_design",
    "choose",
    "default_point",
    "gather",
    "load_claims",
    "load_point",
    "pareto_front",
    "ranking",
    "read_config",
    "report",
    "require_design",
    "run_point",
    "setting_claims",
    "setting_name",
    "wall_speed",
    "write_claims",
    "write_dataset",
    "write_point",
]
