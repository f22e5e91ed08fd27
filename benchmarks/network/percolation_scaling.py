"""Accuracy of the finite-size scaling estimators on 2D bond percolation, over seed sets.

Bond percolation on L x L square-lattice tori (``square_lattice_bonds``): uniform random forces
on the bonds, force scale 1/2, so that at threshold f the bond probability is p = 1 - f/2 and
f_c = 1 exactly. For each seed set (numpy streams ``default_rng([set, L])``, set 0 being that of
``tests/study/test_scaling.py``) the design of that test (sizes and seeds of ``BOND_SEEDS``) is
run through ``finite_size_scaling`` (R = mean of the x and y wrap flags, values read at the
pseudo-critical points) and ``fisher_exponent`` (clusters of the largest size at f_c), and each
estimate is printed with its 95% and 99% bootstrap intervals and whether they hold the exact
value (ν = 4/3, β/ν = 5/48, γ/ν = 43/24, τ = 187/91).

    PYTHONPATH=src .venv/bin/python benchmarks/network/percolation_scaling.py --sets 6
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from granet.network.clusters import connected_components
from granet.network.graph import csr_from_edges
from granet.network.percolation import percolation_sweep_edges
from granet.network.synthetic import square_lattice_bonds
from granet.study.scaling import curves_from_sweeps, finite_size_scaling, fisher_exponent

#: the design of tests/study/test_scaling.py: L -> seeds
BOND_SEEDS = {16: 600, 24: 500, 32: 400, 48: 300, 64: 300, 96: 200}
EXACT = {
    "inverse_nu": 0.75,
    "nu": 4 / 3,
    "beta_over_nu": 5 / 48,
    "gamma_over_nu": 43 / 24,
    "critical_threshold": 1.0,
    "critical_threshold_width": 1.0,
}


def seed_set(index, grid):
    curves = ([], [], [])
    finite = []
    largest = max(BOND_SEEDS)
    for size, n_seeds in BOND_SEEDS.items():
        position, first, second, box = square_lattice_bonds(size)
        rng = np.random.default_rng([index, size])
        sweeps = []
        for _ in range(n_seeds):
            force = rng.random(first.size)
            sweeps.append(
                percolation_sweep_edges(size * size, first, second, force, 0.5, position, box)
            )
            if size == largest:
                keep = force > 0.5
                graph = csr_from_edges(size * size, first[keep], second[keep])
                finite.append(connected_components(graph).finite_sizes)
        for store, array in zip(curves, curves_from_sweeps(sweeps, grid, kind="mean"), strict=True):
            store.append(array)
    return curves, finite


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sets", type=int, default=6)
    parser.add_argument("--n-boot", type=int, default=400)
    args = parser.parse_args(argv)
    grid = np.linspace(0.6, 1.4, 401)
    inside = {(name, level): 0 for name in [*EXACT, "tau"] for level in (0.95, 0.99)}
    for index in range(args.sets):
        start = time.process_time()
        curves, finite = seed_set(index, grid)
        results = {
            level: finite_size_scaling(
                grid, list(BOND_SEEDS), *curves, n_boot=args.n_boot, confidence=level
            )
            for level in (0.95, 0.99)
        }
        tau = fisher_exponent(finite, n_boot=args.n_boot)
        print(f"seed set {index} ({time.process_time() - start:.1f} CPU s)")
        for name, exact in EXACT.items():
            a, b = (getattr(results[level], name) for level in (0.95, 0.99))
            for level, estimate in ((0.95, a), (0.99, b)):
                inside[(name, level)] += estimate.contains(exact)
            print(
                f"  {name:>24} {a.value:8.4f}  95% [{a.low:.4f}, {a.high:.4f}] "
                f"{'in ' if a.contains(exact) else 'OUT'}  99% [{b.low:.4f}, {b.high:.4f}] "
                f"{'in ' if b.contains(exact) else 'OUT'}  exact {exact:.4f}"
            )
        inside[("tau", 0.95)] += tau.tau.contains(187 / 91)
        print(
            f"  {'tau':>24} {tau.tau.value:8.4f}  95% [{tau.tau.low:.4f}, {tau.tau.high:.4f}] "
            f"s_min {tau.s_min} tail {tau.n_tail}  exact {187 / 91:.4f}"
        )
        print(f"  crossings {np.round(results[0.95].crossing.value, 4).tolist()}", flush=True)
    print("exact value inside the interval, of", args.sets, "sets:")
    for (name, level), count in inside.items():
        if name != "tau" or level == 0.95:
            print(f"  {name:>24} {int(100 * level)}%: {count}")


if __name__ == "__main__":
    main()
