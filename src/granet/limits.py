"""Documented size limits: inputs beyond them are refused before anything is allocated.

A typing slip (one zero too many in a grain count) should give a one-line refusal, not minutes of
allocation followed by a crash or the kernel's out-of-memory killer. Each limit is the default of
an explicit knob that raises it for big machines; the checks name both the value and the knob.
"""

from __future__ import annotations

#: the most bulk grains one simulation may have unless raised (``granet simulate --max-grains``).
#: The neighbour pair list alone takes about 220 bytes per grain (8 slots of pair indices, forces
#: and spring histories), so 10^6 grains need well over 200 MB and days of simulation; 10^7 grains
#: allocate 2.2 GB of pairs before the first step.
MAX_GRAINS = 1_000_000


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
