"""Every job of every profile declares threads, mem_mb and runtime, and the
cluster profile plans: dry runs (`snakemake -n`) read as text, no run needed.

The scheme is workflow/rules/resources.smk (workflow/README.md, "Resources
and profiles").  Some 30 s on two cores.
"""
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).parent / "snakemake")
CONFIGS = {"default": [], "smoke": ["--configfile", "config/smoke.yaml"],
           "paper": ["--configfile", "config/paper.yaml"]}
# the target rule runs nothing: Snakemake marks it done without starting a job
RUNS_NOTHING = {"validate"}

pytestmark = pytest.mark.skipif(not Path(SNAKEMAKE).exists(), reason="snakemake is not installed in this venv")


@pytest.fixture(scope="module")
def dry_run(tmp_path_factory):
    """dry_run(profile, config): the text of `snakemake validate -n` (each run once)."""
    done = {}

    def get(profile, config):
        if (profile, config) not in done:
            # a scratch results/report folder, so the dry run never sees (or touches) real outputs
            tmp = tmp_path_factory.mktemp(f"{profile}_{config}")
            cmd = [SNAKEMAKE, "validate", "-n", "--profile", f"workflow/profiles/{profile}", *CONFIGS[config],
                   "--config", f"results={tmp}/results", f"report_dir={tmp}/html", f"pdf={tmp}/report.pdf"]
            out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
            assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
            done[profile, config] = out.stdout + out.stderr
        return done[profile, config]

    return get


def jobs(text):
    """[(rule, wildcards, threads, resources)] of a dry run's job listing."""
    found = []
    for block in re.split(r"\n(?=\[[^\n]*\]\n(?:local)?rule )", text):
        rule = re.search(r"^(?:local)?rule (\w+):", block, re.M)
        if not rule:
            continue
        wildcards = re.search(r"^\s+wildcards: (.*)$", block, re.M)
        threads = re.search(r"^\s+threads: (\d+)$", block, re.M)   # not printed when 1
        listed = re.search(r"^\s+resources: (.*)$", block, re.M)
        resources = dict(kv.split("=", 1) for kv in listed.group(1).split(", ")) if listed else {}
        found.append((rule.group(1), wildcards.group(1) if wildcards else "",
                      int(threads.group(1)) if threads else 1, resources))
    return found


@pytest.mark.full
@pytest.mark.parametrize("config", CONFIGS)
def test_every_job_declares_threads_memory_and_runtime(config, dry_run):
    listed = jobs(dry_run("local", config))
    rules = {rule for rule, *_ in listed}
    assert {"sph_run", "foam_run", "foam_sample", "sph_grid", "compare", "report_index"} <= rules
    for rule, wildcards, threads, resources in listed:
        if rule in RUNS_NOTHING:
            continue
        assert threads >= 1, (rule, wildcards)
        assert int(resources.get("mem_mb", 0)) >= 500, (rule, wildcards, resources)
        assert int(resources.get("runtime", 0)) >= 10, (rule, wildcards, resources)


@pytest.mark.full
def test_the_default_profile_runs_one_core_jobs_side_by_side(dry_run):
    """Nothing in the default profile is large enough to gain from a second core
    (SPH below 20,000 particles, OpenFOAM below 40,000 cells, the stability rows
    on one thread): every job asks for one, so two run at once on two cores."""
    listed = jobs(dry_run("local", "default"))
    assert [(rule, w, t) for rule, w, t, _ in listed if t != 1] == []


@pytest.mark.full
def test_the_slurm_profile_plans_with_the_paper_counts(dry_run):
    """`snakemake --profile workflow/profiles/slurm -n validate` plans; the paper's finest
    OpenFOAM meshes get more than one MPI rank and every job a partition and a time limit."""
    listed = jobs(dry_run("slurm", "paper"))
    for rule, wildcards, threads, resources in listed:
        if rule in RUNS_NOTHING:
            continue
        assert "slurm_partition" in resources and int(resources["runtime"]) >= 10, (rule, resources)
    ranks = {w: t for rule, w, t, _ in listed if rule == "foam_run"}
    assert max(ranks.values()) > 1 and min(ranks.values()) == 1, ranks


@pytest.mark.full
def test_the_slurm_profile_plans_validate(dry_run):
    assert "This was a dry-run" in dry_run("slurm", "default")


def priorities(text):
    """{(rule, wildcards): (priority, runtime)} of a dry run's job listing (priority 0 is not printed)."""
    found = {}
    for block in re.split(r"\n(?=\[[^\n]*\]\n(?:local)?rule )", text):
        rule = re.search(r"^(?:local)?rule (\w+):", block, re.M)
        if not rule:
            continue
        wildcards = re.search(r"^\s+wildcards: (.*)$", block, re.M)
        priority = re.search(r"^\s+priority: (\d+)$", block, re.M)
        runtime = re.search(r"runtime=(\d+)", block)
        found[rule.group(1), wildcards.group(1) if wildcards else ""] = (
            int(priority.group(1)) if priority else 0, int(runtime.group(1)) if runtime else 0)
    return found


@pytest.mark.full
def test_the_longest_jobs_start_first_and_a_benchmarks_kernels_before_its_runs(dry_run):
    """Priorities follow the predicted wall time (longest processing time first): among the SPH and
    OpenFOAM runs a longer runtime never has a lower priority, each benchmark's sph_kernels job comes
    before its longest run, and the profile's two longest runs (results/<profile>/benchmarks), the
    turbulent channel's long window at h = 1.8 r0 and the stepped spillway's finest SPH run, outrank
    every other run."""
    listed = priorities(dry_run("local", "default"))
    for rule in ("sph_run", "foam_run"):
        runs = [v for (r, _), v in listed.items() if r == rule]
        assert len({p for p, _ in runs}) > 1, (rule, runs)
        by_runtime = sorted(runs, key=lambda v: (v[1], v[0]))
        assert [p for p, _ in by_runtime] == sorted(p for p, _ in by_runtime), (rule, runs)
    for (rule, wildcards), (priority, _) in listed.items():
        if rule == "sph_kernels":
            mine = [p for (r, w), (p, _) in listed.items() if r == "sph_run" and w.startswith(wildcards + ",")]
            assert mine and priority > max(mine), (wildcards, priority, mine)
    longest = ("benchmark=turbulent_channel, res=v_resolved", "benchmark=stepped_spillway, res=r1")
    top = [listed["sph_run", w][0] for w in longest]
    others = [p for (r, w), (p, _) in listed.items() if r in ("sph_run", "foam_run") and w not in longest]
    assert min(top) > max(others), (top, max(others))
