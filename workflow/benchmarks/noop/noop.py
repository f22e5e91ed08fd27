"""A metric job without its work: imports, a tiny analysis (loads numba's cache), a marker file."""

import granet.study.blocks  # noqa: F401
from granet.network import analyze_packing
from granet.network.synthetic import lattice_packing

analyze_packing(lattice_packing(16, seed=0), [0.0])
with open(snakemake.output[0], "w") as marker:  # noqa: F821
    marker.write("done\n")
open(snakemake.log[0], "w").close()  # noqa: F821
