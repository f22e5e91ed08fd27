"""Plotting, the top layer of granet: the paper's ten figures and the figures beyond it
(:mod:`granet.figures.paper`), built on :mod:`granet.figures.base`. The study code below never
imports this package; plots of the sub-studies live here beside the paper's.

The names of :mod:`granet.figures.paper` are re-exported, so ``from granet.figures import
make_figures`` keeps working.
"""

from granet.figures.base import F_LABEL, MARKERS, new_figure, save_figure
from granet.figures.paper import (
    CLUSTER_FIGURE_THRESHOLD,
    DATASET_FIGURES,
    DIMENSION_VARIANTS,
    REFERENCE_SLOPE,
    default_line_width,
    draw_force_network,
    figure01,
    figure02,
    figure03,
    figure04,
    figure05,
    figure06,
    figure07,
    figure08,
    figure09,
    figure10,
    figure_dimension_estimators,
    figure_rigidity,
    figure_topology,
    load_study_dataset,
    log_binned,
    make_figures,
    run_samples,
    run_sizes,
)

__all__ = [
    "CLUSTER_FIGURE_THRESHOLD",
    "DATASET_FIGURES",
    "DIMENSION_VARIANTS",
    "F_LABEL",
    "MARKERS",
    "REFERENCE_SLOPE",
    "default_line_width",
    "draw_force_network",
    "figure01",
    "figure02",
    "figure03",
    "figure04",
    "figure05",
    "figure06",
    "figure07",
    "figure08",
    "figure09",
    "figure10",
    "figure_dimension_estimators",
    "figure_rigidity",
    "figure_topology",
    "load_study_dataset",
    "log_binned",
    "make_figures",
    "new_figure",
    "run_samples",
    "run_sizes",
    "save_figure",
]
