"""Documented size limits: inputs beyond them are refused before anything is allocated.

A typing slip (one zero too many in a grain count) should give a one-line refusal, not minutes of
allocation followed by a crash or the kernel's out-of-memory killer. Each limit is the default of
an explicit knob that raises it for big machines; the checks name both the value and the knob.

Limit (default), study config key, command-line option:

* bulk grains N of one packing (:data:`MAX_GRAINS`, 10^6): ``limits.max_grains`` (each N of
  ``sizes:``), ``granet simulate --max-grains``;
* seeds of a study (:data:`MAX_SEEDS`, 10^4): ``limits.max_seeds`` (``seeds:``, count or list);
* thresholds of one grid (:data:`MAX_THRESHOLDS`, 10^4): ``limits.max_thresholds``
  (``thresholds:``), ``granet analyze --max-thresholds``.
* jobs of a study workflow, simulations plus metric jobs (:data:`MAX_JOBS`, 10^5):
  ``limits.max_jobs``.

Two bounds are fixed: a seed is at most :data:`MAX_SEED` (it is stored as an unsigned 64-bit
attribute) and a threshold at most :data:`MAX_THRESHOLD` f/<F>. The study config's ``limits:``
block is optional; :data:`LIMIT_DEFAULTS` are its defaults (and those of the JSON schema).
"""

from __future__ import annotations

#: the most bulk grains one simulation may have unless raised (``granet simulate --max-grains``).
#: The neighbour pair list alone takes about 220 bytes per grain (8 slots of pair indices, forces
#: and spring histories), so 10^6 grains need well over 200 MB and days of simulation; 10^7 grains
#: allocate 2.2 GB of pairs before the first step.
MAX_GRAINS = 1_000_000

#: the most seeds a study may run unless raised (``limits.max_seeds``). Each seed is one simulation
#: per (sample, N) and the workflow's job graph grows with it: 10^4 seeds of the paper's 9 (sample,
#: N) pairs are 90 000 simulations; 10^6 seeds stall Snakemake's graph building.
MAX_SEEDS = 10_000

#: the most thresholds f/<F> one grid may hold unless raised (``limits.max_thresholds``,
#: ``granet analyze --max-thresholds``). Every metric is computed at every threshold, and the
#: study's grid (config.yaml) has 79. The count of a range is computed from its start, stop and
#: step before any value is generated (``0:3:1e-9`` would be 3·10^9 values, 24 GB).
MAX_THRESHOLDS = 10_000

#: the most jobs (simulations plus metric jobs) a study workflow may have unless raised
#: (``limits.max_jobs``). Snakemake builds its graph before the first job: a dry run of the test
#: config with 1000 seeds (6000 jobs) took 11 s on a 2-core machine, with 5000 seeds (30 000 jobs)
#: 51 s, about 1.6 ms a job, so 10^5 jobs wait about 3 minutes. The count is computed from the
#: design (sizes × seeds, and sizes × seed blocks × threshold batches) before any job is listed,
#: so that a seed block of 1 and a batch width of 0.001 cannot ask for 10^8 metric jobs.
MAX_JOBS = 100_000

#: the largest threshold f/<F> accepted (fixed). f_max/<F> can never exceed the number of contacts
#: (f_max <= sum of forces = contacts · <F>), and in jammed packings the force distribution decays
#: exponentially, f_max/<F> of order 5–10; larger values are typing slips. The bound also keeps
#: every threshold, in thousandths (``granet.thresholds``), far inside a 64-bit integer.
MAX_THRESHOLD = 1.0e6

#: the optional ``limits:`` block of a study config: key -> default (the JSON schema's defaults)
LIMIT_DEFAULTS: dict[str, int] = {
    "max_grains": MAX_GRAINS,
    "max_seeds": MAX_SEEDS,
    "max_thresholds": MAX_THRESHOLDS,
    "max_jobs": MAX_JOBS,
}


def check_count(value: int, limit: int, name: str, knob: str) -> int:
    """Return ``value`` if ``1 <= value <= limit``, else raise ValueError naming both.

    Parameters
    ----------
    value : the requested count (e.g. the number of bulk grains)
    limit : the largest accepted value (e.g. :data:`MAX_GRAINS`)
    name : how the user gave the value, e.g. ``"--n"`` or ``"sizes.A"``
    knob : how the user raises the limit, e.g. ``"--max-grains"``
    """
    if isinstance(value, bool) or int(value) != value or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    if value > limit:
        raise ValueError(
            f"{name} = {value} is above the limit {limit} "
            f"(raise it with {knob} if this machine can hold it)"
        )
    return int(value)


#: the largest seed: seeds are stored as unsigned 64-bit netCDF attributes
MAX_SEED = 2**64 - 1


def check_seed(value: int, name: str = "--seed") -> int:
    """Return ``value`` if it is an integer in ``0..MAX_SEED``, else raise ValueError naming it."""
    if isinstance(value, bool) or int(value) != value or not 0 <= value <= MAX_SEED:
        raise ValueError(f"{name} must be an integer from 0 to 2^64 - 1, got {value!r}")
    return int(value)
