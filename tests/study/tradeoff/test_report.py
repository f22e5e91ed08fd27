"""granet.study.tradeoff.report and .plot: the file, the table, the document, the figure."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from granet.io import GranetFileError
from granet.study.tradeoff.dataset import load_tradeoff, write_tradeoff
from granet.study.tradeoff.measure import (
    write_point,
)
from granet.study.tradeoff.plot import plot_tradeoff
from granet.study.tradeoff.report import markdown_table, render_document

from .support import synthetic_point


def test_files_table_and_figure(synthetic_trade, tmp_path):
    ds, _ = synthetic_trade
    path = write_tradeoff(ds, tmp_path / "tradeoff.nc")
    back = load_tradeoff(path)
    xr.testing.assert_identical(back["mean_degree_deviation"], ds["mean_degree_deviation"])
    assert back["mean_degree"].attrs["units"] == "1" and "long_name" in back["steps"].attrs
    assert list(back["kind"].values) == list(ds["kind"].values)
    with pytest.raises(GranetFileError, match="expected a granet-tradeoff"):
        load_tradeoff(write_point(synthetic_point("paper", 64), tmp_path / "p.nc"))
    bad = ds.copy()
    bad["cpu_seconds_total"] = bad["cpu_seconds_total"] * np.inf
    with pytest.raises(GranetFileError, match="NaN or Inf"):
        write_tradeoff(bad, tmp_path / "bad.nc")
    assert not (tmp_path / "bad.nc").exists()

    document = render_document(back)
    table = markdown_table(back)
    assert len(table.splitlines()) == 2 + len(back["setting"])
    assert "`copy` (vs paper)" not in table  # copy's reference is paper
    far_row = next(line for line in table.splitlines() if line.startswith("| `far`"))
    assert far_row.count("**") == 2 * 6  # all six deviations are significant
    assert "fast:" in document and "wall_speed: 1.0" in document
    plot_tradeoff(back, [tmp_path / "t.png"], dpi=60)
    assert (tmp_path / "t.png").stat().st_size > 5_000
