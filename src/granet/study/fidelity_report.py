"""The fidelity report in words: :func:`render_report` writes the rows of
:func:`granet.study.fidelity.evaluate` as results/fidelity.md (one row per statement of the paper,
its verdict, the summary and the nodes/N slope read several ways), :func:`write_report_html` the
same page as HTML. The claims and the verdict rule are :mod:`granet.study.fidelity`'s."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from granet.io import write_text_atomic
from granet.study.fidelity import (
    BOOTSTRAP_RESAMPLES,
    LOCAL_SLOPE_CENTRES,
    LOCAL_SLOPE_HALF_WIDTH,
    NOT_AVAILABLE,
    NOT_REPRODUCED,
    PARTLY,
    REPRODUCED,
    SLOPE_RANGES,
    Row,
    _cases,
    _f,
    _label,
    _mean_sem,
    _overall,
    _per_seed,
    evaluate,
    local_semilog_slopes,
    semilog_slope,
)

__all__ = ["render_report", "slope_readings", "write_report", "write_report_html"]


def slope_readings(ds: xr.Dataset) -> str:
    """Markdown: the nodes/N slope of every case read over each of :data:`SLOPE_RANGES` (seed
    mean ± SEM) and locally (seed mean at each centre). The paper's reading, 1–2, is the
    verdict row of the claim; the others show how much the number depends on where it is read."""
    f = _f(ds)
    order = np.argsort(f)
    head = " | ".join(f"{low:g}–{high:g}" for low, high in SLOPE_RANGES.values())
    centres = ", ".join(f"{c:g}" for c in LOCAL_SLOPE_CENTRES)
    lines = [
        "## The nodes/N slope, read several ways",
        "",
        "−d ln(nodes/N)/d(f/<F>) by least squares over each range (seed mean ± SEM; 1–2 is the "
        f"paper's reading and the verdict above), and locally over f ± {LOCAL_SLOPE_HALF_WIDTH:g} "
        "(seed mean):",
        "",
        f"| case | {head} | local at f = {centres} |",
        "|---|" + "---|" * (len(SLOPE_RANGES) + 1),
    ]
    if "node_fraction" not in ds:
        return "\n".join(lines[:1] + ["", "(the dataset has no node_fraction)"]) + "\n"
    for sample, n in _cases(ds):
        curves = np.asarray(_per_seed(ds, "node_fraction", sample, n).values, dtype=np.float64)
        curves = curves[:, order]
        fitted = []
        for low, high in SLOPE_RANGES.values():
            value, error = _mean_sem(
                np.array([semilog_slope(f[order], c, low, high) for c in curves])
            )
            fitted.append(_format(value, error))
        local = np.nanmean([local_semilog_slopes(f[order], c) for c in curves], axis=0)
        lines.append(
            f"| {_label(sample, n)} | "
            + " | ".join(fitted)
            + " | "
            + ", ".join(f"{v:.2f}" for v in local)
            + " |"
        )
    return "\n".join(lines) + "\n"


#: an error below this fraction of the value is rounding (every seed gives the same number up to
#: the last bits of a sum: 1.2 ± 2.2e-16), printed as no error
ROUNDING_ERROR = 1e-9


def _format(value: float, error: float) -> str:
    """``value ± error`` with the error to two significant digits and the value to the same
    decimals; the value alone (3 significant digits) without an error, or with one at the
    rounding level of the value (:data:`ROUNDING_ERROR`)."""
    if not np.isfinite(value):
        return "–"
    if not np.isfinite(error) or error <= ROUNDING_ERROR * abs(value):
        return f"{value:.3g}"
    digits = max(0, 1 - int(math.floor(math.log10(abs(error))))) if error > 0 else 3
    return f"{value:.{digits}f} ± {error:.{digits}f}"


def _range(paper_range: tuple[float, float]) -> str:
    low, high = paper_range
    if low == high:
        return f"{low:g}"
    if math.isinf(high):
        return f"> {low:g}"
    if math.isinf(low):
        return f"< {high:g}"
    return f"{low:g} – {high:g}"


def _cell(text: str) -> str:
    """Text for a Markdown table cell (a literal | would end the cell)."""
    return text.replace("|", "\\|")


def _variant_summary(row: Row, variant: str) -> tuple[str, str]:
    """(our values over the cases, the variant's verdict over the cases) of one claim."""
    pairs = [
        (e, v) for e, v in zip(row.estimates, row.verdicts, strict=True) if e.variant == variant
    ]
    values = "; ".join(f"{e.case} {_format(e.value, e.error)}" for e, _ in pairs)
    return values, _overall([v for _, v in pairs])


def render_report(rows: Sequence[Row], ds: xr.Dataset) -> str:
    """``results/fidelity.md``: the verdict rule, a summary per claim, then every estimate."""
    counts = {v: sum(r.overall == v for r in rows) for v in (REPRODUCED, PARTLY, NOT_REPRODUCED)}
    lines = [
        "# Fidelity report: the paper's statements against the study dataset",
        "",
        "Written by the workflow (`snakemake --cores 2 results/fidelity.md`) from "
        f"`results/dataset.nc` (granet {ds.attrs.get('granet_version', '?')}, commit "
        f"{ds.attrs.get('git_commit', '?')}). Every number below is computed from the dataset "
        "by `granet.study.fidelity`; only the paper's words and our reading of them are written "
        "by hand.",
        "",
        "Verdict rule: **reproduced** when our value ± 2σ meets the paper's range (for a sign "
        "or a bound: lies wholly on the paper's side); **partly** when it misses by at most the "
        "range's width, straddles the bound of a sign or a bound, or holds for some cases and "
        "not others; **not reproduced** otherwise. σ is the SEM over seeds; for a location "
        f"(a peak, a crossing) the spread over {BOOTSTRAP_RESAMPLES} bootstrap resamples of the "
        "seeds; for the pooled MLE a quarter of its 95 % bootstrap interval. A claim's verdict "
        "is that of its first variant (the paper's method as we read it) over all cases; the "
        "other variants "
        "are reported beside it, never chosen after the fact.",
        "",
        f"**Summary: {counts[REPRODUCED]} reproduced, {counts[PARTLY]} partly, "
        f"{counts[NOT_REPRODUCED]} not reproduced, of {len(rows)} statements.**",
        "",
        "| § | the paper | paper's value (our reading) | variant | ours (case: value ± σ) "
        "| verdict |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        claim = row.claim
        variants = list(dict.fromkeys(e.variant for e in row.estimates))
        if not variants:
            lines.append(
                f"| {claim.section} | “{_cell(claim.words)}” | {_range(claim.paper_range)} "
                f"({_cell(claim.reading)}) | – | – | {NOT_AVAILABLE} |"
            )
            continue
        for index, variant in enumerate(variants):
            values, result = _variant_summary(row, variant)
            if index == 0:
                head = (
                    f"| {claim.section} | “{_cell(claim.words)}” | {_range(claim.paper_range)} "
                    f"({_cell(claim.reading)}) |"
                )
                result = f"**{result}**"
            else:
                head = "| | | |"
            lines.append(f"{head} `{variant}` | {values} | {result} |")
    return "\n".join(lines) + "\n\n" + slope_readings(ds)


def write_report(dataset: str | os.PathLike, path: str | os.PathLike) -> Path:
    """Evaluate every claim on the study dataset file and write the report atomically."""
    with xr.open_dataset(dataset) as ds:
        ds = ds.load()
    return write_text_atomic(render_report(evaluate(ds), ds), path)


#: the page around the report's HTML: readable tables in the workflow's HTML report
_HTML_PAGE = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>Fidelity report</title>
<style>
body {{ font-family: sans-serif; max-width: 80em; margin: 1em auto; line-height: 1.4; }}
table {{ border-collapse: collapse; margin: 1em 0; }}
th, td {{ border: 1px solid #bbb; padding: 0.2em 0.5em; vertical-align: top; }}
th {{ background: #eee; }}
</style></head><body>
{body}
</body></html>
"""


def write_report_html(report: str | os.PathLike, path: str | os.PathLike) -> Path:
    """The Markdown report rendered as one HTML page (Python-Markdown with its tables
    extension), written atomically: what ``snakemake --report`` shows."""
    import markdown

    text = Path(report).read_text(encoding="utf-8")
    body = markdown.markdown(text, extensions=["tables"])
    return write_text_atomic(_HTML_PAGE.format(body=body), path)
