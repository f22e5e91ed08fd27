"""Rule simulate: one jammed packing (granet.dem.simulate_packing), written atomically."""

import os
import sys

os.environ.setdefault("NUMBA_NUM_THREADS", str(snakemake.threads))  # noqa: F821

from granet.dem.parameters import SimulationParameters  # noqa: E402
from granet.dem.protocol import simulate_packing  # noqa: E402
from granet.io import write_packing  # noqa: E402

with open(snakemake.log[0], "w") as log:  # noqa: F821
    sys.stderr = log
    params = SimulationParameters(**snakemake.params.parameters)  # noqa: F821
    n, seed = int(snakemake.wildcards.n), int(snakemake.wildcards.seed)  # noqa: F821
    packing = simulate_packing(params, n, seed)
    packing.attrs["sample"] = snakemake.wildcards.sample  # noqa: F821
    write_packing(packing, snakemake.output[0])  # noqa: F821
    summary = {k: packing.attrs.get(k) for k in ("steps", "packing_fraction", "wall_pressure")}
    print(f"N={n} seed={seed}: {summary}", file=log)
