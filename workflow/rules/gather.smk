# Every metric block into one dataset indexed by sample, N, seed and f, with the diagram
# distances of every pair of samples (their own jobs, workflow/rules/topology.smk).


rule gather:
    input:
        blocks=METRIC_FILES,
        distances=DIAGRAM_DISTANCE_FILES,
        code=GATHER_CODE,
    output:
        f"{RESULTS}/dataset.nc",
    params:
        config=config_record(config),
    log:
        f"{RESULTS}/logs/gather.log",
    benchmark:
        f"{RESULTS}/benchmarks/gather.tsv"
    threads: 1
    script:
        "../scripts/gather_blocks_and_distances.py"
