# The distances between the persistence diagrams of every pair of samples (at each sample's
# largest N; granet.study.topology), one job per pair of samples: each starts once the metric
# blocks of its two samples exist, beside the other metric jobs, and gather merges them.

TOPOLOGY_CODE = source_files(
    "io.py",
    "study/__init__.py",
    "study/blocks.py",
    "study/topology.py",
    "study/diagram_matching.py",
)
# every block holds its packings' diagrams whatever its thresholds: the first batch is enough
DIAGRAM_BATCH = next(iter(BATCHES))
DIAGRAM_DISTANCES = f"{RESULTS}/topology/{{sample}}-{{other}}.nc"
DIAGRAM_DISTANCE_FILES = [
    DIAGRAM_DISTANCES.format(sample=first, other=second)
    for i, first in enumerate(DESIGN.samples)
    for second in DESIGN.samples[i:]
]

# the metric blocks of the first threshold batch of each sample at its largest N
DIAGRAM_BLOCKS = {
    sample: [
        METRICS.format(sample=sample, n=max(DESIGN.sizes[sample]), block=block, batch=DIAGRAM_BATCH)
        for block in SEED_BLOCKS
    ]
    for sample in DESIGN.samples
}


rule diagram_distances:
    input:
        first=lambda wildcards: DIAGRAM_BLOCKS[wildcards.sample],
        # none within one sample: its blocks are ``first``
        second=lambda wildcards: (
            [] if wildcards.other == wildcards.sample else DIAGRAM_BLOCKS[wildcards.other]
        ),
        code=TOPOLOGY_CODE,
    output:
        DIAGRAM_DISTANCES,
    wildcard_constraints:
        other=r"[A-Za-z][A-Za-z0-9_]*",
    log:
        f"{RESULTS}/logs/topology/{{sample}}-{{other}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/topology/{{sample}}-{{other}}.tsv"
    threads: 1
    script:
        "../scripts/diagram_distances.py"
