# Network metrics of a block of seeds over a batch of thresholds (granularity: docs/study.md).
# The seeds and thresholds are params: adding a threshold reruns only the jobs of its batch.


rule metrics:
    input:
        packings=block_packings,
        code=NETWORK_CODE,
    output:
        METRICS,
    params:
        seeds=lambda wildcards: list(SEED_BLOCKS[int(wildcards.block)]),
        thresholds=batch_thresholds,
    log:
        f"{RESULTS}/logs/metrics/{{sample}}/N{{n}}/block{{block}}/f{{batch}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/metrics/{{sample}}/N{{n}}/block{{block}}/f{{batch}}.tsv"
    threads: 1
    script:
        "../scripts/metrics.py"
