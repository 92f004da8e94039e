# Which benchmarks run, at which resolutions, and the paths they write.
import json
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import yaml
from snakemake.exceptions import WorkflowError

RESULTS = config["results"]
REPORT = config["report_dir"]
BENCHMARKS = config["benchmarks"]
# the library code a stage runs: a change to it re-runs the stage (not the solvers)
GRID_CODE = ["sph/interpolation.py", "sph/statistics.py", "validation/gridding.py"]
COMPARE_CODE = ["validation/scoring/compare.py", "validation/metrics.py", "validation/surface.py", "validation/vocabulary.py",
                "validation/benchmarks/open_channel.py", "validation/benchmarks/stepped_spillway.py"]
REPORT_CODE = ["validation/report/figures.py", "validation/report/pages.py", "validation/report/pdf.py",
               "validation/report/text.py", "validation/report/style.py", "validation/report/tables.py",
               "validation/vocabulary.py", "validation/scoring/verdict.py",
               "validation/benchmarks/open_channel.py", "validation/benchmarks/stepped_spillway.py",
               "validation/benchmarks/stepped_spillway_figures.py", "validation/benchmarks/turbulent_channel.py",
               "validation/report/templates/base.html", "validation/report/templates/macros.html",
               "validation/report/templates/index.html", "validation/report/templates/benchmark.html",
               "validation/report/templates/report.css"]
FOAM_SAMPLE_CODE = ["validation/foam/read.py"]


def sph_scene(wildcards):
    """The scene of an SPH run: a variant's own (config sph.variants[].scene) or the benchmark's."""
    b = BENCHMARKS[wildcards.benchmark]["sph"]
    res = getattr(wildcards, "res", "")
    return _variant(wildcards.benchmark, "sph", res).get("scene", b["scene"]) if res.startswith("v_") else b["scene"]


def _builtin_scene_files(name):
    """A built-in scene's YAML and those of the scenes it extends (its key ``base``, in turn)."""
    files = []
    path = Path("sph/scenes") / f"{name}.yaml"
    while path.is_file() and str(path) not in files:     # a base that goes round: the loader says so
        files.append(str(path))
        base = (yaml.safe_load(path.read_text()) or {}).get("base")
        path = Path("sph/scenes") / f"{base}.yaml"
    return files


def sph_scene_file(wildcards):
    """The built-in scene YAML of a run (and of its base), if it is one; for the benchmark's
    kernel job (no run named) every run's: an edit to one re-runs the SPH side (a change to the
    solver's code does not: re-run those by deleting the runs)."""
    if hasattr(wildcards, "res"):
        scenes = [sph_scene(wildcards)]
    else:
        b = wildcards.benchmark
        scenes = [sph_scene(SimpleNamespace(benchmark=b, res=r)) for r in resolutions(b, "sph") + variants(b, "sph")]
    return sorted({f for name in scenes for f in _builtin_scene_files(name)})


def foam_case_files(wildcards):
    """The twin's case files (foam_cases/<case>/, its README aside): an edit to one re-runs the twin."""
    case = Path("foam_cases") / BENCHMARKS[wildcards.benchmark]["foam"]["case"]
    return sorted(str(f) for f in case.rglob("*") if f.is_file() and not f.name.startswith("README"))


def sph_command():
    """The `sph` CLI: config sph_command on PATH, else beside this Python."""
    cmd = config.get("sph_command", "sph")
    found = shutil.which(cmd) or shutil.which(str(Path(sys.executable).parent / cmd))
    return found


def _sph_scenes():
    """Built-in scenes listed by `sph scenes --names` (empty if the CLI is missing or fails). The names
    alone: the full listing builds every scene's particles, which on a cold Numba cache compiles for a
    minute or more, and a listing that timed out dropped the SPH side of the whole report."""
    cmd = sph_command()
    if cmd is None:
        return "", "the sph command is not installed"
    try:
        out = subprocess.run([cmd, "scenes", "--names"], capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as err:
        return "", f"`sph scenes` failed: {err}"
    if out.returncode != 0:
        return "", f"`sph scenes` failed: {out.stderr.strip()[-300:]}"
    return out.stdout, ""


def _availability():
    """Per enabled benchmark: which solver sides can run, and why not."""
    import re

    listing, why_sph = _sph_scenes()
    foam_module = Path("validation/foam/__main__.py").exists()
    result = {}
    for name, b in BENCHMARKS.items():
        if not b["enabled"]:
            continue
        scene = b["sph"]["scene"]
        case = b["foam"]["case"]
        sph_ok = bool(re.search(rf"(?<![\w-]){re.escape(scene)}(?![\w-])", listing))
        foam_ok = foam_module and Path(f"foam_cases/{case}/Allrun").exists()
        notes = []
        if not sph_ok:
            notes.append(why_sph or f"SPH scene '{scene}' is not among `sph scenes` yet")
        if not foam_ok:
            notes.append("validation/foam/ is missing" if not foam_module else f"foam_cases/{case}/Allrun does not exist yet")
        result[name] = {"sph": sph_ok, "foam": foam_ok, "notes": notes}
    return result


AVAILABLE = _availability()
# a benchmark with neither side runs nothing and gets a "skipped" note in the report;
# one with a single side is compared with its reference alone
RUNNABLE = [b for b, a in AVAILABLE.items() if a["sph"] or a["foam"]]


def resolutions(benchmark, solver):
    """Labels r0, r1, ... (coarse to fine) of a benchmark's resolutions."""
    b = BENCHMARKS[benchmark]
    n = len(b["sph"]["spacings"]) if solver == "sph" else len(b["foam"]["resolutions"])
    return [f"r{i}" for i in range(n)]


def _index(res):
    return int(res.lstrip("r"))


def variants(benchmark, solver):
    """A solver side's variants (config sph.variants / foam.variants): labels v_<name>, each run
    at one resolution; none where that side cannot run."""
    if not AVAILABLE.get(benchmark, {}).get(solver):
        return []
    return [f"v_{v['name']}" for v in BENCHMARKS[benchmark][solver].get("variants", [])]


def _variant(benchmark, solver, res):
    """The config entry of variant ``res`` (v_<name>) of a solver side."""
    return next(v for v in BENCHMARKS[benchmark][solver].get("variants", []) if f"v_{v['name']}" == res)


def long_window(benchmark):
    """config <benchmark>.long_window ({start, end[, output_interval, write_interval]}, s): the statistics window
    of the runs whose variant says ``window: long``, after its spin-up; none where not set."""
    window = BENCHMARKS[benchmark].get("long_window")
    if window is None:
        raise WorkflowError(f"{benchmark}: a variant asks for window: long, but {benchmark}.long_window is not set")
    return window


def sph_settings(wildcards):
    """The scene's overrides for a resolution r<i>, or for a variant v_<name>: the profile's
    settings, the spacing of its resolution (default the coarsest), the long window's end (and
    snapshot interval) if it asks for ``window: long``, and then its own."""
    b = BENCHMARKS[wildcards.benchmark]
    settings = dict(b["sph"].get("set", {}))
    if wildcards.res.startswith("v_"):
        variant = _variant(wildcards.benchmark, "sph", wildcards.res)
        settings["particles.spacing"] = b["sph"]["spacings"][variant.get("resolution", 0)]
        if variant.get("window") == "long":
            window = long_window(wildcards.benchmark)
            settings["time.end"] = window["end"]
            if "output_interval" in window:
                settings["time.output_interval"] = window["output_interval"]
        settings.update(variant.get("set", {}))
        return settings
    settings["particles.spacing"] = b["sph"]["spacings"][_index(wildcards.res)]
    return settings


def sph_runs_settings(wildcards):
    """{label: settings} of every SPH run of a benchmark (its resolutions, then its variants)."""
    b = wildcards.benchmark
    return {res: sph_settings(SimpleNamespace(benchmark=b, res=res))
            for res in resolutions(b, "sph") + variants(b, "sph")}


def sph_runs_scenes(wildcards):
    """{label: scene} of every SPH run of a benchmark, as sph_runs_settings."""
    b = wildcards.benchmark
    return {res: sph_scene(SimpleNamespace(benchmark=b, res=res)) for res in resolutions(b, "sph") + variants(b, "sph")}


def sph_kernels_input(wildcards):
    """The benchmark's kernels.json for a run still to be made, nothing for a run that exists: so
    an existing results folder (made before this rule existed, or after kernels.json, a temporary
    file, was removed) does not rerun its runs for it. A run rerun for another reason (an edited
    scene) compiles in its own process, as every run did before."""
    run = Path(RESULTS) / wildcards.benchmark / "sph" / wildcards.res / "run"
    return [] if run.exists() else [f"{RESULTS}/{wildcards.benchmark}/sph/kernels.json"]


def foam_settings(wildcards):
    """The twin's parameters for a resolution r<i>, or for a variant v_<name>: the settings of
    its resolution (default the finest), the long window's end and averaging start if it asks for
    ``window: long``, and then its own."""
    b = BENCHMARKS[wildcards.benchmark]
    settings = dict(b["foam"].get("set", {}))
    if wildcards.res.startswith("v_"):
        variant = _variant(wildcards.benchmark, "foam", wildcards.res)
        settings.update(b["foam"]["resolutions"][variant.get("resolution", -1)]["set"])
        if variant.get("window") == "long":     # the case's own names (foam_cases/<case>/README)
            window = long_window(wildcards.benchmark)
            settings.update({"endTime": window["end"], "averageStart": window["start"]})
            if "write_interval" in window:
                settings["writeInterval"] = window["write_interval"]
        settings.update(variant.get("set", {}))
        return settings
    settings.update(b["foam"]["resolutions"][_index(wildcards.res)]["set"])
    return settings


def solver_outputs(benchmark, solver, what):
    """Paths of one kind of output for every resolution of a solver side that can run."""
    if not AVAILABLE.get(benchmark, {}).get(solver):
        return []
    return [f"{RESULTS}/{benchmark}/{solver}/{r}/{what}" for r in resolutions(benchmark, solver)]


def benchmark_records(benchmark, solver):
    if not AVAILABLE.get(benchmark, {}).get(solver):
        return []
    rule_name = "sph_run" if solver == "sph" else "foam_run"
    return [f"{RESULTS}/benchmarks/{benchmark}/{rule_name}_{r}.tsv" for r in resolutions(benchmark, solver)]


wildcard_constraints:
    benchmark="|".join(BENCHMARKS) or "none",
    res=r"r\d+|v_[a-z0-9_]+",


def compare_inputs(wildcards):
    b = wildcards.benchmark
    return {
        "sph_fields": solver_outputs(b, "sph", "fields.nc"),
        "sph_statistics": solver_outputs(b, "sph", "statistics.nc"),
        "sph_series": solver_outputs(b, "sph", "series.nc"),
        "sph_runs": solver_outputs(b, "sph", "run"),
        "sph_costs": benchmark_records(b, "sph"),
        "foam_fields": solver_outputs(b, "foam", "fields.nc"),
        "foam_cases": solver_outputs(b, "foam", "case"),
        "foam_costs": benchmark_records(b, "foam"),
        # the twin's variants (config foam.variants), for the benchmark's own figures
        "foam_variant_fields": [f"{RESULTS}/{b}/foam/{v}/fields.nc" for v in variants(b, "foam")],
        "foam_variant_cases": [f"{RESULTS}/{b}/foam/{v}/case" for v in variants(b, "foam")],
        # the SPH scene's variants (config sph.variants), for the benchmark's own page
        "sph_variant_runs": [f"{RESULTS}/{b}/sph/{v}/run" for v in variants(b, "sph")],
    }


# ---- dam-break study (workflow/rules/dam_break.smk)
DAM_BREAK_STUDY = config.get("dam_break_study", {"enabled": False})


def dam_break_study_targets():
    if not DAM_BREAK_STUDY.get("enabled", False) or not (AVAILABLE.get("dam_break", {}).get("sph")):
        return []
    return [f"{REPORT}/dam_break_study.html"]


def dam_break_study_report_inputs(wildcards=None):
    """The study's page, figures and records for the index and PDF (none when the study is off)."""
    if not dam_break_study_targets():
        return {}
    return {
        "study_page": f"{REPORT}/dam_break_study.html",
        "study_figures": f"{REPORT}/dam_break_study_figures",
        "study_json": f"{RESULTS}/dam_break_study/study.json",
        "study_stability": f"{RESULTS}/dam_break_study/stability.json",
    }


def air_robustness_input(wildcards=None):
    """{"air": the rows' summary} where the profile runs validation/benchmarks/air_robustness.py, else {}."""
    if not DAM_BREAK_STUDY.get("air_robustness", False):
        return {}
    return {"air": f"{RESULTS}/dam_break_study/air_robustness.json"}


def _finest_foam_fields(benchmark):
    paths = solver_outputs(benchmark, "foam", "fields.nc")
    return paths[-1:] if paths else []


# threads, mem_mb and runtime of every rule (workflow/README.md, "Resources and profiles")
include: "resources.smk"
