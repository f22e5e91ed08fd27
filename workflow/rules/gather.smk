# Every metric block into one dataset indexed by sample, N, seed and f.


rule gather:
    input:
        blocks=METRIC_FILES,
        code=GATHER_CODE,
    output:
        "results/dataset.nc",
    params:
        config=config_record(config),
    log:
        "results/logs/gather.log",
    benchmark:
        "results/benchmarks/gather.tsv"
    conda:
        "../envs/granet.yaml"
    script:
        "../scripts/gather.py"
