"""``granet simulate``: one jammed packing of a sample, written as a packing netCDF file.

    granet simulate --sample A --n 2048 --seed 0 -o packing.nc [--config config.yaml]
                    [--set key=value ...] [--max-grains M] [--quiet]

With ``--config`` the parameters are those of the study workflow for that config
(``granet.study.config.simulation_overrides``: the defaults of granet.dem.parameters ← the config's
``dem:`` block ← ``presets.<preset>``, preset ``paper`` by default ← the config's
``samples.<sample>``), then the ``--set`` values. Without it the built-in sample table is used.
The packing records the sample name (attribute ``sample``, as the workflow's packings do), so that
``granet analyze`` and ``granet gather`` can place it in a dataset.

Before anything is simulated: ``--n`` is refused above ``--max-grains``, else above the config's
``limits.max_grains``, else above :data:`granet.limits.MAX_GRAINS` (as the workflow applies
``limits:``); the seed must be in 0..2^64 - 1 (every seed of that range runs); the output path is
checked; and a time step above the stability limit is refused as the workflow's config check
refuses it (:func:`granet.dem.integrate.check_time_step` for the lightest bulk disc), exit status
2. Integers (``--n``, ``--seed``, ``max_steps``, ``check_interval``, on the command line, in
``--set`` or in the config) may be written ``1e5`` (YAML 1.1 reads that as a string); a value that
is not a whole number is refused. Ctrl-C stops the run at the next progress report (exit status
130, nothing written); a second Ctrl-C stops it at once.
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Mapping
from typing import Any


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``granet simulate``."""
    parser = subparsers.add_parser(
        "simulate",
        help="simulate one jammed packing (DEM) and write it as netCDF",
        description="Compress a random gas of discs with walls of grains to a jammed packing.",
    )
    parser.add_argument("--sample", required=True, help="sample name (A-E, or one of the config)")
    # integers are read by granet.limits.integer_value in run (1e5 is a number; one-line refusals)
    parser.add_argument("--n", required=True, help="number of bulk grains")
    parser.add_argument("--seed", required=True, help="random seed, 0 to 2^64 - 1")
    parser.add_argument("-o", "--output", required=True, help="packing file to write (.nc)")
    parser.add_argument("--config", help="YAML config with dem:, samples: (and preset:/presets:)")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one parameter (repeatable), e.g. --set friction=0.25",
    )
    parser.add_argument(
        "--max-grains",
        default=None,
        help="largest --n accepted (default: the --config's limits.max_grains, else "
        "granet.limits.MAX_GRAINS = 1000000; raise it on a machine with the memory and time for "
        "more)",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)
    return parser


def parse_value(text: str) -> Any:
    """A --set value as YAML (numbers, true/false, strings). A '1e5'-style number, which YAML 1.1
    reads as a string, is converted where the parameters are checked (``sample_parameters`` for
    floats, :func:`coerce_integer_parameters` for integers)."""
    import yaml

    return yaml.safe_load(text)


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """``["key=value", ...]`` as a dict, with a clear error for a malformed item; integer
    parameters written ``1e5`` are integers (:func:`coerce_integer_parameters`)."""
    import yaml

    overrides: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set expects KEY=VALUE, got {item!r}")
        try:
            overrides[key.strip()] = parse_value(text.strip())
        except yaml.YAMLError as exc:
            problem = " ".join(str(exc).split())
            raise ValueError(f"--set {item!r}: the value is not valid YAML: {problem}") from None
    return coerce_integer_parameters(overrides)


def coerce_integer_parameters(values: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of a mapping of DEM parameters in which an integer parameter (``max_steps``,
    ``check_interval``) written as a numeric string of a whole number (``"1e5"``, which is how
    YAML 1.1 reads 1e5) is that integer, exactly as the workflow and ``--config`` read it
    (:func:`granet.study.config.integer_text`).

    Anything else (``1.5e0``, ``"many"``, other parameters, unknown keys) is kept as it is, for
    ``granet.dem.sample_parameters`` to refuse by name.
    """
    from granet.study.config import INTEGER_PARAMETERS, integer_text

    return {
        key: integer_text(value) if key in INTEGER_PARAMETERS else value
        for key, value in values.items()
    }


def config_parameters(config: dict, sample: str, overrides: dict[str, Any]):
    """The SimulationParameters of ``sample`` from a parsed config, as the workflow resolves them,
    with ``overrides`` (the ``--set`` values) applied last."""
    from granet.dem import sample_parameters
    from granet.study.config import CONFIG_KEYS, check_top_level_keys, simulation_overrides

    check_top_level_keys(config, CONFIG_KEYS, "config")
    base, sample_overrides = simulation_overrides(config, sample)
    return sample_parameters(sample, overrides, base, {sample: sample_overrides})


def check_stable_time_step(params, sample: str, n: int) -> None:
    """Refuse (ValueError: bad input, exit status 2) a time step the simulation would refuse at
    its start, with the simulation's own test (:func:`granet.dem.integrate.check_time_step` for
    the lightest of the n bulk discs), as the workflow's config check does."""
    from granet.dem.integrate import SimulationError
    from granet.dem.placement import check_protocol_time_step

    try:
        check_protocol_time_step(params, n)
    except SimulationError as exc:
        raise ValueError(
            f"parameter 'time_step' = {params.time_step!r} for sample {sample} at N = {n}: {exc}"
        ) from None


class _ProgressBar:
    """tqdm bar on stderr: percent done, phase, simulated time, packing fraction, pressure,
    ETA."""

    def __init__(self, description: str):
        from tqdm import tqdm

        self.bar = tqdm(
            total=100,
            desc=description,
            file=sys.stderr,
            leave=True,
            bar_format="{desc}: {percentage:5.1f}%|{bar}| {elapsed}<{remaining}{postfix}",
        )

    def __call__(self, info: dict) -> None:
        # tenths of a percent: the bar moves between reports of a slow run
        self.bar.n = round(100 * info["progress"], 1)
        self.bar.set_postfix_str(
            f"{info['phase']} t={info['time']:.2f} phi={info['packing_fraction']:.3f} "
            f"P={info['pressure']:.1f} Ek={info['kinetic_energy']:.1e}",
            refresh=False,
        )
        self.bar.refresh()

    def close(self) -> None:
        self.bar.close()


class _DeferredInterrupt:
    """Ctrl-C during a simulation stops it at the next progress report (every few thousand
    steps), a second Ctrl-C at once.

    An interrupt that lands while numba loads a compiled kernel from its cache (the first call of
    each kernel) leaves the kernel half-loaded, and calling it then crashes the process
    (segmentation fault); the progress callback runs between kernel calls, where stopping is safe.
    Where SIGINT is ignored (a background job) or this is not the main thread, nothing changes.
    """

    def __init__(self):
        self.pending = False
        self.previous = None

    def __enter__(self):
        try:
            if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
                self.previous = signal.signal(signal.SIGINT, self._handler)
        except ValueError:  # not the main thread: signals are not ours to handle
            self.previous = None
        return self

    def _handler(self, signum, frame):
        if self.pending:
            raise KeyboardInterrupt
        self.pending = True

    def check(self) -> None:
        """Raise KeyboardInterrupt if Ctrl-C was pressed."""
        if self.pending:
            raise KeyboardInterrupt

    def __exit__(self, *exc_info):
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)
        return False


def run(args: argparse.Namespace) -> int:
    """Simulate and write the packing. Bad input: one line on stderr, exit status 2 (from
    granet.cli.main); a failed simulation: one line, exit status 3."""
    from granet.cli import read_yaml
    from granet.limits import MAX_GRAINS, check_count, check_seed, integer_value

    n = integer_value(args.n, "--n")
    seed = check_seed(integer_value(args.seed, "--seed"), "--seed")
    config = None
    max_grains, knob = MAX_GRAINS, "--max-grains"
    if args.config:
        from granet.study.config import (
            CONFIG_KEYS,
            check_top_level_keys,
            coerce_config_numbers,
            study_limits,
        )

        config = read_yaml(args.config, "--config")
        check_top_level_keys(config, CONFIG_KEYS, "config")
        coerce_config_numbers(config)  # as the workflow reads it: max_grains: 1e5 is 100000
        # the config's limits, as the workflow applies them; --max-grains, given, overrides them
        max_grains = study_limits(config)["max_grains"]
        knob = f"--max-grains or limits.max_grains of --config {args.config}"
    if args.max_grains is not None:
        max_grains, knob = integer_value(args.max_grains, "--max-grains"), "--max-grains"
        if max_grains < 1:
            raise ValueError(f"--max-grains must be a positive integer, got {max_grains}")
    check_count(n, max_grains, "--n", knob)

    from granet.dem import SimulationError, sample_parameters
    from granet.dem.protocol import simulate_packing
    from granet.io import check_output_path, write_packing

    check_output_path(args.output, "-o")
    overrides = parse_overrides(args.overrides)
    if config is not None:
        params = config_parameters(config, args.sample, overrides)
    else:
        params = sample_parameters(args.sample, overrides)
    check_stable_time_step(params, args.sample, n)
    bar = None if args.quiet else _ProgressBar(f"{args.sample} N={n} seed={seed}")
    with _DeferredInterrupt() as interrupt:

        def progress(info: dict) -> None:
            interrupt.check()
            if bar is not None:
                bar(info)

        try:
            packing = simulate_packing(params, n, seed, progress)
        except SimulationError as exc:
            print(f"granet simulate: error: {exc}", file=sys.stderr)
            return 3
        finally:
            if bar is not None:
                bar.close()
    packing.attrs["sample"] = args.sample
    write_packing(packing, args.output)
    if not args.quiet:
        attrs = packing.attrs
        # a periodic cell has no walls: its controlled pressure is the contacts' virial
        pressure = (
            f"wall pressure {attrs['wall_pressure']:.2f}"
            if "wall_pressure" in attrs
            else f"virial pressure {attrs['pressure']:.2f}"
        )
        print(
            f"{args.output}: {n} grains, packing fraction {attrs['packing_fraction']:.4f}, "
            f"{pressure}, {attrs['steps']} steps, {attrs['wall_seconds']:.1f} s",
            file=sys.stderr,
        )
    return 0
