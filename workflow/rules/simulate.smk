# One jammed packing per sample, size N and seed. The seed is the wildcard itself; the resolved
# DEM parameters are a param, so changing a sample's parameters reruns only its simulations.


rule simulate:
    input:
        code=DEM_CODE,
    output:
        PACKING,
    params:
        parameters=lambda wildcards: SAMPLE_PARAMETERS[wildcards.sample],
    log:
        f"{RESULTS}/logs/simulate/{{sample}}/N{{n}}/seed{{seed}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/simulate/{{sample}}/N{{n}}/seed{{seed}}.tsv"
    threads: 1
    script:
        "../scripts/simulate.py"
