"""Rule calibration_claims: every fidelity claim of one setting of the protocol scan."""

from granet.joblog import job_log
from granet.study.calibration import setting_claims, write_claims

with job_log(snakemake.log[0]) as log:  # noqa: F821
    claims = setting_claims(
        snakemake.input.points,  # noqa: F821
        snakemake.input.blocks,  # noqa: F821
        snakemake.wildcards.setting,  # noqa: F821
    )
    write_claims(claims, snakemake.output[0])  # noqa: F821
    log.info("score %s of %s claims available", claims.attrs["score"], claims.attrs["available"])
