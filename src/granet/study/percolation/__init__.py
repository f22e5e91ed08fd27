"""The force-network percolation study: does the contact network, thresholded at f/<F>, percolate
as random percolation does? (``snakemake --cores 2 percolation``, config/percolation.yaml)

Three claims are on record for the force networks of granular packings: a universality class of
their own (Ostojic, Somfai & Nienhuis, Nature 439, 828 (2006)), random percolation (Pathak et
al., PRE 96, 042901 (2017)) and no universality (Kovalcinova, Goullet & Kondic, PRE 93, 042903
(2016)). This study measures the exponents by finite-size scaling on packings in a periodic box
(``cell: periodic``: every grain a bulk grain, wrapping defined) and says, per sample and
exponent, whether the bootstrap interval holds the value of each claim.

The study's modules, in the order the workflow uses them:

- :mod:`.design`: the config into the sweep over (sample, N) cases (:func:`percolation_design`);
- :mod:`.measure`: one packing's measurement (:func:`measure_packing`: the exact sweep on the
  grid, the cluster census) and one (sample, N) point job with its file (:func:`run_point`);
- :mod:`.analysis`: the finite-size-scaling estimates per sample and their verdicts against
  random percolation and Ostojic et al. (:func:`scaling_estimates`, :func:`compatibility`);
- :mod:`.gather`: every point and the estimates in results/<name>.nc (:func:`gather`);
- :mod:`.report`: results/<name>.md. The two figures are drawn by
  :mod:`granet.figures.percolation`.
"""

from granet.study.percolation.analysis import (
    EXPONENTS,
    OSTOJIC,
    RANDOM_PERCOLATION,
    SAMPLE_ESTIMATES,
    SIZE_ESTIMATES,
    VERDICTS,
    compatibility,
    scaling_estimates,
)
from granet.study.percolation.design import (
    BOOTSTRAP_KEYS,
    CONFIG_KEYS,
    CRITICAL_ESTIMATES,
    DATASET_KIND,
    POINT_KIND,
    SETTING,
    WRAPPING_CHOICES,
    PercolationConfigError,
    PercolationDesign,
    percolation_design,
    read_config,
    require_design,
)
from granet.study.percolation.gather import gather, gather_points, load_dataset, write_dataset
from granet.study.percolation.measure import (
    CENSUS,
    CPU_SECONDS_PER_GRAIN,
    CURVES,
    PACKING_QUANTITIES,
    POINT_SCALARS,
    PackingMeasurement,
    load_point,
    measure_packing,
    point_dataset,
    point_resources,
    run_point,
    write_point,
)
from granet.study.percolation.report import EXPONENT_LABELS, report

__all__ = [
    "BOOTSTRAP_KEYS",
    "CENSUS",
    "CONFIG_KEYS",
    "CPU_SECONDS_PER_GRAIN",
    "CRITICAL_ESTIMATES",
    "CURVES",
    "DATASET_KIND",
    "EXPONENTS",
    "EXPONENT_LABELS",
    "OSTOJIC",
    "PACKING_QUANTITIES",
    "POINT_KIND",
    "POINT_SCALARS",
    "RANDOM_PERCOLATION",
    "SAMPLE_ESTIMATES",
    "SETTING",
    "SIZE_ESTIMATES",
    "VERDICTS",
    "WRAPPING_CHOICES",
    "PackingMeasurement",
    "PercolationConfigError",
    "PercolationDesign",
    "compatibility",
    "gather",
    "gather_points",
    "load_dataset",
    "load_point",
    "measure_packing",
    "percolation_design",
    "point_dataset",
    "point_resources",
    "read_config",
    "report",
    "require_design",
    "run_point",
    "scaling_estimates",
    "write_dataset",
    "write_point",
]
