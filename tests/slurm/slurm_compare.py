"""Compare the outputs of two runs of the same workflow (cluster run against local run).

Used by ``.ci/slurm-check.sh``: the study run through Snakemake's Slurm executor must produce the
same files as a local run of the same config, and every netCDF file must hold the same variables,
dimensions, coordinates, dtypes, attributes and values (bit for bit, NaN where NaN). Only what
records the wall clock or the machine may differ: attributes and variables whose name says so
(``created``, ``elapsed_seconds``, ``wall_time``, ``hostname`` ...), see ``is_wall_clock_name``.

Command line::

    python slurm_compare.py RUN_A RUN_B [--dataset results/dataset.nc] [--ignore NAME ...]

exits 0 when the runs agree and 1 (listing every difference) when they do not.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np
import xarray as xr

# Names that record when, how long or where something ran. Matched on whole words of a
# snake_case name, so physics names such as wall_pressure or time_step are never matched.
WALL_CLOCK_WORDS = (
    "created",
    "creation",
    "date",
    "timestamp",
    "history",
    "hostname",
    "host",
    "elapsed",
    "seconds",
    "duration",
    "runtime",
    "wallclock",
    "walltime",
    "cputime",
)
WALL_CLOCK_PAIRS = (("wall", "clock"), ("wall", "time"), ("cpu", "time"), ("run", "time"))

# Run-specific trees that are not results: logs, benchmark timings, Snakemake's own state.
SKIPPED_TOP_DIRECTORIES = (".snakemake", "logs", "benchmarks")


def is_wall_clock_name(name: str) -> bool:
    """Tell whether an attribute or variable name records the wall clock or the machine.

    Parameters
    ----------
    name : str
        An attribute or variable name, in snake_case (``wall_time``), or lower camel case.

    Returns
    -------
    bool
        True when one word of the name is in ``WALL_CLOCK_WORDS`` or two consecutive words
        form a pair of ``WALL_CLOCK_PAIRS`` (``wall`` + ``time``); ``wall_pressure`` and
        ``time_step`` are physics and give False.
    """
    spaced = re.sub(r"([a-z0-9])([A-Z])", r"\1_\2", name).lower()
    words = [word for word in re.split(r"[^a-z0-9]+", spaced) if word]
    if any(word in WALL_CLOCK_WORDS for word in words):
        return True
    return any(pair in WALL_CLOCK_PAIRS for pair in zip(words, words[1:], strict=False))


def _attribute_equal(value_a, value_b) -> bool:
    """Exact equality of two netCDF attribute values (scalars, strings or arrays)."""
    array_a, array_b = np.asarray(value_a), np.asarray(value_b)
    if array_a.shape != array_b.shape or array_a.dtype.kind != array_b.dtype.kind:
        return False
    if array_a.dtype.kind in "fc":
        return bool(np.array_equal(array_a, array_b, equal_nan=True))
    return bool(np.array_equal(array_a, array_b))


def _compare_attributes(where: str, attrs_a: dict, attrs_b: dict, ignored: set[str]) -> list[str]:
    differences = []
    for key in sorted(set(attrs_a) | set(attrs_b)):
        if key in ignored or is_wall_clock_name(key):
            continue
        if key not in attrs_a or key not in attrs_b:
            side = "first" if key not in attrs_a else "second"
            differences.append(f"{where}: attribute {key!r} missing in the {side} run")
        elif not _attribute_equal(attrs_a[key], attrs_b[key]):
            differences.append(
                f"{where}: attribute {key!r} differs: {attrs_a[key]!r} != {attrs_b[key]!r}"
            )
    return differences


def compare_datasets(
    dataset_a: xr.Dataset, dataset_b: xr.Dataset, ignored: set[str] | frozenset = frozenset()
) -> list[str]:
    """List every difference between two datasets, ignoring wall-clock names.

    Parameters
    ----------
    dataset_a, dataset_b : xarray.Dataset
        The two datasets (loaded or lazily opened).
    ignored : set of str
        Further attribute or variable names to skip, beside those ``is_wall_clock_name`` finds.

    Returns
    -------
    list of str
        One human-readable line per difference: a variable or coordinate present in one only,
        different dimensions, shape, dtype or values (exact: NaN equals NaN, nothing else is
        tolerated), and differing global or per-variable attributes. Empty when equal.
    """
    differences: list[str] = []
    names_a = {str(name) for name in dataset_a.variables}
    names_b = {str(name) for name in dataset_b.variables}
    for name in sorted(names_a ^ names_b):
        side = "second" if name in names_a else "first"
        differences.append(f"variable {name!r} missing in the {side} run")
    if dict(dataset_a.sizes) != dict(dataset_b.sizes):
        differences.append(f"dimensions differ: {dict(dataset_a.sizes)} != {dict(dataset_b.sizes)}")
    for name in sorted(names_a & names_b):
        if name in ignored or is_wall_clock_name(name):
            continue
        variable_a, variable_b = dataset_a.variables[name], dataset_b.variables[name]
        if variable_a.dims != variable_b.dims or variable_a.shape != variable_b.shape:
            differences.append(
                f"variable {name!r}: dims {variable_a.dims}{variable_a.shape} != "
                f"{variable_b.dims}{variable_b.shape}"
            )
            continue
        if variable_a.dtype != variable_b.dtype:
            differences.append(f"variable {name!r}: dtype {variable_a.dtype} != {variable_b.dtype}")
            continue
        values_a, values_b = np.asarray(variable_a.values), np.asarray(variable_b.values)
        same = np.asarray(values_a == values_b)
        if values_a.dtype.kind in "fc":
            same |= np.isnan(values_a) & np.isnan(values_b)
        unequal = int(same.size - np.count_nonzero(same))
        if unequal:
            differences.append(f"variable {name!r}: {unequal} of {same.size} values differ")
        differences += _compare_attributes(
            f"variable {name!r}", dict(variable_a.attrs), dict(variable_b.attrs), set(ignored)
        )
    differences += _compare_attributes(
        "dataset", dict(dataset_a.attrs), dict(dataset_b.attrs), set(ignored)
    )
    return differences


def output_files(run_directory: Path) -> set[str]:
    """The result files of one run, as paths relative to the run directory.

    Parameters
    ----------
    run_directory : pathlib.Path
        The working directory of a Snakemake run.

    Returns
    -------
    set of str
        Every regular file below it except those under ``SKIPPED_TOP_DIRECTORIES`` (at any
        depth: ``results/logs`` is skipped as well as ``logs``), hidden Snakemake state, and
        Slurm's own job logs.
    """
    files = set()
    for path in run_directory.rglob("*"):
        relative = path.relative_to(run_directory)
        if not path.is_file() or any(part in SKIPPED_TOP_DIRECTORIES for part in relative.parts):
            continue
        files.add(relative.as_posix())
    return files


def compare_runs(
    run_a: Path, run_b: Path, dataset: str, ignored: set[str] | frozenset = frozenset()
) -> list[str]:
    """List every difference between the outputs of two runs of the same workflow.

    Parameters
    ----------
    run_a, run_b : pathlib.Path
        The two working directories.
    dataset : str
        Path of the study dataset relative to each run directory; it must exist in both.
    ignored : set of str
        Further attribute or variable names to skip.

    Returns
    -------
    list of str
        Files present in one run only, then, for the dataset and every other ``.nc`` file both
        runs wrote, the differences ``compare_datasets`` finds (prefixed by the file name).
        Other files (figures) are compared by presence only: their metadata hold dates.
    """
    files_a, files_b = output_files(run_a), output_files(run_b)
    differences = []
    for missing in sorted(files_a ^ files_b):
        side = "second" if missing in files_a else "first"
        differences.append(f"file {missing} missing in the {side} run")
    if dataset not in files_a or dataset not in files_b:
        differences.append(f"the dataset {dataset} was not written by both runs")
    for relative in sorted(files_a & files_b):
        if not relative.endswith(".nc"):
            continue
        with (
            xr.open_dataset(run_a / relative, decode_cf=False) as dataset_a,
            xr.open_dataset(run_b / relative, decode_cf=False) as dataset_b,
        ):
            for difference in compare_datasets(dataset_a, dataset_b, ignored):
                differences.append(f"{relative}: {difference}")
    return differences


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point: compare two run directories, print the verdict.

    Returns
    -------
    int
        0 when the runs agree, 1 otherwise.
    """
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run_a", type=Path, help="working directory of the first run")
    parser.add_argument("run_b", type=Path, help="working directory of the second run")
    parser.add_argument(
        "--dataset", default="results/dataset.nc", help="dataset path relative to each run"
    )
    parser.add_argument(
        "--ignore", action="append", default=[], help="another attribute/variable name to skip"
    )
    args = parser.parse_args(argv)
    differences = compare_runs(args.run_a, args.run_b, args.dataset, set(args.ignore))
    compared = sorted(name for name in output_files(args.run_a) if name.endswith(".nc"))
    if differences:
        print(f"{len(differences)} difference(s) between {args.run_a} and {args.run_b}:")
        for difference in differences:
            print(f"  {difference}")
        return 1
    print(f"equal: {len(compared)} netCDF file(s) compared, including {args.dataset}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
