"""Whether the current code reproduces a study's stored results (``granet verify``).

Each check reruns part of a study in a temporary folder and compares what it gets with the
stored files, variable by variable, by the rule of :mod:`granet.reproducibility`: bit for bit,
except the values that are exact only to rounding across machines (fits, diagram distances),
which must agree to its relative tolerance. Timings and the commit that ran are left out.

- :func:`verify_study`: one seed block of one (sample, N) of the main study simulated again,
  each packing compared with its stored file, then its metric blocks with the stored ones and
  with the same cells of ``dataset.nc``; further single packings on request;
- :func:`verify_calibration`: points of the protocol scan simulated and analysed again;
- :func:`verify_tradeoff`: trade-study points recomputed with the parameters and thresholds the
  trade dataset records, and the preset contracts of the study config against the dataset.

Each reports one line per item as it goes (``report``, default: printed at once) and returns
whether everything was reproduced. Input that cannot be checked (a setting, case or seed that
the design does not run, a stored file that is missing) raises ValueError or FileNotFoundError
naming it, before anything is simulated.
"""

from __future__ import annotations

import copy
import tempfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from granet.reproducibility import Comparison, compare_arrays

__all__ = [
    "UNCOMPARED_ATTRS",
    "TIMINGS",
    "summarize",
    "verify_calibration",
    "verify_study",
    "verify_tradeoff",
]

#: packing attributes that differ from run to run or commit to commit
UNCOMPARED_ATTRS = ("wall_seconds", "cpu_seconds", "git_commit", "granet_version")

#: point variables that are measured times, not results
TIMINGS = ("wall_seconds", "cpu_seconds")

Report = Callable[[str], None]


def _print(line: str) -> None:
    print(line, flush=True)


def summarize(comparisons: Sequence[Comparison], problems: Sequence[str] = ()) -> str:
    """One phrase for the comparisons of several variables.

    Parameters
    ----------
    comparisons : verdicts of :func:`granet.reproducibility.compare_arrays`
    problems : further differences, each ``"<name>: <what>"`` (a variable one side lacks)

    Returns
    -------
    ``identical``, or ``DIFFERENT [<name>: <what differs>, ...]``; followed by
    ``; equal to rounding only: <names>`` where some agree only to rounding.
    """
    differ = [f"{v.name}: {v.describe()}" for v in comparisons if not v.ok]
    differ += list(problems)
    rounding = [v.name for v in comparisons if v.ok and not v.identical]
    summary = f"DIFFERENT {differ}" if differ else "identical"
    if rounding:
        summary += f"; equal to rounding only: {', '.join(rounding)}"
    return summary


def _require_files(paths: Sequence[Path], what: str) -> None:
    """FileNotFoundError naming every one of ``paths`` that is not a file."""
    missing = [str(p) for p in paths if not Path(p).is_file()]
    if missing:
        shown = ", ".join(missing[:5]) + (
            f" and {len(missing) - 5} more" if len(missing) > 5 else ""
        )
        raise FileNotFoundError(f"{what}: no such file: {shown}")


def _coerced(config: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of a study config with its numbers coerced as the workflow coerces them."""
    from granet.study.config import coerce_config_numbers

    if not isinstance(config, Mapping):
        raise ValueError("the study config: expected a mapping at the top level")
    config = copy.deepcopy(dict(config))
    coerce_config_numbers(config)
    return config


def _check_run(design, sample: str, n: int, where: str) -> None:
    """ValueError unless the study design runs ``sample`` at N = ``n``."""
    if sample not in design.samples:
        raise ValueError(
            f"{where}: the study runs no sample {sample!r} (runs {', '.join(design.samples)})"
        )
    if n not in design.sizes[sample]:
        sizes = ", ".join(map(str, design.sizes[sample]))
        raise ValueError(f"{where}: the study runs sample {sample} at N = {sizes}, not {n}")


def _compare_packing(new_path: Path, stored_path: Path, label: str, report: Report) -> bool:
    """Compare a regenerated packing with its stored file, array by array and attribute by
    attribute (:data:`UNCOMPARED_ATTRS` left out); report one line; True when identical."""
    from granet.io import load_packing

    new, stored = load_packing(new_path), load_packing(stored_path)
    shared = [k for k in stored.data_vars if k in new.data_vars]
    arrays = [
        k for k in shared if not np.array_equal(new[k].values, stored[k].values, equal_nan=True)
    ]
    only_stored = sorted(str(k) for k in stored.data_vars if k not in new.data_vars)
    only_new = sorted(str(k) for k in new.data_vars if k not in stored.data_vars)
    attrs = [
        k
        for k in new.attrs
        if k not in UNCOMPARED_ATTRS
        and k in stored.attrs
        and str(new.attrs[k]) != str(stored.attrs[k])
    ]
    unrecorded = sorted(k for k in new.attrs if k not in stored.attrs)
    differs = bool(arrays or attrs or only_stored or only_new)
    verdict = f"DIFFERENT arrays {arrays} attributes {attrs}" if differs else "identical"
    if only_stored:
        verdict += f"; not regenerated: {', '.join(only_stored)}"
    if only_new:
        verdict += f"; not in the stored file: {', '.join(only_new)}"
    note = f"; not recorded by the stored file: {', '.join(unrecorded)}" if unrecorded else ""
    report(
        f"packing {label} ({len(stored.data_vars)} arrays, "
        f"{stored.attrs['steps']} steps): {verdict}{note}"
    )
    return not differs


def _compare_block(block, other, label: str, report: Report) -> bool:
    """Compare a recomputed metric block with stored values (a block file, the dataset's
    cells), every variable both hold, ``other`` transposed and selected to ``block``'s
    coordinates; report one line; True when every variable agrees by its class and there is
    at least one to compare."""
    names = [k for k in block.data_vars if k in other.data_vars]
    verdicts, problems = [], []
    for name in names:
        mine = block[name]
        theirs = other[name].transpose(*mine.dims, ...)
        selection = {d: mine[d].values for d in mine.dims if d in mine.coords}
        if "s" in selection:
            # the study dataset keeps the cluster sizes up to the largest with a nonzero count
            # in any of its cells: every larger size counts 0
            theirs = theirs.reindex(s=selection.pop("s"), fill_value=0)
        try:
            theirs = theirs.sel(selection)
        except KeyError as exc:
            problems.append(f"{name}: the stored values lack coordinates ({exc})")
            continue
        verdicts.append(compare_arrays(name, mine.values, theirs.values))
    report(f"{label}: {len(names)} variables, {summarize(verdicts, problems)}")
    return bool(names) and not problems and all(v.ok for v in verdicts)


def verify_study(
    config: Mapping[str, Any],
    block: tuple[str, int],
    packings: Sequence[tuple[str, int, int]] = (),
    results: str | Path | None = None,
    report: Report = _print,
) -> bool:
    """Whether the current code reproduces the main study's packings, metric blocks and
    dataset.

    The first seed block of ``block`` = (sample, N) is regenerated whole: every packing of it
    simulated again with the config's parameters and compared, array by array and attribute by
    attribute (:data:`UNCOMPARED_ATTRS` left out), with ``<results>/packings/<sample>/N<N>/
    seed<k>.nc``; then its metric blocks (every threshold batch) computed from the regenerated
    packings and compared with ``<results>/metrics/<sample>/N<N>/block<b>/f<batch>.nc`` and with
    the same cells of ``<results>/dataset.nc`` by the rule of :mod:`granet.reproducibility`.
    Each (sample, N, seed) of ``packings`` is regenerated and compared alone. An attribute a
    stored packing does not record (written by a version without that knob) is listed, not
    counted as a difference.

    Parameters
    ----------
    config : the study config (config.yaml) that made the results
    block : (sample, N) whose first seed block is regenerated
    packings : further (sample, N, seed) packings
    results : the results folder (default: the config's ``workflow.results``)
    report : receives one line per packing and per comparison of a block

    Returns
    -------
    True when everything is reproduced.

    Raises
    ------
    ValueError for a (sample, N, seed) the config does not run or a bad config;
    FileNotFoundError naming the stored files that are missing (before anything runs).
    """
    import xarray as xr

    from granet.dem.protocol import simulate_packing
    from granet.io import write_packing
    from granet.study.blocks import analyze_block, load_block
    from granet.study.config import simulation_parameters
    from granet.study.design import study_design

    config = _coerced(config)
    design = study_design(config)
    root = Path(design.results if results is None else results)
    sample, n = block[0], int(block[1])
    _check_run(design, sample, n, f"block {sample}:{n}")
    for other, size, seed in packings:
        _check_run(design, other, int(size), f"packing {other}:{size}:{seed}")
        if int(seed) not in design.seeds:
            raise ValueError(
                f"packing {other}:{size}:{seed}: the study runs seeds "
                f"{design.seeds[0]}..{design.seeds[-1]}, not {seed}"
            )
    index, seeds = next(iter(design.seed_blocks().items()))

    def stored_packing(name: str, size: int, seed: int) -> Path:
        return root / "packings" / name / f"N{size}" / f"seed{seed}.nc"

    stored_blocks = {
        batch: root / "metrics" / sample / f"N{n}" / f"block{index}" / f"f{batch}.nc"
        for batch in design.batches()
    }
    dataset_path = root / "dataset.nc"
    _require_files(
        [stored_packing(sample, n, seed) for seed in seeds]
        + [stored_packing(s, int(size), int(seed)) for s, size, seed in packings]
        + list(stored_blocks.values())
        + [dataset_path],
        "the stored results",
    )
    reproduced = True
    with tempfile.TemporaryDirectory(prefix="granet-verify-study-") as folder:
        scratch = Path(folder)

        def regenerate(name: str, size: int, seed: int) -> Path:
            path = scratch / f"{name}-N{size}-seed{seed}.nc"
            params = simulation_parameters(config, name)
            write_packing(simulate_packing(params, size, seed), path)
            nonlocal reproduced
            reproduced &= _compare_packing(
                path, stored_packing(name, size, seed), f"{name}/N{size}/seed{seed}", report
            )
            return path

        paths = [regenerate(sample, n, seed) for seed in seeds]
        for other, size, seed in packings:
            regenerate(other, int(size), int(seed))
        with xr.open_dataset(dataset_path) as dataset:
            for batch, millis in design.batches().items():
                fresh = analyze_block(paths, seeds, [m / 1000 for m in millis], sample, n)
                stored = load_block(stored_blocks[batch])
                try:
                    cells = dataset.sel(sample=sample, N=n, seed=list(seeds), f=fresh["f"].values)
                except KeyError as exc:
                    raise ValueError(
                        f"{dataset_path}: no cells of {sample}/N{n}, seeds {list(seeds)} at "
                        f"f {batch} ({exc})"
                    ) from None
                label = f"{sample}/N{n} block {index}, f {batch}, against"
                for what, against in (("metric block", stored), (str(dataset_path), cells)):
                    reproduced &= _compare_block(fresh, against, f"{label} {what}", report)
    return reproduced


def verify_calibration(
    grid: Mapping[str, Any],
    study_config: Mapping[str, Any],
    settings: Sequence[str],
    sample: str = "A",
    n: int = 1024,
    results: str | Path | None = None,
    report: Report = _print,
) -> bool:
    """Whether the current code reproduces stored points of the protocol scan.

    Each named setting's point (``sample`` at N = ``n``, every seed of the scan) is simulated
    and analysed again and compared with ``<results>/calibration/points/<setting>/<sample>/
    N<n>.nc`` and ``<results>/calibration/blocks/...`` of a calibration run: every point
    variable but the timings (:data:`TIMINGS`), and every variable of the metric block, by the
    rule of :mod:`granet.reproducibility`.

    Parameters
    ----------
    grid : the calibration config (config/calibration.yaml)
    study_config : the study config (config.yaml): samples, DEM parameters, thresholds
    settings : grid settings, e.g. ``P3000_u0.05``
    sample, n : the case of the points
    results : the results folder (default: the study config's ``workflow.results``)
    report : receives one line per setting

    Returns
    -------
    True when every point is reproduced.

    Raises
    ------
    ValueError for a bad config, a setting the grid does not hold or a case it does not run;
    FileNotFoundError naming the stored files that are missing (before anything runs).
    """
    from granet.io import load_metrics, open_checked
    from granet.study.calibration import calibration_design, load_point, run_point
    from granet.study.calibration.measure import POINT_VARIABLES
    from granet.study.config import results_folder

    study_config = _coerced(study_config)
    design = calibration_design(grid, study_config)
    root = Path(results_folder(study_config) if results is None else results) / "calibration"
    n = int(n)
    where = {}
    for setting in settings:
        if setting not in design.names:
            raise ValueError(
                f"setting {setting!r}: not a setting of the calibration grid "
                f"(has {', '.join(design.names)})"
            )
        cases = design.setting(setting).cases
        if (sample, n) not in cases:
            runs = ", ".join(f"{s}:{size}" for s, size in cases)
            raise ValueError(f"setting {setting}: runs {runs}, not {sample}:{n}")
        where[setting] = f"{setting}/{sample}/N{n}.nc"
    _require_files(
        [root / kind / w for w in where.values() for kind in ("points", "blocks")],
        "the stored calibration points",
    )
    names = [name for name in [*POINT_VARIABLES, "local_slope"] if name not in TIMINGS]
    reproduced = True
    for setting in settings:
        with tempfile.TemporaryDirectory(prefix="granet-verify-calibration-") as folder:
            scratch = Path(folder)

            def seed_path(seed: int, folder: Path = scratch) -> Path:
                return folder / f"seed{seed}.nc"

            block, point = run_point(
                design.parameters(setting, sample), sample, n, design.seeds, design.thresholds,
                seed_path, setting,
            )  # fmt: skip
        stored = load_point(root / "points" / where[setting])
        block_path = root / "blocks" / where[setting]
        # the block of a point where no seed jammed is a file without variables or kind
        stored_block = open_checked(block_path)
        if not stored_block.attrs.get("no_jammed_seed"):
            stored_block = load_metrics(block_path)
        verdicts = [
            compare_arrays(name, point[name].values, stored[name].values)
            for name in names
            if name in stored.data_vars
        ]
        problems = [
            f"{name}: not in the stored point" for name in names if name not in stored.data_vars
        ]
        if block is None or not stored_block.data_vars:
            if block is None and stored_block.data_vars:
                problems.append("metric block: no recomputed seed jammed; the stored one has")
            elif block is not None:
                problems.append("metric block: recomputed seeds jammed; no stored one did")
        else:
            for name in stored_block.data_vars:
                if name not in block.data_vars:
                    problems.append(f"{name}: not in the recomputed metric block")
                    continue
                theirs = stored_block[name].transpose(*block[name].dims).values
                verdicts.append(compare_arrays(str(name), block[name].values, theirs))
        summary = summarize(verdicts, problems)
        report(f"{setting} {sample}/N{n}: {len(verdicts)} variables, {summary}")
        reproduced &= all(v.ok for v in verdicts) and not problems
    return reproduced


def verify_tradeoff(
    study_config: Mapping[str, Any],
    points: Sequence[tuple[str, str, int]] = (),
    seeds: Sequence[int] = (0,),
    contract: bool = False,
    dataset_path: str | Path | None = None,
    grid_path: str | Path | None = None,
    results: str | Path | None = None,
    config_name: str = "the study config",
    report: Report = _print,
) -> bool:
    """Whether the current code reproduces stored trade-study points, and whether the study
    config's preset contracts are the trade dataset's.

    Each (setting, sample, N) of ``points`` is recomputed for ``seeds`` and every quantity, the
    step count and the jammed flag compared with ``<results>/tradeoff/points/<setting>/<sample>/
    N<N>.nc``
    (with the point's slice of the dataset where the point file is not kept) by the rule of
    :mod:`granet.reproducibility`. The parameters and thresholds are those the dataset records
    (its ``design`` attribute: the paper's parameters per sample and each setting's changes), so
    the check is of the code, whatever the grid or the study config say now; where the current
    grid resolves a point to other parameters, that is reported too. ``contract``: every preset
    contract of the study config against the one the dataset measures
    (:func:`granet.study.tradeoff.choice.contract_mismatches`).

    Parameters
    ----------
    study_config : the study config (config.yaml)
    points : (setting, sample, N) to recompute
    seeds : the seeds recomputed at each point
    contract : also compare the preset contracts
    dataset_path : the trade dataset (default ``<results>/tradeoff.nc``)
    grid_path : the current grid (default: the study config's ``studies.tradeoff``)
    results : the results folder (default: the study config's ``workflow.results``)
    config_name : how the study config is named in the report
    report : receives one line per point and the contract's lines

    Returns
    -------
    True when every point is reproduced and (with ``contract``) every contract is the dataset's.

    Raises
    ------
    ValueError for nothing to check, or a setting, sample, case or seed the dataset does not
    hold; granet.io.GranetFileError for a missing or unreadable dataset.
    """
    import yaml

    from granet.dem import SimulationParameters
    from granet.study.config import results_folder, study_file
    from granet.study.sweep import case_label
    from granet.study.tradeoff.choice import contract_mismatches
    from granet.study.tradeoff.design import TradeoffConfigError, read_grid, workflow_design
    from granet.study.tradeoff.gather import load_tradeoff
    from granet.study.tradeoff.measure import QUANTITIES, load_point, run_point

    if not points and not contract:
        raise ValueError("give points (setting:sample:N) and/or --contract")
    seeds = [int(seed) for seed in seeds]
    study_config = _coerced(study_config)
    if grid_path is None:
        grid_path = study_file(study_config, "tradeoff")
    root = Path(results_folder(study_config) if results is None else results)
    if dataset_path is None:
        dataset_path = root / "tradeoff.nc"
    points_folder = root / "tradeoff" / "points"
    dataset = load_tradeoff(dataset_path)
    if "design" not in dataset.attrs:
        raise ValueError(f"{dataset_path}: records no design attribute (not a trade dataset?)")
    design = yaml.safe_load(dataset.attrs["design"])
    settings = {s["name"]: s for s in design["settings"]}
    dataset_seeds = {int(s) for s in dataset["seed"].values}
    unknown_seeds = sorted(set(seeds) - dataset_seeds)
    if points and unknown_seeds:
        raise ValueError(
            f"--seeds: {dataset_path} holds seeds {min(dataset_seeds)}..{max(dataset_seeds)}, "
            f"not {', '.join(map(str, unknown_seeds))}"
        )
    plans = []
    for setting, sample, n in points:
        point = f"{setting}:{sample}:{n}"
        if setting not in settings:
            raise ValueError(
                f"{point}: the dataset has no setting {setting!r} (has {', '.join(settings)})"
            )
        if sample not in design["paper_parameters"] or sample not in settings[setting]["changes"]:
            raise ValueError(
                f"{point}: the dataset does not run setting {setting} on sample {sample}"
            )
        path = Path(points_folder) / setting / sample / f"N{n}.nc"
        case = case_label(sample, int(n))
        if not path.is_file() and case not in {str(c) for c in dataset["case"].values}:
            raise ValueError(f"{point}: neither {path} nor a case {case} of {dataset_path}")
        plans.append((point, setting, sample, int(n), path, case))
    current = None
    try:
        grid = read_grid(grid_path)
        if grid is None:
            report(f"(no current grid {grid_path}: the points are not compared with it)")
        else:
            current = workflow_design(grid, study_config)
    except (TradeoffConfigError, TypeError) as exc:
        report(f"(the current grid {grid_path} does not expand on {config_name}: {exc})")
    reproduced = True
    for point, setting, sample, n, path, case in plans:
        record = dict(design["paper_parameters"][sample], **settings[setting]["changes"][sample])
        if current is not None and setting in current.names:
            try:
                now = current.parameter_record(setting, sample)
            except KeyError:
                now = None
            changed = sorted(k for k in record if now is not None and now.get(k) != record[k])
            if changed:
                report(f"{point}: the current grid gives other values of {', '.join(changed)}")
        if path.is_file():
            stored = load_point(path)
            missing = sorted(set(seeds) - {int(s) for s in stored["seed"].values})
            if missing:
                raise ValueError(f"{path}: holds no seed {', '.join(map(str, missing))}")
            stored = stored.sel(seed=seeds)
        else:
            stored = dataset.sel(setting=setting, case=case, seed=seeds)
        fresh = run_point(
            SimulationParameters(**record), n, seeds, design["thresholds"], setting, sample
        )
        verdicts = [
            compare_arrays(name, fresh[name].values, stored[name].values)
            for name in [*QUANTITIES, "steps", "jammed"]
        ]
        report(f"{point} seeds {seeds}: {summarize(verdicts)}")
        reproduced &= all(v.ok for v in verdicts)
    if contract:
        lines = contract_mismatches(study_config, dataset)
        report(
            "\n".join(lines)
            if lines
            else f"every preset contract of {config_name} is the dataset's"
        )
        reproduced &= not lines
    return reproduced
