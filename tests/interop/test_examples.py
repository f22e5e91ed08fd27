"""examples/force_network.py runs and writes what it promises (in a temporary directory)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import networkx as nx
import pytest

from granet.io import load_packing
from granet.network import threshold_graph

ROOT = Path(__file__).resolve().parents[2]
DATASET = ROOT / "results" / "dataset.nc"


@pytest.mark.skipif(not DATASET.exists(), reason="the study dataset results/dataset.nc is absent")
def test_force_network_example_writes_figures_packing_and_graphml(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"), MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "force_network.py"), "--dataset", str(DATASET),
         "--out", str(tmp_path / "out"), "--grains", "32"],
        cwd=tmp_path, capture_output=True, text=True, env=env, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    out = tmp_path / "out"
    for name in ("mean_degree.png", "force_network.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    packing = load_packing(out / "packing.nc")
    expected = threshold_graph(packing, 1.0)
    back = nx.read_graphml(out / "network.graphml", node_type=int)
    assert sorted(back.edges) == sorted(expected.edges) and back.number_of_edges() > 0
    assert {v: back.nodes[v]["x"] for v in back} == {
        v: d["x"] for v, d in expected.nodes(data=True)
    }
