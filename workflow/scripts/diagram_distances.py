"""Rule diagram_distances: the diagram distances between the packings of two samples
(granet.study.topology.pair_distances)."""

from granet.joblog import job_log
from granet.study.topology import block_diagrams, pair_distances, write_pair_distances

with job_log(snakemake.log[0]) as log:  # noqa: F821
    first = block_diagrams(snakemake.input.first)  # noqa: F821
    same = snakemake.wildcards.sample == snakemake.wildcards.other  # noqa: F821
    second = None if same else block_diagrams(snakemake.input.second)  # noqa: F821
    distances = pair_distances(first, second)
    write_pair_distances(distances, snakemake.output[0])  # noqa: F821
    log.info(
        "%s N=%d (%d packings) against %s: %s",
        first.sample,
        first.n,
        len(first.seeds),
        "itself" if same else f"{second.sample} N={second.n} ({len(second.seeds)} packings)",
        snakemake.output[0],  # noqa: F821
    )
