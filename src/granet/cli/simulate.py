"""``granet simulate``: one jammed packing of a sample, written as a packing netCDF file.

    granet simulate --sample A --n 2048 --seed 0 -o packing.nc [--config config.yaml]
                    [--set key=value ...] [--quiet]

With ``--config`` the parameters are those of the study workflow for that config
(``granet.study.config.simulation_overrides``: the defaults of granet.dem.parameters ← the config's
``dem:`` block ← ``presets.<preset>``, preset ``paper`` by default ← the config's
``samples.<sample>``), then the ``--set`` values. Without it the built-in sample table is used.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``granet simulate``."""
    parser = subparsers.add_parser(
        "simulate",
        help="simulate one jammed packing (DEM) and write it as netCDF",
        description="Compress a random gas of discs with walls of grains to a jammed packing.",
    )
    parser.add_argument("--sample", required=True, help="sample name (A-E, or one of the config)")
    parser.add_argument("--n", type=int, required=True, help="number of bulk grains")
    parser.add_argument("--seed", type=int, required=True, help="random seed")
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
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)
    return parser


def parse_value(text: str) -> Any:
    """A --set value as YAML (numbers, true/false, strings). A '1e5'-style float, which YAML 1.1
    reads as a string, is converted where the parameters are checked (``sample_parameters``)."""
    import yaml

    return yaml.safe_load(text)


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """``["key=value", ...]`` as a dict, with a clear error for a malformed item."""
    overrides: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set expects KEY=VALUE, got {item!r}")
        overrides[key.strip()] = parse_value(text.strip())
    return overrides


def config_parameters(config: dict, sample: str, overrides: dict[str, Any]):
    """The SimulationParameters of ``sample`` from a parsed config, as the workflow resolves them,
    with ``overrides`` (the ``--set`` values) applied last."""
    from granet.dem import sample_parameters
    from granet.study.config import CONFIG_KEYS, check_top_level_keys, simulation_overrides

    check_top_level_keys(config, CONFIG_KEYS, "config")
    base, sample_overrides = simulation_overrides(config, sample)
    return sample_parameters(sample, overrides, base, {sample: sample_overrides})


class _ProgressBar:
    """tqdm bar on stderr: phase, simulated time, packing fraction, pressure, ETA."""

    def __init__(self, description: str):
        from tqdm import tqdm

        self.bar = tqdm(total=1000, desc=description, file=sys.stderr, unit="‰", leave=True)

    def __call__(self, info: dict) -> None:
        self.bar.n = int(1000 * info["progress"])
        self.bar.set_postfix_str(
            f"{info['phase']} t={info['time']:.2f} phi={info['packing_fraction']:.3f} "
            f"P={info['pressure']:.1f} Ek={info['kinetic_energy']:.1e}",
            refresh=False,
        )
        self.bar.refresh()

    def close(self) -> None:
        self.bar.close()


def run(args: argparse.Namespace) -> int:
    """Simulate and write the packing. Bad input: one line on stderr, exit status 2 (from
    granet.cli.main); a failed simulation: one line, exit status 3."""
    import yaml

    from granet.dem import SimulationError, sample_parameters
    from granet.dem.protocol import simulate_packing
    from granet.io import write_packing

    overrides = parse_overrides(args.overrides)
    if args.config:
        path = Path(args.config)
        if not path.is_file():
            raise FileNotFoundError(f"config file {path} not found")
        with open(path) as handle:
            config = yaml.safe_load(handle) or {}
        params = config_parameters(config, args.sample, overrides)
    else:
        params = sample_parameters(args.sample, overrides)
    progress = None if args.quiet else _ProgressBar(f"{args.sample} N={args.n} seed={args.seed}")
    try:
        packing = simulate_packing(params, args.n, args.seed, progress)
    except SimulationError as exc:
        print(f"granet simulate: error: {exc}", file=sys.stderr)
        return 3
    finally:
        if progress is not None:
            progress.close()
    write_packing(packing, args.output)
    if not args.quiet:
        attrs = packing.attrs
        print(
            f"{args.output}: {args.n} grains, packing fraction {attrs['packing_fraction']:.4f}, "
            f"wall pressure {attrs['wall_pressure']:.2f}, {attrs['steps']} steps, "
            f"{attrs['wall_seconds']:.1f} s",
            file=sys.stderr,
        )
    return 0
