"""The speed/accuracy trade study: which DEM settings are cheaper, and what they cost in accuracy.

The reference is the paper's setting of one sample (A by default). Each *setting* changes some
DEM parameters of it; every setting is simulated at the same sizes N and seeds, the packings are
analysed with :func:`granet.network.analyze_packing`, and a few *headline* results are compared
with the reference (the six headline results of :mod:`granet.study.tradeoff.measure`: <k>,
P(3), f½, triangles per grain, d_B, φ) by the bias of the seed mean and its combined standard
error (:mod:`granet.study.tradeoff.dataset`). The cost of a setting is the wall-clock time, the
CPU time and the number of steps of its protocol.

Settings (config/tradeoff.yaml, :func:`granet.study.tradeoff.grid.expand_grid`):

* ``vary``: one-at-a-time variation; each value of each knob is one setting ``<knob>-<value>``.
  Varying ``normal_stiffness`` also scales both damping coefficients by s = √(k_n / k_n,ref)
  (``scale_damping_with_stiffness``, default true): the damping ratio ζ = γ / (2 √(k_n m_eff))
  and hence the restitution coefficient e = exp(−π ζ / √(1 − ζ²)) stay the reference's, and
  k_s/k_n is a parameter of its own, so it is kept too; and it divides the time step by s
  (``scale_time_step_with_stiffness``, default true), so that ω dt and γ dt / m, which set the
  accuracy and the stability of the explicit integration, stay the reference's (at the paper's
  damping, k_n = 1e6 with dt = 1e-4 never relaxes: the tangential dashpot is then at its
  explicit stability limit).
* ``settings``: named settings (combinations of knobs, the engine's reductions), each with its
  own reference (``paper`` unless told otherwise: a reduction is compared with the same scene
  without the reduction, and must agree to round-off).

The ``fast`` preset is the fastest *combination* setting whose headline results all stay within
seed error of the reference at every size (``choice.choose_fast``); ``choice.knob_candidates``
gives, per knob, the fastest single value within seed error (the material from which combinations
are built, see results/tradeoff.md).

The study runs on the shared sweep (:mod:`granet.study.sweep`); one topic a module, each imported
on its own (this package imports none, so the plotting module's matplotlib is paid only by the
report job):

==============  ===============================================================================
``grid``        config/tradeoff.yaml expanded into settings (k_n scaling, stability check)
``measure``     the headline results of a packing; run, write and read one (setting, N) point
``dataset``     every point gathered, deviations from the reference and their significance
``choice``      per-knob candidates and the ``fast`` preset
``report``      results/tradeoff.md from the dataset
``plot``        the trade figure
==============  ===============================================================================
"""
