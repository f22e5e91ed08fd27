"""The study layer: what runs, how each run is measured, and the datasets that hold the results.

The study of Arévalo, Zuriguel & Maza (2007) runs samples A–E at several sizes N with independent
seeds, computes the contact-network metrics of each packing over a grid of force thresholds
f/<F>, and averages over seeds. One topic a module (import the module you need; this package
imports none of them, so that each caller pays only for its own imports):

=================================  ============================================================
``granet.study.config``            config keys, presets, DEM-parameter resolution, readable errors
``granet.study.design``            what runs: StudyDesign, seed blocks, threshold batches, Fig. 1
``granet.study.blocks``            metric blocks: a seed block's metrics over a threshold batch
``granet.study.dataset``           gather blocks into the study dataset, its encoding and file
``granet.study.statistics``        seed mean and SEM, deviation from a reference
``granet.study.scaling``           finite-size scaling: f_c, ν, β/ν, γ/ν, τ, bootstrap over seeds
``granet.study.sweep``             the shared sweep: named DEM settings × N × seeds, run, gather
``granet.study.tradeoff``          the speed/accuracy trade study, built on the sweep
``granet.study.percolation``       the force-network percolation study, built on the sweep
``granet.study.fidelity``          the paper's statements against the dataset, one verdict rule
``granet.study.fidelity_report``   the rows written as results/fidelity.md and fidelity.html
``granet.study.paper``             the paper's values: section, words, our reading (one home)
``granet.study.calibration``       the protocol scan: final pressure × quasi-static number
``granet.study.topology``          persistence diagrams of the packings, distances between samples
``granet.study.diagram_matching``  exact bottleneck and W1 distances between diagrams
``granet.study.verify``            whether the code reproduces a study's stored results
=================================  ============================================================

The threshold grid of every form is read by :func:`granet.thresholds.parse_thresholds`.
"""
