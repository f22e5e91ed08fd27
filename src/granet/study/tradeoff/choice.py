"""Choices from the trade dataset: the knobs worth keeping, the presets' contracts, the Pareto
front of cost against error per sample.

* :func:`knob_candidates`: each one-knob setting with its speed-up over ``paper`` and whether
  it meets the contract on every case it is run at (only those are kept);
* :func:`preset_contract`: for a preset of the study config, the samples and sizes where it
  meets the contract, a measured per-sample fix where a ``fix`` setting meets it instead, and the
  worst measured bias where nothing does: the ``presets.<name>`` block for config.yaml
  (:func:`preset_block`);
* :func:`sample_tradeoff` and :func:`pareto_front`: per sample, each setting's cost (CPU time per
  packing summed over the sample's cases) and error (the largest |bias| / SD_ref over its
  headlines and cases), and which settings no other beats on both.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import xarray as xr
import yaml
from numpy.typing import ArrayLike

from granet.study.config import read_preset
from granet.study.tradeoff.design import PAPER
from granet.study.tradeoff.gather import family_confidence, reference_seed_count
from granet.study.tradeoff.measure import HEADLINES

__all__ = [
    "FRONT_KINDS",
    "contract_mismatches",
    "contract_rule",
    "family_level",
    "knob_candidates",
    "overrides_text",
    "pareto_front",
    "preset_block",
    "preset_contract",
    "sample_tradeoff",
    "speedup",
]

#: the kinds of setting that compete on the Pareto front (reductions change the scene or only
#: check round-off; a convergence setting measures the reference's own error)
FRONT_KINDS = ("reference", "paper", "preset", "fix", "single", "combination")


def _index(ds: xr.Dataset, name: str) -> int:
    return list(ds["setting"].values).index(name)


def speedup(ds: xr.Dataset, name: str, cost: str = "cpu_seconds", cases=None) -> float:
    """The speed-up of setting ``name`` over ``paper`` in ``cost`` (cpu_seconds or steps):
    Σ c[paper] / Σ c over the cases it is run at (or over ``cases``, indices), c the cost per
    packing (seed mean: settings run at different numbers of seeds compare)."""
    i = _index(ds, name)
    paper = _index(ds, PAPER)
    run = ds["run"].values[i].astype(bool)
    if cases is not None:
        run = run & np.isin(np.arange(run.size), list(cases))
    per_packing = ds[f"{cost}_per_packing"].values
    return float(np.sum(per_packing[paper][run]) / np.sum(per_packing[i][run]))


def knob_candidates(ds: xr.Dataset) -> dict[str, dict[str, Any]]:
    """Every one-knob setting with its verdict: kept when it meets the contract on every case it
    is run at.

    Returns
    -------
    setting name -> {"knob", "value", "kept" (bool), "failed" (case labels where the contract
    does not hold), "speedup_steps", "speedup_cpu"} (speed-ups over paper, summed over cases).
    """
    out: dict[str, dict[str, Any]] = {}
    for i, name in enumerate(ds["setting"].values):
        if ds["kind"].values[i] != "single":
            continue
        run = ds["run"].values[i].astype(bool)
        failed = [str(c) for c, r, m in zip(ds["case"].values, run, ds["contract_met"].values[i],
                                            strict=True) if r and not m]  # fmt: skip
        out[str(name)] = {
            "knob": str(ds["knob"].values[i]),
            "value": float(ds["value"].values[i]),
            "kept": not failed,
            "failed": failed,
            "speedup_steps": speedup(ds, str(name), "steps"),
            "speedup_cpu": speedup(ds, str(name), "cpu_seconds"),
        }
    return out


def _refusal(ds: xr.Dataset, i: int, cases: Sequence[int]) -> dict[str, Any]:
    """The worst failing case among ``cases`` of setting ``i``: its N, quantity, bias, the
    family-wise interval and the reference's SD."""
    ratio = np.abs(ds["worst_bias_sd"].values[i, list(cases)])
    ratio = np.where(np.isfinite(ratio), ratio, np.inf)
    j = list(cases)[int(np.argmax(ratio))]
    quantity = str(ds["worst_quantity"].values[i, j])
    bias = float(ds[f"{quantity}_bias"].values[i, j])
    half = float(ds[f"{quantity}_bias_halfwidth_family"].values[i, j])
    reference = _index(ds, str(ds["reference"].values[i]))
    return {
        "N": int(ds["N"].values[j]),
        "quantity": quantity,
        "bias": bias,
        "low": bias - half,
        "high": bias + half,
        "sd": float(ds[f"{quantity}_sd"].values[reference, j]),
    }


def preset_contract(ds: xr.Dataset, preset: str) -> dict[str, Any]:
    """The measured contract of preset ``preset``: where its setting (kind ``preset``) meets the
    contract, the per-sample fixes that make it meet it elsewhere, and the refusals.

    Per sample of the preset's cases: *verified* at every size where the preset setting meets
    the contract when it meets it at all of them; otherwise the cheapest (CPU speed-up over
    paper) ``fix`` setting of that preset run at every one of them and meeting the contract at
    each gives the sample's fix (its overrides) and the sample is verified at those sizes; where
    none does, the sizes where the preset holds stay verified and the sample is *refused* with
    its worst failing case (:func:`granet.study.config.PresetContract`).

    Returns
    -------
    {"setting", "verified": {sample: [N]}, "samples": {sample: overrides of the fix},
    "refused": {sample: {N, quantity, bias, low, high, sd}}, "speedup_cpu", "speedup_steps"}

    Raises
    ------
    KeyError when the dataset has no setting of kind preset for ``preset``.
    """
    kinds, presets = ds["kind"].values, ds["preset"].values
    matches = [
        i for i in range(ds.sizes["setting"]) if kinds[i] == "preset" and presets[i] == preset
    ]
    if not matches:
        raise KeyError(f"the trade dataset has no setting of preset {preset!r} (kind preset)")
    i = matches[0]
    fixes = [j for j in range(ds.sizes["setting"]) if kinds[j] == "fix" and presets[j] == preset]
    run, met = ds["run"].values.astype(bool), ds["contract_met"].values.astype(bool)
    samples = ds["sample"].values
    verified: dict[str, list[int]] = {}
    fixed: dict[str, dict[str, Any]] = {}
    refused: dict[str, dict[str, Any]] = {}
    for sample in dict.fromkeys(str(s) for s in samples[run[i]]):
        cases = [j for j in np.flatnonzero(run[i]) if samples[j] == sample]
        sizes = [int(ds["N"].values[j]) for j in cases]
        if all(met[i, j] for j in cases):
            verified[sample] = sizes
            continue
        working = [f for f in fixes if all(run[f, j] and met[f, j] for j in cases)]
        if working:
            best = max(working, key=lambda f: speedup(ds, str(ds["setting"].values[f]),
                                                      "cpu_seconds", cases))  # fmt: skip
            fixed[sample] = yaml.safe_load(str(ds["overrides"].values[best]))
            verified[sample] = sizes
            continue
        holding = [int(ds["N"].values[j]) for j in cases if met[i, j]]
        if holding:
            verified[sample] = holding
        refused[sample] = _refusal(ds, i, [int(j) for j in cases if not met[i, j]])
    name = str(ds["setting"].values[i])
    return {
        "setting": name,
        "verified": verified,
        "samples": fixed,
        "refused": refused,
        "speedup_cpu": speedup(ds, name, "cpu_seconds"),
        "speedup_steps": speedup(ds, name, "steps"),
    }


def preset_block(ds: xr.Dataset, preset: str) -> str:
    """The ``presets.<preset>`` block for config.yaml (YAML) from :func:`preset_contract`: the
    preset's overrides, its per-sample fixes (those it had, updated by the measured ones) and
    the contract (status measured, the reference, tolerance, confidence, seeds, reference seeds,
    source, verified, refused)."""
    contract = preset_contract(ds, preset)
    design = yaml.safe_load(ds.attrs["design"])
    read = design["presets"][preset]
    samples = {s: dict(v) for s, v in (read.get("samples") or {}).items()}
    for sample, fix in contract["samples"].items():
        samples[sample] = {**samples.get(sample, {}), **fix}
    block: dict[str, Any] = {"overrides": dict(read["overrides"])}
    if samples:
        block["samples"] = samples
    block["contract"] = {
        "status": "measured",
        "reference": str(ds.attrs["reference_setting"]),
        "tolerance": float(ds.attrs["tolerance"]),
        "confidence": float(ds.attrs["confidence"]),
        "seeds": int(ds["seed_count"].values[_index(ds, contract["setting"])]),
        "reference_seeds": reference_seed_count(ds),
        "source": f"results/tradeoff.md (dataset commit {ds.attrs.get('git_commit', 'unknown')})",
        "verified": contract["verified"],
        "refused": {
            sample: {k: (round(v, 6) if isinstance(v, float) else v) for k, v in entry.items()}
            for sample, entry in contract["refused"].items()
        },
    }
    return yaml.safe_dump({preset: block}, sort_keys=False, default_flow_style=None)


def pareto_front(cost: ArrayLike, error: ArrayLike) -> np.ndarray:
    """Which points (cost_i, error_i) no other point dominates.

    Point i is dominated when some j has cost_j <= cost_i and error_j <= error_i with at least
    one of the two strictly smaller; points with a NaN coordinate are never on the front and
    dominate nothing. Equal points are all on the front.

    Parameters
    ----------
    cost, error : the points' two coordinates, 1-D and of one length

    Returns
    -------
    bool array, True on the front.
    """
    cost = np.asarray(cost, dtype=np.float64)
    error = np.asarray(error, dtype=np.float64)
    if cost.shape != error.shape or cost.ndim != 1:
        raise ValueError("pareto_front: cost and error must be 1-D arrays of one length")
    valid = np.isfinite(cost) & np.isfinite(error)
    front = valid.copy()
    for i in np.flatnonzero(valid):
        others = valid & (cost <= cost[i]) & (error <= error[i])
        others &= (cost < cost[i]) | (error < error[i])
        front[i] = not others.any()
    return front


def sample_tradeoff(ds: xr.Dataset, sample: str) -> list[dict[str, Any]]:
    """Cost against error of each setting on ``sample`` (those of :data:`FRONT_KINDS` run at
    every case of the sample), with the Pareto front.

    Cost: CPU time per packing (seed mean) summed over the sample's cases, and the same relative
    to paper's; error: the largest |bias| / SD_ref over the headlines and the sample's cases,
    with the largest upper end (|bias| + family-wise half-width) / SD_ref as its bound.

    Returns
    -------
    one dict per setting: setting, kind, cpu (s), cpu_relative (setting / paper), steps,
    error, error_bound, met (the contract holds at every case of the sample), front (bool).
    """
    cases = np.flatnonzero(ds["sample"].values == sample)
    if cases.size == 0:
        raise KeyError(f"the trade dataset has no case of sample {sample!r}")
    paper = _index(ds, PAPER)
    rows: list[dict[str, Any]] = []
    for i, name in enumerate(ds["setting"].values):
        if ds["kind"].values[i] not in FRONT_KINDS or not ds["run"].values[i, cases].all():
            continue
        reference = _index(ds, str(ds["reference"].values[i]))
        ratios, bounds = [], []
        for q in HEADLINES:
            sd = ds[f"{q}_sd"].values[reference, cases]
            bias = np.abs(ds[f"{q}_bias"].values[i, cases])
            half = ds[f"{q}_bias_halfwidth_family"].values[i, cases]
            with np.errstate(invalid="ignore", divide="ignore"):
                ratios.append(np.where(bias == 0, 0.0, bias / sd))
                bounds.append(np.where(bias + half == 0, 0.0, (bias + half) / sd))
        cpu = float(np.sum(ds["cpu_seconds_per_packing"].values[i, cases]))
        rows.append(
            {
                "setting": str(name),
                "kind": str(ds["kind"].values[i]),
                "cpu": cpu,
                "cpu_relative": cpu
                / float(np.sum(ds["cpu_seconds_per_packing"].values[paper, cases])),
                "steps": float(np.sum(ds["steps_per_packing"].values[i, cases])),
                "error": _max(ratios),
                "error_bound": _max(bounds),
                "met": bool(ds["contract_met"].values[i, cases].all()),
            }
        )
    front = pareto_front([r["cpu"] for r in rows], [r["error"] for r in rows])
    for row, on in zip(rows, front, strict=True):
        row["front"] = bool(on)
    return rows


def _max(values: Sequence[np.ndarray]) -> float:
    """The largest finite-or-infinite entry, NaN when any is NaN (an undefined error)."""
    stacked = np.concatenate([np.ravel(v) for v in values])
    return math.nan if np.any(np.isnan(stacked)) else float(np.max(stacked))


def family_level(ds: xr.Dataset) -> float:
    """The per-quantity level of the dataset's family-wise confidence over the headlines."""
    return family_confidence(float(ds.attrs["confidence"]), len(HEADLINES))


def contract_rule(ds: xr.Dataset) -> str:
    """The contract of the dataset in words (for the report and the config comment)."""
    confidence = 100 * float(ds.attrs["confidence"])
    return (
        f"every headline |bias| < {float(ds.attrs['tolerance']):g} seed SD of the "
        f"{ds.attrs['reference_setting']} reference, or its {confidence:g} % family-wise "
        f"interval (Bonferroni over the {len(HEADLINES)} headlines of a case, "
        f"{100 * family_level(ds):.3g} % each) holding 0; every seed jammed"
    )


def overrides_text(overrides: Mapping[str, Any]) -> str:
    """DEM overrides as one line of YAML flow style."""
    return yaml.safe_dump(dict(overrides), default_flow_style=True).strip()


def contract_mismatches(study_config: Mapping[str, Any], ds: xr.Dataset) -> list[str]:
    """Where the contracts of a study config's presets disagree with a trade dataset.

    For each preset with a contract that the dataset measures (a setting of kind preset): a
    placeholder contract, a different reference, tolerance, confidence or seed count, different
    verified sizes, per-sample fixes or refusals (N and quantity; the numbers to 1e-6) than
    :func:`preset_contract` finds, each give one line. A preset with a contract the dataset
    does not measure gives one line too.

    Returns
    -------
    list of lines, empty when every contract is the dataset's.
    """
    measured = {str(p) for p, k in zip(ds["preset"].values, ds["kind"].values, strict=True)
                if k == "preset"}  # fmt: skip
    lines = []
    for name in study_config.get("presets") or {}:
        preset = read_preset(study_config, name)
        contract = preset.contract
        if contract is None:
            continue
        where = f"presets.{name}.contract"
        if name not in measured:
            lines.append(f"{where}: the trade dataset does not measure preset {name}")
            continue
        if contract.status != "measured":
            lines.append(f"{where}: status {contract.status}, not the measured contract")
        found = preset_contract(ds, name)
        expected = {
            "reference": str(ds.attrs["reference_setting"]),
            "tolerance": float(ds.attrs["tolerance"]),
            "confidence": float(ds.attrs["confidence"]),
            "seeds": int(ds["seed_count"].values[_index(ds, found["setting"])]),
            "reference_seeds": reference_seed_count(ds),
        }
        for key, value in expected.items():
            if getattr(contract, key) != value:
                lines.append(f"{where}.{key}: {getattr(contract, key)!r}, measured {value!r}")
        verified = {s: tuple(v) for s, v in found["verified"].items()}
        if contract.verified != verified:
            lines.append(f"{where}.verified: {contract.verified}, measured {verified}")
        design = yaml.safe_load(ds.attrs["design"])["presets"][name]
        fixes = {s: {**(design.get("samples") or {}).get(s, {}), **f}
                 for s, f in found["samples"].items()}  # fmt: skip
        for sample, fix in fixes.items():
            if {k: preset.samples.get(sample, {}).get(k) for k in fix} != fix:
                lines.append(f"presets.{name}.samples.{sample}: measured fix {overrides_text(fix)}")
        if set(contract.refused) != set(found["refused"]):
            lines.append(
                f"{where}.refused: {sorted(contract.refused)}, measured {sorted(found['refused'])}"
            )
        for sample in set(contract.refused) & set(found["refused"]):
            given, entry = contract.refused[sample], found["refused"][sample]
            for key in ("N", "quantity"):
                if given[key] != entry[key]:
                    lines.append(f"{where}.refused.{sample}.{key}: {given[key]!r}, measured "
                                 f"{entry[key]!r}")  # fmt: skip
            for key in ("bias", "low", "high", "sd"):
                if not abs(float(given[key]) - float(entry[key])) <= 1e-6:
                    lines.append(f"{where}.refused.{sample}.{key}: {given[key]!r}, measured "
                                 f"{entry[key]:.6g}")  # fmt: skip
    return lines
