"""The workflow's config check (workflow/rules/common.smk) on copies of the test config, by dry
runs: an unstable time step or a config beyond the limits stops Snakemake before any job, naming
the key and the limit; a DEM parameter written ``1e5`` (a string in YAML 1.1) is the number
``granet simulate --config`` reads."""

from __future__ import annotations

import pytest

from granet.limits import MAX_GRAINS, MAX_JOBS, MAX_SEEDS

from .test_workflow import copy_workflow, planned_jobs, snakemake

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return copy_workflow(tmp_path_factory.mktemp("config-check"))


def variant_text(workdir, name: str, *changes: tuple[str, str]):
    """A copy of the test config with each text ``old`` (which must occur once) replaced."""
    text = (workdir / "test.yaml").read_text()
    for old, new in changes:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    path = workdir / f"{name}.yaml"
    path.write_text(text)
    return path


REFUSED = [
    (
        "unstable-time-step",
        # the quick preset emptied, so that dem.time_step is the one used
        [
            ("  quick:\n    time_step: 2.0e-4\n", "  quick: {}\n"),
            ("  time_step: 1.0e-4", "  time_step: 1"),
        ],  # fmt: skip
        # the limit 0.3 · 2 m_eff / (3 γ_s), m_eff = (7/9)² / 2, γ_s = 300: 2.016e-4
        ["dem.time_step = 1.0 for sample A at N = 64", "above the stability limit 0.0002016"],
    ),
    (
        "many-seeds",
        [("seeds: 2\n", "seeds: 1000000\n")],
        [f"seeds = 1000000 is above the limit {MAX_SEEDS}", "limits.max_seeds"],
    ),
    (
        "many-grains",
        [("  A: [64, 128]", "  A: [64, 1000000000]")],
        [f"sizes.A[1] = 1000000000 is above the limit {MAX_GRAINS}", "limits.max_grains"],
    ),
    (
        # 3 runs x (10^4 simulations + 10^4 seed blocks x 8 batches of width 0.25)
        "many-jobs",
        [
            ("seeds: 2\n", f"seeds: {MAX_SEEDS}\n"),
            ("seed_block: 2", "seed_block: 1"),
            ("threshold_batch_width: 1.0", "threshold_batch_width: 0.25"),
        ],
        [f"= {3 * 9 * MAX_SEEDS} is above the limit {MAX_JOBS}", "limits.max_jobs"],
    ),
]


@pytest.mark.parametrize("name, changes, words", REFUSED, ids=[r[0] for r in REFUSED])
def test_a_bad_config_stops_the_dry_run(workdir, name, changes, words):
    path = variant_text(workdir, name, *changes)
    code, output = snakemake(workdir, "-n", configfile=path, timeout=120)
    assert code != 0
    assert "invalid config" in output, output[-2000:]
    for word in words:
        assert word in output, output[-2000:]
    assert not (workdir / "results").exists()


def test_a_stiffness_written_1e5_is_the_number_1e5(workdir):
    path = variant_text(
        workdir, "stiffness-1e5", ("normal_stiffness: 1.0e+5", "normal_stiffness: 1e5")
    )
    code, output = snakemake(workdir, "-n", configfile=path, timeout=120)
    assert code == 0, output[-2000:]
    code, reference = snakemake(workdir, "-n", timeout=120)
    assert code == 0, reference[-2000:]
    # the same jobs as the config written 1.0e+5 (same parameters, same packings)
    assert sorted(map(str, planned_jobs(output))) == sorted(map(str, planned_jobs(reference)))
