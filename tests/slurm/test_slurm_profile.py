"""profiles/slurm stays in step with the workflow: every rule has its resources, and the
resource expressions evaluate to sane requests (checked by a dry run without the plugin)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPOSITORY = Path(__file__).resolve().parents[2]
PROFILE = REPOSITORY / "profiles" / "slurm" / "config.yaml"
SNAKEFILE = REPOSITORY / "Snakefile"
TEST_CONFIG = REPOSITORY / "config" / "test.yaml"
# rules that run no work of their own
AGGREGATE_RULES = {"all"}

pytestmark = pytest.mark.skipif(
    not (SNAKEFILE.exists() and TEST_CONFIG.exists()), reason="the workflow is not there"
)


def load_profile() -> dict:
    with PROFILE.open() as stream:
        return yaml.safe_load(stream)


def snakemake(*arguments: str, cwd: Path) -> str:
    """Run the main environment's Snakemake (no Slurm plugin) and return stdout + stderr."""
    result = subprocess.run(
        [sys.executable, "-m", "snakemake", "--snakefile", str(SNAKEFILE), *arguments],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    output = result.stdout + result.stderr
    assert result.returncode == 0, output[-4000:]
    return output


@pytest.fixture(scope="module")
def dry_run(tmp_path_factory) -> dict[str, list[dict[str, str]]]:
    """Resources of every job of the test config under the profile, by rule.

    The profile minus its executor and slurm-* keys (the plugin is not in this environment).
    """
    directory = tmp_path_factory.mktemp("profile")
    local_profile = {
        key: value
        for key, value in load_profile().items()
        if key != "executor" and not key.startswith("slurm-")
    }
    (directory / "profile").mkdir()
    (directory / "profile" / "config.yaml").write_text(yaml.safe_dump(local_profile))
    output = snakemake(
        "-n",
        "--cores",
        "2",
        "--profile",
        str(directory / "profile"),
        "--configfile",
        str(TEST_CONFIG),
        "--directory",
        str(directory / "run"),
        cwd=directory,
    )
    jobs: dict[str, list[dict[str, str]]] = {}
    rule = None
    for line in output.splitlines():
        match = re.match(r"\s*(?:local)?rule (\w+):", line)
        if match:
            rule = match.group(1)
            jobs.setdefault(rule, [])
            continue
        match = re.match(r"\s*(wildcards|resources): (.*)", line)
        if match and rule is not None:
            fields = dict(item.split("=", 1) for item in match.group(2).split(", "))
            if match.group(1) == "wildcards":
                jobs[rule].append({"wildcards": fields})
            elif jobs[rule] and "resources" not in jobs[rule][-1]:
                jobs[rule][-1]["resources"] = fields
            else:
                jobs[rule].append({"resources": fields})
    return jobs


def test_every_profile_rule_is_a_workflow_rule(tmp_path):
    output = snakemake("--list-rules", "--configfile", str(TEST_CONFIG), cwd=tmp_path)
    workflow_rules = set(re.findall(r"^(\w+)$", output, flags=re.MULTILINE))
    profile = load_profile()
    named = (
        set(profile["set-resources"]) | set(profile["set-threads"]) | set(profile.get("groups", {}))
    )
    assert named <= workflow_rules, (
        f"profile names rules the workflow lacks: {named - workflow_rules}"
    )


def test_every_rule_of_the_study_has_its_own_resources(dry_run):
    study_rules = set(dry_run) - AGGREGATE_RULES
    assert {"simulate", "metrics", "gather", "figures"} <= study_rules
    profile = load_profile()
    assert study_rules <= set(profile["set-resources"]), study_rules - set(profile["set-resources"])
    assert study_rules <= set(profile["set-threads"]), study_rules - set(profile["set-threads"])


def test_profile_sets_the_options_a_cluster_without_accounting_needs():
    profile = load_profile()
    assert profile["executor"] == "slurm"
    assert profile["slurm-status-command"] == "squeue"
    assert profile["slurm-no-account"] is True
    assert int(profile["slurm-init-seconds-before-status-checks"]) >= 1
    assert "slurm_partition" in profile["default-resources"]
    assert "slurm_account" not in profile["default-resources"]


def test_resource_expressions_give_positive_requests_for_every_job(dry_run):
    profile = load_profile()
    for rule in profile["set-resources"]:
        assert dry_run.get(rule), f"no {rule} job in the dry run of the test config"
        for job in dry_run[rule]:
            resources = job["resources"]
            assert int(resources["runtime"]) >= 1, (rule, resources)
            assert int(resources["mem_mb"]) >= 100, (rule, resources)
            assert resources["slurm_partition"] == profile["default-resources"]["slurm_partition"]


def test_simulation_requests_grow_with_the_number_of_grains(dry_run):
    by_size = {}
    for job in dry_run["simulate"]:
        by_size[int(job["wildcards"]["n"])] = int(job["resources"]["mem_mb"])
    assert len(by_size) >= 2, "the test config should have two sizes"
    sizes = sorted(by_size)
    assert all(
        by_size[small] < by_size[large] for small, large in zip(sizes, sizes[1:], strict=False)
    )
