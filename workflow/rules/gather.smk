# Every metric block into one dataset indexed by sample, N, seed and f.


rule gather:
    input:
        blocks=METRIC_FILES,
        code=GATHER_CODE,
    output:
        f"{RESULTS}/dataset.nc",
    params:
        config=config_record(config),
    log:
        f"{RESULTS}/logs/gather.log",
    benchmark:
        f"{RESULTS}/benchmarks/gather.tsv"
    # the diagram distances between packings share the cores (granet.study.topology)
    threads: 2
    script:
        "../scripts/gather.py"
