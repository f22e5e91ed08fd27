"""The default (Hooke) law's packings, bit for bit: save them from one version of the code, compare
another version's against them.

    .venv/bin/python benchmarks/dem/law_bit_identity.py save /tmp/hooke-reference
    .venv/bin/python benchmarks/dem/law_bit_identity.py compare /tmp/hooke-reference
    .venv/bin/python benchmarks/dem/law_bit_identity.py compare --files /tmp/hooke-reference

The packings: ``simulate_packing(sample_parameters(S).replace(time_step=2e-4), 256, seed=k)`` for
S in A, B, C, E and k in 0, 1, and a periodic one (sample A with ``cell: periodic``, seed 0).
Every array of each dataset (data variables and coordinates) is stored; ``compare`` checks
``np.array_equal`` on each array and numeric attribute of the reference (the step counts among
them; the timings left out), and exits 1 on any difference or on one missing from the current
code's packing. Arrays and attributes the reference lacks (a coordinate or an attribute added
since) are listed as new, not counted as differences. ``--files`` compares the packings as
written to a packing file and read back (``granet.io.write_packing``, ``load_packing``): the
same arrays, plus the coordinates a packing file gives its dims.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

from granet.dem import sample_parameters, simulate_packing
from granet.io import load_packing, write_packing

N_GRAINS = 256
TIME_STEP = 2.0e-4
CASES = [(sample, {}, seed) for sample in "ABCE" for seed in (0, 1)] + [
    ("A", {"cell": "periodic"}, 0)
]


def case_name(sample: str, overrides: dict, seed: int) -> str:
    cell = overrides.get("cell", "default")
    return f"{sample}-{cell}-seed{seed}"


def packing_arrays(
    sample: str, overrides: dict, seed: int, through_file: bool = False
) -> tuple[dict, dict]:
    """(arrays, numeric attributes) of one packing, as simulated or as read back from its file."""
    params = sample_parameters(sample, overrides).replace(time_step=TIME_STEP)
    packing = simulate_packing(params, N_GRAINS, seed=seed)
    if through_file:
        with tempfile.TemporaryDirectory() as folder:
            packing = load_packing(write_packing(packing, Path(folder) / "packing.nc"))
    arrays = {f"var:{name}": np.asarray(packing[name].values) for name in packing.data_vars}
    arrays.update({f"coord:{name}": np.asarray(packing[name].values) for name in packing.coords})
    attrs = {
        name: value
        for name, value in packing.attrs.items()
        if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    }
    return arrays, attrs


def save(directory: Path) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    for case in CASES:
        arrays, attrs = packing_arrays(*case)
        np.savez(
            directory / f"{case_name(*case)}.npz",
            **arrays,
            **{f"attr:{name}": np.asarray(value) for name, value in attrs.items()},
        )
        print(f"{case_name(*case)}: {len(arrays)} arrays, steps {attrs.get('steps')}", flush=True)


# attributes that record how long a packing took to make, not what it is
_TIMINGS = ("attr:wall_seconds", "attr:cpu_seconds")


def compare(directory: Path, through_file: bool = False) -> int:
    failures = 0
    for case in CASES:
        name = case_name(*case)
        reference = np.load(directory / f"{name}.npz")
        arrays, attrs = packing_arrays(*case, through_file=through_file)
        current = {**arrays, **{f"attr:{key}": np.asarray(value) for key, value in attrs.items()}}
        # the reference's arrays and attributes are what must not change; one added since (a
        # coordinate of the packing file, a new protocol attribute) is reported, not a difference
        compared = [key for key in sorted(reference.files) if key not in _TIMINGS]
        differences = []
        for key in compared:
            if key not in current:
                differences.append(f"{key} missing")
            elif not np.array_equal(reference[key], current[key]):
                differences.append(key)
        new = sorted(key for key in set(current) - set(reference.files) if key not in _TIMINGS)
        steps = int(current["attr:steps"])
        arrays_compared = sum(1 for key in compared if not key.startswith("attr:"))
        attrs_compared = sum(1 for key in compared if key.startswith("attr:"))
        note = f"; new, not in the reference: {', '.join(new)}" if new else ""
        if differences:
            failures += 1
            print(f"{name}: DIFFERENT: {', '.join(differences)}{note}", flush=True)
        else:
            print(
                f"{name}: {arrays_compared} arrays and {attrs_compared} numeric attributes "
                f"bit-identical, {steps} steps{note}",
                flush=True,
            )
    print("all bit-identical" if failures == 0 else f"{failures} packing(s) differ")
    return 1 if failures else 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=("save", "compare"))
    parser.add_argument("directory", type=Path)
    parser.add_argument(
        "--files",
        action="store_true",
        help="compare the packings as written to a packing file and read back",
    )
    args = parser.parse_args(argv)
    if args.mode == "save":
        save(args.directory)
        return 0
    return compare(args.directory, through_file=args.files)


if __name__ == "__main__":
    sys.exit(main())
