"""Force thresholds f/<F>: the one parser of every form a threshold grid is written in.

A contact is an edge of the network at threshold f when its normal force exceeds f <F>
(Arévalo, Zuriguel & Maza 2007, Sec. II). Grids come in three forms, all read by
:func:`parse_thresholds`:

* numbers: a scalar or a sequence ``[0, 0.5, 1]`` (``granet.network.analyze_packing``);
* text: ``"start:stop:step"`` (stop included) or an increasing comma list ``"0,0.5,1"``
  (``granet analyze``); numbers written as float does, without ``_`` (``1_0`` is refused);
* a config mapping ``{ranges: [{start, stop, step}, ...], values: [...]}`` (``config.yaml
  thresholds:``, ``config/tradeoff.yaml``), every number an exact multiple of 0.001.

Grids are bounded (:mod:`granet.limits`): a threshold is at most :data:`MAX_THRESHOLD` f/<F>, and a
range text or config grid that would hold more than ``limit`` thresholds (default
:data:`MAX_THRESHOLDS`) is refused from its start, stop and step, before any value is generated.

This module needs numpy (and granet.limits) only, so that the network layer can use it without
the study layer.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from granet.limits import MAX_THRESHOLD, MAX_THRESHOLDS

__all__ = [
    "DEFAULT_THRESHOLDS",
    "DEFAULT_THRESHOLD_TEXT",
    "THRESHOLD_LIMIT_KNOBS",
    "THRESHOLD_RESOLUTION",
    "ThresholdError",
    "parse_thresholds",
    "threshold_grid",
    "threshold_milli",
    "threshold_to_milli",
]

#: how a threshold-count limit is raised, named in the refusal when the caller names none
THRESHOLD_LIMIT_KNOBS = (
    "the study config's limits.max_thresholds or granet analyze --max-thresholds"
)

#: config grids are held as integer multiples of 1/THRESHOLD_RESOLUTION (f/<F> in thousandths)
THRESHOLD_RESOLUTION = 1000

#: the default grid of ``granet analyze`` and ``analyze_packing``: f/<F> = 0, 0.05, ..., 3
DEFAULT_THRESHOLD_TEXT = "0:3:0.05"


class ThresholdError(ValueError):
    """A threshold grid of the wrong form; the message names the key or text that holds it."""


def threshold_to_milli(value: Any, key: str) -> int:
    """f/<F> as an integer number of thousandths, refusing values that are not on that grid.

    Parameters
    ----------
    value : a threshold (int or float, 0 <= value <= :data:`granet.limits.MAX_THRESHOLD`)
    key : the config key it came from, for the error message

    Returns
    -------
    int : round(1000 * value), after checking |1000 * value - round(1000 * value)| < 1e-6
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ThresholdError(f"{key}: expected a number f/<F> >= 0, got {value!r}")
    if not math.isfinite(value) or value < 0:
        raise ThresholdError(f"{key}: expected a finite number f/<F> >= 0, got {value!r}")
    _check_maximum(value, key)
    scaled = value * THRESHOLD_RESOLUTION
    milli = round(scaled)
    if abs(scaled - milli) > 1e-6:
        raise ThresholdError(
            f"{key}: {value!r} is not a multiple of 0.001 (thresholds are exact thousandths)"
        )
    return int(milli)


def threshold_grid(
    spec: Any, limit: int = MAX_THRESHOLDS, knob: str = THRESHOLD_LIMIT_KNOBS
) -> np.ndarray:
    """The config form: the sorted union of ranges and single values, in thousandths of f/<F>.

    Parameters
    ----------
    spec : ``{"ranges": [{"start": a, "stop": b, "step": h}, ...], "values": [v1, v2, ...]}``;
        each range holds a, a + h, ..., up to and including b (when b - a is a multiple of h);
        ``values`` must be strictly increasing. All numbers are multiples of 0.001.
    limit : the most thresholds the grid may hold, counted before repeats are removed
        (floor((b - a)/h) + 1 per range, plus the values); checked before any range is expanded
    knob : how the user raises ``limit``, named in the refusal

    Returns
    -------
    numpy int64 array of distinct thresholds in thousandths, ascending.

    Raises
    ------
    ThresholdError naming the key (``thresholds.ranges[0].step``, ...) and the expected form.
    """
    if not isinstance(spec, Mapping):
        raise ThresholdError(
            "thresholds: expected a mapping {ranges: [{start, stop, step}, ...], values: [...]}"
        )
    unknown = sorted(set(spec) - {"ranges", "values"})
    if unknown:
        raise ThresholdError(
            f"thresholds: unknown key(s) {', '.join(unknown)} (expected 'ranges' and 'values')"
        )
    ranges = spec.get("ranges", []) or []
    if not isinstance(ranges, list):
        raise ThresholdError("thresholds.ranges: expected a list of {start, stop, step}")
    values = spec.get("values", []) or []
    if not isinstance(values, list):
        raise ThresholdError("thresholds.values: expected a list of increasing numbers")
    # every range is checked and counted (a range object holds no values) before any is expanded
    expanded = [_range_milli(item, f"thresholds.ranges[{i}]") for i, item in enumerate(ranges)]
    _check_size(sum(len(r) for r in expanded) + len(values), limit, "thresholds", knob)
    grid: set[int] = set()
    for milli_range in expanded:
        grid.update(milli_range)
    previous = -1
    for index, value in enumerate(values):
        milli = threshold_to_milli(value, f"thresholds.values[{index}]")
        if milli <= previous:
            raise ThresholdError(
                f"thresholds.values[{index}]: thresholds out of order ({value!r} after "
                f"{values[index - 1]!r}; expected strictly increasing values)"
            )
        previous = milli
        grid.add(milli)
    if not grid:
        raise ThresholdError("thresholds: the grid is empty (give at least one range or value)")
    return np.array(sorted(grid), dtype=np.int64)


def threshold_milli(values: Any, key: str = "thresholds") -> np.ndarray:
    """Thresholds f/<F> (floats, e.g. from :func:`parse_thresholds`) as exact thousandths.

    Returns
    -------
    numpy int64 array round(1000 f), after checking that every f is within 1e-6 / 1000 of its
    thousandth (so ``threshold_milli(threshold_grid(spec) / 1000) == threshold_grid(spec)``).
    """
    values = np.asarray(values, dtype=np.float64)
    return np.array(
        [threshold_to_milli(float(v), f"{key}[{i}]") for i, v in enumerate(values)],
        dtype=np.int64,
    )


def _check_maximum(value: float, key: str) -> None:
    """Refuse a threshold above :data:`granet.limits.MAX_THRESHOLD`, naming ``key``."""
    if value > MAX_THRESHOLD:
        raise ThresholdError(
            f"{key}: {value!r} is above the largest threshold f/<F> = {MAX_THRESHOLD:g} "
            "(granet.limits.MAX_THRESHOLD: no force exceeds <F> times the number of contacts)"
        )


def _check_size(count: float, limit: int, key: str, knob: str) -> None:
    """Refuse a grid of ``count`` thresholds (an int, or inf) above ``limit``, naming ``key``
    and ``knob``."""
    if count > limit:
        shown = f"{count:d}" if isinstance(count, int) else "more than 10^308"
        raise ThresholdError(
            f"{key}: {shown} thresholds, above the limit of {limit} "
            f"(raise it with {knob} if this machine has the memory and time)"
        )


def _range_milli(item: Any, key: str) -> range:
    """The thousandths of one config range {start, stop, step} (stop included)."""
    if not isinstance(item, Mapping) or set(item) != {"start", "stop", "step"}:
        raise ThresholdError(f"{key}: expected a mapping with exactly start, stop, step")
    start = threshold_to_milli(item["start"], f"{key}.start")
    stop = threshold_to_milli(item["stop"], f"{key}.stop")
    step = threshold_to_milli(item["step"], f"{key}.step")
    if step <= 0:
        raise ThresholdError(f"{key}.step: expected a step > 0, got {item['step']!r}")
    if stop < start:
        raise ThresholdError(
            f"{key}: thresholds out of order, start {item['start']!r} > stop {item['stop']!r}"
            " (expected start <= stop)"
        )
    return range(start, stop + 1, step)


def _parse_text(text: str, limit: int, knob: str) -> np.ndarray:
    """``start:stop:step`` (stop included) or a comma list ``0,0.5,1`` (strictly increasing) as
    f/<F> values.

    The range form gives ``start + i * step`` for i = 0, 1, ... while the value is <= stop (to
    within 1e-9 step), rounded to 12 decimals so that 0:3:0.05 gives exactly 0.05, 0.1, ...
    Their count, floor((stop - start)/step + 1e-9) + 1, and that of a comma list are checked
    against ``limit`` before any value is generated.
    """
    text = text.strip()
    if not text:
        raise ThresholdError("empty --thresholds")
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise ThresholdError(f"--thresholds {text!r}: expected start:stop:step")
        start, stop, step = (
            _text_number(part, text, "start, stop and step must be numbers") for part in parts
        )
        if not (np.isfinite(start) and np.isfinite(stop) and np.isfinite(step)) or step <= 0:
            raise ThresholdError(f"--thresholds {text!r}: step must be positive and values finite")
        if stop < start:
            raise ThresholdError(f"--thresholds {text!r}: stop is below start")
        _check_maximum(stop, f"--thresholds {text!r}: stop")
        span = (stop - start) / step  # inf for a tiny step such as 1e-320
        count = math.floor(span + 1e-9) + 1 if math.isfinite(span) else math.inf
        _check_size(count, limit, f"--thresholds {text!r}", knob)
        return np.round(start + step * np.arange(count), 12)
    _check_size(text.count(",") + 1, limit, "--thresholds (a comma list)", knob)
    parts = text.split(",")
    values = [_text_number(part, text, "expected numbers separated by commas") for part in parts]
    # a list out of order is a slip (2,1 for 1,2) and would give an f axis that gather cannot
    # join with the others
    for index in range(1, len(values)):
        pair = values[index - 1 : index + 1]
        # NaN and Inf are left to parse_thresholds, which names them as such
        if all(math.isfinite(v) for v in pair) and not pair[1] > pair[0]:
            problem = "repeated" if pair[1] == pair[0] else "out of order"
            raise ThresholdError(
                f"--thresholds {text!r}: {parts[index].strip()} after "
                f"{parts[index - 1].strip()} is {problem} (expected increasing values)"
            )
    return np.asarray(values, dtype=np.float64)


def _text_number(part: str, text: str, expected: str) -> float:
    """One number of a ``--thresholds`` text, refusing what ``float`` would read but a person
    would not mean: ``1_0`` (float drops the underscore and reads 10)."""
    try:
        value = float(part)
    except ValueError:
        raise ThresholdError(f"--thresholds {text!r}: {expected}") from None
    if "_" in part:
        raise ThresholdError(
            f"--thresholds {text!r}: {part.strip()!r} holds an underscore, which float would "
            f"drop (reading {value:g}); write the number without it"
        )
    return value


def parse_thresholds(
    spec: Any, limit: int = MAX_THRESHOLDS, knob: str = THRESHOLD_LIMIT_KNOBS
) -> np.ndarray:
    """Thresholds f/<F> from any of their forms, as a float64 array.

    Parameters
    ----------
    spec : a number or a sequence of numbers (kept in the order given); a text
        ``"start:stop:step"`` or ``"0,0.5,1"`` (:func:`_parse_text`; the list increasing); or a
        config mapping
        ``{ranges, values}`` (:func:`threshold_grid`; ascending, each value the nearest double to
        its exact thousandth, i.e. milli / 1000).
    limit : the most thresholds a text or a mapping may describe (default
        :data:`granet.limits.MAX_THRESHOLDS`), checked before the values are generated; numbers
        the caller already holds are not counted
    knob : how the user raises ``limit`` (e.g. ``"--max-thresholds"``), named in the refusal

    Returns
    -------
    numpy float64 array, one-dimensional, non-empty, every value finite, 0 <= f <=
    :data:`granet.limits.MAX_THRESHOLD`, all distinct.

    Raises
    ------
    ThresholdError (a ValueError) naming the problem.

    Examples
    --------
    >>> parse_thresholds("0:1:0.5").tolist()
    [0.0, 0.5, 1.0]
    >>> parse_thresholds({"values": [0.25, 2]}).tolist()
    [0.25, 2.0]
    """
    if isinstance(spec, Mapping):
        return threshold_grid(spec, limit, knob) / THRESHOLD_RESOLUTION
    if isinstance(spec, str):
        values = _parse_text(spec, limit, knob)
    else:
        try:
            values = np.atleast_1d(np.asarray(spec, dtype=np.float64))
        except (TypeError, ValueError):
            raise ThresholdError(f"thresholds must be numbers f/<F> >= 0, got {spec!r}") from None
    if values.ndim != 1 or values.size == 0:
        raise ThresholdError("thresholds must be a non-empty one-dimensional list of numbers")
    for value in values:
        if not np.isfinite(value) or value < 0:
            raise ThresholdError(f"force threshold f/<F> must be finite and >= 0, got {value!r}")
        _check_maximum(float(value), "force threshold f/<F>")
    if np.unique(values).size != values.size:
        raise ThresholdError("thresholds must be distinct")
    return values


#: :data:`DEFAULT_THRESHOLD_TEXT` parsed: 61 values 0, 0.05, ..., 3
DEFAULT_THRESHOLDS = parse_thresholds(DEFAULT_THRESHOLD_TEXT)
