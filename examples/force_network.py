"""A first look at granet: the study dataset, the force network of one packing, a GraphML file.

Run from the repository root (it needs granet installed, ``pip install -e .``)::

    python examples/force_network.py --dataset results/dataset.nc --out example-output

It writes into ``--out``:

* ``mean_degree.png``: the mean degree <k> of the contact network against the force threshold
  f/<F>, seed mean with its standard error, for every sample at the largest N of the dataset;
* ``packing.nc``: a small packing of ``--grains`` bulk discs simulated with sample A's parameters
  (a few seconds);
* ``force_network.png``: that packing's discs and its force network at f/<F> = 1 (the contacts
  carrying more than the mean force), line width proportional to the normal force;
* ``network.graphml``: the same network for networkx (``nx.read_graphml(path, node_type=int)``),
  Gephi or igraph; node attributes x, y, radius, wall; edge attribute normal_force.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from granet.dem import sample_parameters  # noqa: E402
from granet.dem.protocol import simulate_packing  # noqa: E402
from granet.figures import draw_force_network, new_figure  # noqa: E402
from granet.interop.graphml import write_graphml  # noqa: E402
from granet.io import write_packing  # noqa: E402

THRESHOLD = 1.0  # f/<F>: the network of the contacts carrying more than the mean force


def plot_mean_degree(dataset: Path, out: Path) -> Path:
    """<k>(f/<F>) with its standard error over seeds, one curve per sample, at the largest N."""
    with xr.open_dataset(dataset) as ds:
        n = int(ds["N"].max())
        figure, ax = plt.subplots(figsize=(5, 3.5), layout="constrained")
        for sample in ds["sample"].values:
            mean = ds["mean_degree_mean"].sel(sample=sample, N=n)
            sem = ds["mean_degree_sem"].sel(sample=sample, N=n)
            if np.all(np.isnan(mean)):  # a combination the study did not run
                continue
            ax.errorbar(ds["f"], mean, yerr=sem, label=str(sample), marker=".", lw=0.8)
        ax.set_xlabel("force threshold f/<F>")
        ax.set_ylabel("mean degree <k>")
        ax.set_title(f"N = {n} bulk grains")
        ax.legend(title="sample")
    path = out / "mean_degree.png"
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path


def plot_force_network(packing: xr.Dataset, out: Path) -> Path:
    """The discs (wall grains dark) and the edges of the network at f/<F> = THRESHOLD, drawn as
    ``granet plot`` and Fig. 1 draw them (granet.figures.draw_force_network)."""
    figure = new_figure(5, 5)
    ax = figure.add_subplot()
    drawn, _ = draw_force_network(ax, packing, THRESHOLD)
    ax.set_title(f"force network at f/<F> = {THRESHOLD:g}: {drawn} edges")
    path = out / "force_network.png"
    figure.savefig(path, dpi=120)
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", type=Path, default=Path("results/dataset.nc"))
    parser.add_argument("--out", type=Path, default=Path("example-output"))
    parser.add_argument("--grains", type=int, default=64, help="bulk grains of the packing")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)

    print("wrote", plot_mean_degree(args.dataset, args.out))
    packing = simulate_packing(sample_parameters("A"), args.grains, seed=args.seed)
    print("wrote", write_packing(packing, args.out / "packing.nc"))
    print("wrote", plot_force_network(packing, args.out))
    print("wrote", write_graphml(packing, args.out / "network.graphml", THRESHOLD))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
