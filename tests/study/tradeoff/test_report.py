"""granet.study.tradeoff.report and granet.figures.tradeoff: the file, the tables, the document,
the figure."""

from __future__ import annotations

import ast

import numpy as np
import pytest
import xarray as xr

from granet.figures.tradeoff import plot_tradeoff
from granet.io import GranetFileError
from granet.study.tradeoff.gather import load_tradeoff, write_tradeoff
from granet.study.tradeoff.measure import HEADLINES, QUANTITIES, write_point
from granet.study.tradeoff.report import quantity_table, render_document, verdict_table

from .support import ROOT, synthetic_point


def test_files_tables_document_and_figure(synthetic_trade, tmp_path):
    ds = synthetic_trade
    path = write_tradeoff(ds, tmp_path / "tradeoff.nc")
    back = load_tradeoff(path)
    xr.testing.assert_identical(back["mean_degree_bias"], ds["mean_degree_bias"])
    assert back["mean_degree"].attrs["units"] == "1" and "long_name" in back["steps"].attrs
    assert list(back["kind"].values) == list(ds["kind"].values)
    assert list(back["worst_quantity"].values.ravel()) == list(ds["worst_quantity"].values.ravel())
    with pytest.raises(GranetFileError, match="expected a granet-tradeoff"):
        load_tradeoff(write_point(synthetic_point("paper", "A", 64), tmp_path / "p.nc"))
    bad = ds.copy()
    bad["cpu_seconds_total"] = bad["cpu_seconds_total"] * np.inf
    with pytest.raises(GranetFileError, match="NaN or Inf"):
        write_tradeoff(bad, tmp_path / "bad.nc")
    assert not (tmp_path / "bad.nc").exists()

    verdicts = verdict_table(back).splitlines()
    assert verdicts[0] == "| setting | A/64 | C/64 |" and len(verdicts) == 2 + back.sizes["setting"]
    fast = next(line for line in verdicts if line.startswith("| `fast` |"))
    assert fast.count("✓") == 1 and fast.count("**✗") == 1 and "+3.00" in fast
    table = quantity_table(back, "mean_degree").splitlines()
    assert len(table) == 2 + back.sizes["setting"] - 1  # the reference left out
    fast = next(line for line in table if line.startswith("| `fast` |"))
    assert fast.count("**") == 2  # C's bias is outside the contract, A's is not
    copy = next(line for line in table if line.startswith("| `copy`"))
    assert "(vs `paper`)" in copy and "| – |" in copy + " "

    document = render_document(back)
    for label in (label for _, _, label in QUANTITIES.values()):
        assert f"### {label}" in document
    assert "(not in the contract)" in document and document.count("(not in the contract)") == len(
        QUANTITIES
    ) - len(HEADLINES)
    assert "```yaml\nfast:\n  overrides:" in document
    assert "C: {kinetic_energy_tolerance: 0.0001, wall_speed: 1.0}" in document
    assert "`wall_speed-5`: not kept: the contract fails at A/64" in document
    assert "`copy` vs `paper`, A/64: largest same-seed difference <k>(0) 0" in document
    # a timing of settings the dataset does not hold is left out (a stale file)
    stale = "# tradeoff_timing.py paper fast_c --sizes 512\nN=512: ...\n"
    assert "Same-moment timing" not in render_document(back, stale)
    fresh = "# tradeoff_timing.py paper fast --sample A --sizes 512\nN=512: ratio CPU 2.5\n"
    assert "ratio CPU 2.5" in render_document(back, fresh)

    plot_tradeoff(back, [tmp_path / "t.png"], dpi=60)
    assert (tmp_path / "t.png").stat().st_size > 5_000


@pytest.mark.parametrize("package", ["tradeoff", "calibration"])
def test_the_study_packages_leave_plotting_to_the_figures_layer(package):
    # layers point down: granet.figures imports the studies, never the other way round
    folder = ROOT / "src" / "granet" / "study" / package
    for path in sorted(folder.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            else:
                continue
            for name in names:
                assert name.split(".")[0] != "matplotlib", (path.name, name)
                assert not name.startswith("granet.figures"), (path.name, name)
