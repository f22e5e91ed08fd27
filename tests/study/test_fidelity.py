"""The fidelity report: the verdict rule, the curve helpers, and claims on hand-built datasets."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from granet.study import fidelity, fidelity_report, paper
from granet.study.fidelity import Estimate, semilog_slope, verdict
from granet.study.statistics import crossing_threshold

from .support import ROOT

F = np.round(np.arange(61) * 0.05, 6)
K = np.arange(17)
SEEDS = np.arange(20)


def test_verdict_rule():
    paper = (1.85, 1.95)
    assert verdict(Estimate(1.9, 0.01, "A", "x"), paper) == "reproduced"
    # the 2σ interval [1.76, 1.84] misses by 0.01 < the range width 0.1
    assert verdict(Estimate(1.80, 0.02, "A", "x"), paper) == "partly"
    assert verdict(Estimate(1.10, 0.02, "A", "x"), paper) == "not reproduced"
    assert verdict(Estimate(math.nan, 0.02, "A", "x"), paper) == "not available"
    # a one-sided range
    assert verdict(Estimate(-0.05, 0.01, "A", "x"), (-math.inf, 0.0)) == "reproduced"
    assert verdict(Estimate(0.05, 0.01, "A", "x"), (-math.inf, 0.0)) == "not reproduced"
    # an interval across the bound of a sign cannot tell
    assert verdict(Estimate(0.01, 0.02, "A", "x"), (0.0, math.inf)) == "partly"


def test_semilog_slope_and_crossing_closed_forms():
    y = 0.9 * np.exp(-1.9 * (F - 1.0))
    assert semilog_slope(F, y, 1.0, 2.0) == pytest.approx(1.9, rel=1e-12)
    line = 1.0 - F / 2.0  # falls below 1/2 at f = 1 exactly
    assert crossing_threshold(F, line, 0.5) == pytest.approx(1.0, abs=1e-12)
    assert math.isnan(crossing_threshold(F, np.ones_like(F), 0.5))


def _dataset(slope: float, peak: float, triangles_at_1_5: float) -> xr.Dataset:
    """A study-shaped dataset (samples A-E, N 512-2048, 20 seeds) with known curves and noise."""
    rng = np.random.default_rng(3)
    samples = ["A", "B", "C", "D", "E"]
    sizes = [512, 1024, 2048]
    shape = (len(samples), len(sizes), SEEDS.size, F.size)
    noise = rng.normal(0.0, 0.01, shape)
    nodes = np.where(F < 1.0, 0.9, 0.9 * np.exp(-slope * (F - 1.0))) * np.exp(noise)
    geodesic = np.exp(-((F - peak) ** 2) / 0.02) + noise
    triangles = np.where(F <= 1.5 + 1e-9, triangles_at_1_5, 0.0) * np.ones(shape)
    run = np.ones((len(samples), len(sizes)), dtype=np.int8)
    dims = ("sample", "N", "seed", "f")
    return xr.Dataset(
        {
            "node_fraction": (dims, nodes),
            "geodesic_distance_norm": (dims, geodesic),
            "triangles": (dims, triangles),
            "run": (("sample", "N"), run),
        },
        coords={"sample": samples, "N": sizes, "seed": SEEDS, "f": F, "k": K},
    )


KEYS = ("node_fraction_slope", "geodesic_peak", "no_triangles")


def _rows(ds):
    claims = [c for c in fidelity.CLAIMS if c.key in KEYS]
    return {row.claim.key: row for row in fidelity.evaluate(ds, claims)}


def test_claims_reproduced_on_paper_like_data():
    slope = paper.NODE_FRACTION_SLOPE.value
    ds = _dataset(slope=slope, peak=paper.GEODESIC_PEAK.value, triangles_at_1_5=0.0)
    rows = _rows(ds)
    assert {key: row.overall for key, row in rows.items()} == dict.fromkeys(KEYS, "reproduced")
    slopes = [e.value for e in rows["node_fraction_slope"].estimates]
    assert np.allclose(slopes, slope, atol=0.02)


def test_claims_not_reproduced_when_the_data_differ():
    ds = _dataset(slope=1.1, peak=1.5, triangles_at_1_5=3.0)
    rows = _rows(ds)
    assert {key: row.overall for key, row in rows.items()} == dict.fromkeys(KEYS, "not reproduced")
    peaks = [e.value for e in rows["geodesic_peak"].estimates]
    assert np.allclose(peaks, 1.5, atol=0.051)


def test_missing_variables_are_reported_not_invented():
    ds = _dataset(slope=1.9, peak=1.0, triangles_at_1_5=0.0)
    (row,) = fidelity.evaluate(ds, [c for c in fidelity.CLAIMS if c.key == "weak_network"])
    assert row.overall == "not available"
    text = fidelity_report.render_report([row], ds)
    assert "not available" in text and "weak_contact_fraction" in text


def test_report_cells_escape_the_table_separator():
    ds = _dataset(slope=1.9, peak=1.0, triangles_at_1_5=0.0)
    claims = [c for c in fidelity.CLAIMS if c.key == "cluster_exponent_1_2"]
    text = fidelity_report.render_report(fidelity.evaluate(ds, claims), ds)
    row = next(line for line in text.splitlines() if line.startswith("| 3.4"))
    # |α| is written escaped, so the row keeps its seven cell separators
    assert "\\|α\\|" in row
    assert len(row.replace("\\|", "").split("|")) == 8


def test_a_rounding_level_error_prints_as_no_error():
    from granet.study.fidelity_report import _format

    # every seed the same up to the last bits of a sum: the test study's 1.2 ± 2.2e-16
    assert _format(1.2, 2.220446049250313e-16) == "1.2"
    assert _format(1.2, 0.0) == "1.2"
    assert _format(1.2345, 0.012) == "1.234 ± 0.012"


def test_the_html_report_renders_the_markdown_tables(tmp_path):
    from granet.study.fidelity_report import write_report_html

    source = tmp_path / "fidelity.md"
    source.write_text("# Fidelity report\n\n| claim | verdict |\n|---|---|\n| 3.3 | **✓** |\n")
    page = write_report_html(source, tmp_path / "fidelity.html").read_text(encoding="utf-8")
    assert "<table>" in page and "<td>3.3</td>" in page and "<strong>✓</strong>" in page
    assert page.startswith("<!DOCTYPE html>") and "<h1>Fidelity report</h1>" in page


def test_the_committed_report_renders_again_from_the_committed_dataset():
    """results/fidelity.md is what the claims give on results/dataset.nc, byte for byte: the
    claims' words, ranges and readings (built from granet.study.paper) print as committed."""
    dataset, report = ROOT / "results" / "dataset.nc", ROOT / "results" / "fidelity.md"
    if not dataset.exists() or not report.exists():
        pytest.skip("the committed study results are not in this checkout")
    with xr.open_dataset(dataset) as ds:
        ds = ds.load()
    text = fidelity_report.render_report(fidelity.evaluate(ds), ds)
    assert text == report.read_text(encoding="utf-8")
