"""Plotting, the top layer of granet; the study code below never imports this package.

======================  ===========================================================================
module                  content
======================  ===========================================================================
``base``                the Agg-canvas figure, the atomic save, the f/<F> label, the markers
``curves``              a study dataset's seed-mean curves against f/<F> (selection and drawing)
``paper``               the paper's ten figures (Fig. 1: one packing's force network)
``beyond``              beyond the paper: persistent homology, rigidity
``study``               every figure of the study from its dataset (``make_figures``)
``calibration``,        the sub-studies' plots
``percolation``,
``tradeoff``
======================  ===========================================================================

The names of the study's figures are re-exported here (``from granet.figures import
make_figures``); the sub-studies' plots are imported by their module's name.
"""

from granet.figures.base import F_LABEL, MARKERS, new_figure, save_figure
from granet.figures.beyond import figure_rigidity, figure_topology
from granet.figures.curves import run_samples, run_sizes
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
    log_binned,
)
from granet.figures.study import load_study_dataset, make_figures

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
