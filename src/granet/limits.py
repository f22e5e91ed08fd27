"""Documented size limits: inputs beyond them are refused before anything is allocated.

A typing slip (one zero too many in a grain count) should give a one-line refusal, not minutes of
allocation followed by a crash or the kernel's out-of-memory killer. Each limit is the default of
an explicit knob that raises it for big machines; the checks name both the value and the knob.

Limit (default), study config key, command-line option:

* bulk grains N of one packing (:data:`MAX_GRAINS`, 10^6): ``limits.max_grains`` (each N of
  ``sizes:``), ``granet simulate --max-grains``;
* seeds of a study (:data:`MAX_SEEDS`, 10^4): ``limits.max_seeds`` (``seeds:``, count or list);
* thresholds of one grid (:data:`MAX_THRESHOLDS`, 10^4): ``limits.max_thresholds``
  (``thresholds:``), ``granet analyze --max-thresholds``;
* jobs of a study workflow, simulations plus metric jobs (:data:`MAX_JOBS`, 10^5):
  ``limits.max_jobs``;
* compact-box-burning realisations of one analysis (:data:`MAX_CBB_TRIALS`, 10^3):
  ``granet analyze --max-cbb-trials``.

Two bounds are fixed: a seed is at most :data:`MAX_SEED` (it is stored as an unsigned 64-bit
attribute; the seeds seed, seed + 1, ... that an analysis draws must end within it and not cross
2^63, :func:`check_seed_span`) and a threshold at most :data:`MAX_THRESHOLD` f/<F>. The study
config's ``limits:`` block is optional; :data:`LIMIT_DEFAULTS` are its defaults (and those of the
JSON schema).

Counts and seeds given as text or as YAML values are read by :func:`integer_value`: ``1e5`` is
100000 (YAML 1.1 reads ``1e5`` as a string), ``1.5e0`` is refused.
"""

from __future__ import annotations

import math
from decimal import Decimal, InvalidOperation
from typing import Any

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

#: the most compact-box-burning realisations one analysis may run unless raised (``granet analyze
#: --max-cbb-trials``). Each realisation is one covering per box size l_B at every threshold: about
#: 0.3 ms per threshold for a 200-grain network (1.5 µs a node), so 10^3 realisations of an
#: 8192-grain packing over the 61 default thresholds take some 10 minutes, 10^8 of them years
#: (and a list of 10^8 seeds, several GB, before the first). The study keeps 1 (plus 9 for the
#: minimal covering).
MAX_CBB_TRIALS = 1_000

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


#: where a seed stops fitting a signed 64-bit integer. The compiled box-covering kernel takes a
#: seed below 2^63 as a signed and one from it as an unsigned 64-bit integer, and a process keeps
#: the version it compiled first: a seed on the other side of 2^63 then overflows (OverflowError)
SIGNED_SEED_END = 2**63


def check_seed_span(value: int, count: int, name: str = "--seed", use: str = "") -> int:
    """Return ``value`` if the ``count`` seeds value, value + 1, ..., value + count - 1 that an
    analysis draws can all be passed to the compiled kernels, else raise ValueError naming
    ``name``, the span and the seeds that fit.

    The span must end at :data:`MAX_SEED` at the latest (the kernels hold a seed in 64 bits)
    and must not cross :data:`SIGNED_SEED_END` (one run passes them all to one compiled kernel,
    signed or unsigned).

    Parameters
    ----------
    value : the first seed
    count : how many consecutive seeds are drawn from it (>= 1)
    name : how the user gave ``value``
    use : what the seeds are for, named in the refusal (e.g. ``"the box coverings"``)
    """
    value = check_seed(value, name)
    count = int(count)
    last = value + count - 1
    purpose = f" for {use}" if use else ""
    if last > MAX_SEED:
        raise ValueError(
            f"{name} = {value}: seeds {value} to {last} would be drawn{purpose}, past the "
            f"largest seed 2^64 - 1; use {name} <= {MAX_SEED - count + 1}"
        )
    if value < SIGNED_SEED_END <= last:
        raise ValueError(
            f"{name} = {value}: seeds {value} to {last} would be drawn{purpose}, across 2^63, "
            f"where the compiled kernels go from signed to unsigned 64-bit seeds; use {name} <= "
            f"{SIGNED_SEED_END - count} or {name} >= {SIGNED_SEED_END}"
        )
    return value


#: an integer text with more digits than this is refused before it is converted (10^1000000000
#: would take gigabytes); far above every limit and seed
_MAX_INTEGER_DIGITS = 64


def integer_value(value: Any, name: str) -> int:
    """An integer count or seed from a command-line text or a YAML value.

    Parameters
    ----------
    value : an int; a float or a text (``"100000"``, ``"1e5"``, ``"2.5e3"``, as ``float`` reads
        them) whose value is a whole number, read exactly (``"18446744073709551615"`` is not
        rounded through a float); YAML 1.1 reads ``1e5`` as the string ``"1e5"``
    name : how the user gave it (``"--seed"``, ``"--set max_steps"``), for the refusal

    Returns
    -------
    int

    Raises
    ------
    ValueError naming ``name`` and the value: not a number, not a whole number, a boolean.
    """
    if isinstance(value, bool):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        if not math.isfinite(value) or value != math.floor(value):
            raise ValueError(f"{name} must be an integer, got {value!r}")
        return int(value)
    if not isinstance(value, str):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    try:
        number = Decimal(value.strip())
    except InvalidOperation:
        raise ValueError(f"{name} must be an integer, got {value!r}") from None
    if not number.is_finite() or number != number.to_integral_value():
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if number.adjusted() >= _MAX_INTEGER_DIGITS:
        raise ValueError(f"{name} = {value!r} is far above any count or seed granet accepts")
    return int(number)
