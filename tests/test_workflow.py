"""The Snakemake workflow: `--lint` clean and a dry run of every profile.

Neither needs an SPH or OpenFOAM run to exist; benchmarks whose scene or
case is missing are skipped at parse time.
"""
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = shutil.which("snakemake") or str(Path(sys.executable).parent / "snakemake")
PROFILES = [[], ["--configfile", "config/smoke.yaml"], ["--configfile", "config/paper.yaml"]]

pytestmark = pytest.mark.skipif(not Path(SNAKEMAKE).exists() and shutil.which("snakemake") is None,
                                reason="snakemake is not installed")


def snakemake(*args, tmp_path):
    # a scratch results/report folder, so the dry run never sees (or touches) real outputs
    cmd = [SNAKEMAKE, "--cores", "1", *args, "--config", f"results={tmp_path}/results",
           f"report_dir={tmp_path}/html", f"pdf={tmp_path}/report.pdf"]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_lint_is_clean(tmp_path):
    out = snakemake("--lint", tmp_path=tmp_path)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "Lints for" not in out.stdout + out.stderr


# CI's profile in the fast tier, the two others in the full one (each dry run builds its whole DAG)
@pytest.mark.parametrize("profile", [pytest.param(p, marks=() if name == "smoke" else pytest.mark.full, id=name)
                                     for p, name in zip(PROFILES, ["default", "smoke", "paper"])])
def test_dry_run_of_every_profile(profile, tmp_path):
    out = snakemake("validate", "-n", *profile, tmp_path=tmp_path)
    assert out.returncode == 0, out.stdout + out.stderr
    text = out.stdout + out.stderr
    assert "report_index" in text and "validate" in text
    assert "summary" in text  # results/<profile>/summary.json, what the baseline check reads


def test_config_schema_rejects_an_unknown_benchmark(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("benchmarks:\n  no_such_benchmark: {enabled: true}\n")
    out = snakemake("validate", "-n", "--configfile", str(bad), tmp_path=tmp_path)
    assert out.returncode != 0


@pytest.mark.full
def test_a_twin_variant_runs_once_at_its_resolution_and_reaches_the_page(tmp_path):
    """config foam.variants (stepped_spillway: the LES twin): one foam_run v_les with the finest
    resolution's cells and the variant's turbulence, sampled, and an input of the page."""
    out = snakemake(f"{tmp_path}/html/stepped_spillway.html", "-n", "-p", tmp_path=tmp_path)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert f"{tmp_path}/results/stepped_spillway/foam/v_les/case" in text
    assert f"{tmp_path}/results/stepped_spillway/foam/v_les/fields.nc" in text
    # the same cells as the finest resolution r2 (its memory and run-time requests follow from them)
    blocks = {b.split("output: ")[1].split()[0]: b for b in text.split("\n\n") if "output: " in b}
    resources = {k: next(line for line in b.splitlines() if "resources:" in line) for k, b in blocks.items()}
    les, r2 = (f"{tmp_path}/results/stepped_spillway/foam/{r}/case" for r in ("v_les", "r2"))
    assert resources[les] == resources[r2]


@pytest.mark.full
def test_the_long_window_variants_run_to_its_end_and_reach_the_page(tmp_path):
    """config turbulent_channel.long_window and the variants that say window: long (issue 21): the
    paper's scheme and turbulent_channel_resolved at H/8, and the twin at its coarsest grid, each an
    input of the page; the SPH runs' run-time requests follow from the long window's end (longer than
    their 10 s neighbours'), and the resolved variant's from its own scene's wider kernel (the twin's
    stays at the 10-minute floor either way)."""
    out = snakemake(f"{tmp_path}/html/turbulent_channel.html", "-n", tmp_path=tmp_path)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    # a job: its unindented "rule NAME:" line and the indented lines below it
    blocks = {b.split("output: ")[1].split()[0].rstrip(","): b for b in re.split(r"\n(?=\S)", text) if "output: " in b}

    def runtime(path):
        line = next(line for line in blocks[f"{tmp_path}/results/turbulent_channel/{path}"].splitlines()
                    if "resources:" in line)
        return int(line.split("runtime=")[1].split(",")[0])

    page = blocks[f"{tmp_path}/html/turbulent_channel.html"]
    for path in ("sph/v_paper_long/run", "sph/v_resolved/run", "foam/v_long/fields.nc"):
        assert f"{tmp_path}/results/turbulent_channel/{path}" in page, path
    assert runtime("sph/v_paper_long/run") > runtime("sph/v_no_les/run")
    assert runtime("sph/v_resolved/run") > runtime("sph/v_paper_long/run")
