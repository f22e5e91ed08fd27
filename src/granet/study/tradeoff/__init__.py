"""The speed/accuracy trade study: which DEM settings are cheaper, and what they cost in accuracy,
on the study's own ground.

A *case* is a (sample, N) of the study; a *setting* a set of DEM parameters applied to the study
config the way a preset is (``dem:`` ← the setting ← the sample's own overrides). Every setting is
simulated at its cases over the same seeds, the packings are analysed with
:func:`granet.network.analyze_packing`, and its quantities (:mod:`granet.study.tradeoff.measure`:
eight headlines — <k>(0), nodes/N, largest cluster and l* at f/<F> = 1, d_B(0), d_M(0.5),
triangles(0.5), φ — and a few more) are compared with those of the grid's reference, an
*accurate* setting finer than the paper's: the bias of the seed mean with its Welch interval and
in seed SDs of the reference, and a contract verdict per (setting, case)
(:mod:`granet.study.tradeoff.gather`). Cost: CPU time and steps per packing.

Settings (config/tradeoff.yaml, :func:`granet.study.tradeoff.design.expand_grid`): ``paper``
(always), named settings (the reference, a preset of config.yaml as it stands, a preset with a
candidate per-sample fix, combinations, a convergence check of the reference, reductions) and
one-knob variations around paper.

A preset is published with the contract it meets (:func:`granet.study.tradeoff.choice
.preset_contract`, the block for config.yaml's ``presets:``), and the study refuses a sample or
size its contract does not verify (``granet.study.design.check_preset_contract``).

The study runs on the shared sweep over cases (:mod:`granet.study.sweep`); one topic a module,
each imported on its own (this package imports none); the trade figure is drawn by
:mod:`granet.figures.tradeoff` (the top layer: nothing here imports matplotlib):

==============  ===============================================================================
``design``      config/tradeoff.yaml expanded into settings over cases (k_n scaling, checks)
``measure``     the quantities of a packing; run, write and read one (setting, sample, N) point;
                the study's packings a point analyses instead of simulating them
``gather``      every point gathered; biases, intervals, seed-SD units, the contract verdict
``choice``      knobs kept, preset contracts (the config.yaml block), the Pareto front
``cost``        a design's CPU and wall time estimated before it runs
``report``      results/tradeoff.md from the dataset
==============  ===============================================================================
"""
