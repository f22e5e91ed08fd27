"""Rule simulate: one jammed packing (granet.dem.simulate_packing), written atomically."""

import os

os.environ.setdefault("NUMBA_NUM_THREADS", str(snakemake.threads))  # noqa: F821

from granet.dem.parameters import SimulationParameters  # noqa: E402
from granet.dem.protocol import simulate_packing  # noqa: E402
from granet.io import write_packing  # noqa: E402
from granet.joblog import job_log, simulation_progress  # noqa: E402

with job_log(snakemake.log[0]) as log:  # noqa: F821
    params = SimulationParameters(**snakemake.params.parameters)  # noqa: F821
    n, seed = int(snakemake.wildcards.n), int(snakemake.wildcards.seed)  # noqa: F821
    log.info("simulate sample %s, N=%d, seed=%d", snakemake.wildcards.sample, n, seed)  # noqa: F821
    packing = simulate_packing(params, n, seed, simulation_progress(log))
    packing.attrs["sample"] = snakemake.wildcards.sample  # noqa: F821
    write_packing(packing, snakemake.output[0])  # noqa: F821
    summary = {k: packing.attrs.get(k) for k in ("steps", "packing_fraction", "wall_pressure")}
    log.info("wrote %s: %s", snakemake.output[0], summary)  # noqa: F821
