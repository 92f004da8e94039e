# Resources of every rule: threads, mem_mb (MiB) and runtime (minutes), from a
# job's resolution and the measured cost of its stage. The scheme, the numbers
# and where they were measured: workflow/README.md, "Resources and profiles", and
# docs/findings/solver.md.
#
# - threads are the cores a job uses: 1 unless its solver runs in parallel and
#   the run is large enough to gain from it (SPH: particles / 20,000;
#   OpenFOAM: cells / 40,000), capped at 8 and 16; Snakemake lowers them to
#   --cores on one machine.
# - mem_mb: the SPH rules from sph.scene.estimated_memory_bytes, OpenFOAM
#   from its cells, the light stages a fixed allowance.
# - runtime: SAFETY x the predicted wall time (steps x cost per step, or
#   the cap of a capped stage), at least RUNTIME_FLOOR, times the attempt:
#   a job that hits its limit on a cluster is resubmitted with twice, then
#   three times, the time, and sph_run resumes from its last snapshot.
import math
from functools import lru_cache

RUNTIME_FLOOR = 10  # minutes: no job asks for less (start-up, Numba's compile, a scheduler's granularity)
SAFETY = 3.0  # predicted wall time x 3: a busier or slower node, LES and walls on, output
LIGHT_MEM_MB = 1000  # the stages that read, grid, compare and plot: 105-300 MB measured (benchmark records)

# SPH (sph_run, sph_grid, dam-break study): cost of one step, one thread
# (sph bench and the workflow's run.json files on this machine, docs/findings/solver.md)
SPH_STEP_S = 1.5e-4  # per step, any size: 0.13-0.2 ms at 50-200 particles (2D)
SPH_PARTICLE_STEP_S = {2: 0.6e-6, 3: 2.5e-6}  # 2D 0.43-0.75 us at 2,000-40,000; 3D 2.2-2.5 us at 97,336
SPH_START_S = 120.0  # Python, the scene and a cold Numba compile (30-35 s for a 2D scene on one busy core)
SPH_PARTICLES_PER_THREAD = 20_000
SPH_MAX_THREADS = 8
PARALLEL_EFFICIENCY = 0.7  # 2 threads: 1.4-1.8x on an idle machine (2,000-97,336 particles)
SPH_MEMORY_MARGIN = 1.25  # on the estimate, plus 256 MiB: a cold compile peaks at 480 MiB for 575 particles
SPH_FALLBACK_MEM_MB = 2000  # when the scene cannot be read at plan time

# OpenFOAM (foam_run, foam_sample): a run's time steps and cost per cell and step, scaled
# from one measured run of each case (the default profile's resolutions, one rank, this
# machine): steps = steps_ref (end / end_ref) (cells / cells_ref)^exponent, cells = nx ny nz
# before subsetMesh.  The exponent is 1/d where the Courant number limits dt (dt ~ dx), and
# where maxDiffusionNumber does (dt ~ dy^2) 2 for laminar_channel (it refines ny only) and 1
# for open_channel (both axes).  Cost per cell-step: the measured one x 1.5, rounded up.
FOAM_COST = {  # case: (cells_ref, end_ref, steps_ref, exponent, seconds per cell and step)
    "laminar_channel": (160, 0.4, 4000, 2.0, 2.0e-6),  # 4,000 steps in 4 s, mostly the per-step cost
    "open_channel": (4000, 1.0, 10000, 1.0, 1.5e-6),  # 48 s: 0.95 us a cell-step
    "turbulent_channel": (4000, 10.0, 428, 1.0 / 3.0, 5.0e-6),  # 6 s: 3.3 us
    "dam_break": (10960, 1.0, 1913, 0.5, 9.0e-6),  # 121 s: 5.7 us (2.5 us at 2,720 cells)
    "dam_break_obstacle": (9200, 1.0, 3600, 0.5, 9.0e-6),  # 2,970 steps to 0.82 s, 4 us (CPU time)
    "stepped_spillway": (2600, 1.0, 1277, 0.5, 6.0e-6),  # 14 s: 3.8 us
}
FOAM_STEP_S = 1.0e-3  # per time step at any size (0.7-1 ms at 160 cells)
FOAM_START_S = 30.0  # blockMesh, topoSet, setFields, Python, the record
FOAM_CELLS_PER_RANK = 40_000  # below: one rank (2 ranks were 2.1-2.6x slower at 2,720 and 10,960 cells)
FOAM_MAX_RANKS = 16
FOAM_MEM_MB = (500, 200, 4.0e-3)  # base, per rank, per cell: 105-226 MB measured at up to 4,000 cells


def _minutes(seconds, attempt=1):
    return int(max(RUNTIME_FLOOR, math.ceil(SAFETY * seconds / 60.0)) * attempt)


def _round_mb(mb):
    return int(math.ceil(mb / 100.0) * 100)


def _speedup(threads):
    return 1.0 if threads <= 1 else PARALLEL_EFFICIENCY * threads


def light_runtime(wildcards, attempt):
    return RUNTIME_FLOOR * attempt


# `resources: **LIGHT` for the stages that read, compare and plot (one core)
LIGHT = dict(mem_mb=LIGHT_MEM_MB, runtime=light_runtime)


# ---- SPH
def _override_text(key, value):
    text = json.dumps(value) if isinstance(value, (list, dict, bool)) else str(value)
    return f"{key}={text}"


@lru_cache(maxsize=None)
def _scene(name, overrides):
    """The resolved scene with its overrides, or None when sph cannot load it here."""
    try:
        from sph import scene as sph_scene

        return sph_scene.load(name, list(overrides))
    except Exception:  # the CLI is missing or the scene is not built in: planning goes on
        return None


def _sph_job_scene(wildcards):
    overrides = tuple(_override_text(k, v) for k, v in sph_settings(wildcards).items())
    return _scene(sph_scene(wildcards), overrides)


def sph_particles(scene):
    from sph import scene as sph_scene

    return sph_scene.estimated_particles(scene)


def sph_threads_for(scene):
    if scene is None:
        return 1
    return int(min(SPH_MAX_THREADS, max(1, sph_particles(scene) // SPH_PARTICLES_PER_THREAD)))


def sph_seconds(scene, threads):
    """Predicted wall time of a run: steps x (per-step + per-particle cost) + snapshots + start."""
    p = scene["particles"]
    h = float(p["spacing"]) * float(p.get("h_over_spacing", 1.3))
    phases = scene["phases"].values()
    c0 = max(float(ph["c0"]) for ph in phases)
    nu = max(float(ph["mu"]) / float(ph["rho0"]) for ph in phases)
    dt = float(scene["numerics"].get("dt_factor", 1.0)) * min(0.25 * h / (1.1 * c0), 0.125 * h * h / nu if nu > 0 else math.inf)
    steps = float(scene["time"]["end"]) / dt
    n = sph_particles(scene)
    snapshots = float(scene["time"]["end"]) / float(scene["time"].get("output_interval") or scene["time"]["end"])
    # the per-particle cost is the paper's h = 1.3 r0's; a wider kernel has (h / 1.3 r0)^d times the
    # neighbours (an upper bound: part of a step's cost is per particle, not per pair)
    neighbours = max(1.0, float(p.get("h_over_spacing", 1.3)) / 1.3) ** scene["dimension"]
    step = SPH_STEP_S + n * SPH_PARTICLE_STEP_S[scene["dimension"]] * neighbours
    return SPH_START_S + steps * step / _speedup(threads) + snapshots * (0.05 + 2e-7 * n)


def sph_mem_mb_for(scene):
    if scene is None:
        return SPH_FALLBACK_MEM_MB
    from sph import scene as sph_scene

    return _round_mb(SPH_MEMORY_MARGIN * sph_scene.estimated_memory_bytes(scene, sph_threads_for(scene)) / 2**20 + 256)


def sph_threads(wildcards):
    return sph_threads_for(_sph_job_scene(wildcards))


def sph_mem_mb(wildcards):
    return sph_mem_mb_for(_sph_job_scene(wildcards))


def sph_runtime(wildcards, attempt):
    scene = _sph_job_scene(wildcards)
    if scene is None:
        return 60 * attempt
    return _minutes(sph_seconds(scene, sph_threads_for(scene)), attempt)


def _sph_run_scenes(benchmark):
    w = SimpleNamespace(benchmark=benchmark)
    scenes = sph_runs_scenes(w)
    return [_scene(scenes[res], tuple(_override_text(k, v) for k, v in settings.items()))
            for res, settings in sph_runs_settings(w).items()]


def sph_kernels_mem_mb(wildcards):
    """sph_kernels builds each run's scene (one at a time) and compiles: the largest run's memory."""
    return max(sph_mem_mb_for(scene) for scene in _sph_run_scenes(wildcards.benchmark))


def sph_kernels_runtime(wildcards, attempt):
    """A cold compile per kernel set (the runs of a benchmark share one or two) and each scene's set-up."""
    return _minutes(SPH_START_S * len(_sph_run_scenes(wildcards.benchmark)), attempt)


def sph_grid_mem_mb(wildcards):
    """The snapshots are read one at a time; the gridded fields (~12 per point) stay in memory."""
    scene = _sph_job_scene(wildcards)
    grid = BENCHMARKS[wildcards.benchmark]["grid"]
    points = math.prod(int(axis[2]) for axis in grid.values())
    if scene is None:
        return LIGHT_MEM_MB
    t = scene["time"]
    snapshots = 1 + float(t["end"]) / float(t.get("output_interval") or t["end"])
    n = sph_particles(scene)
    return _round_mb(LIGHT_MEM_MB + 2 * (points * snapshots * 12 * 8 + n * 1000) / 2**20)


# ---- OpenFOAM
@lru_cache(maxsize=None)
def _case_defaults(case):
    try:
        from validation.foam.run import read_parameters

        return read_parameters(f"foam_cases/{case}")
    except Exception:
        return {}


def foam_cells(wildcards):
    """nx ny nz of the job's caseParameters (the mesh before subsetMesh cuts obstacles and steps)."""
    case = BENCHMARKS[wildcards.benchmark]["foam"]["case"]
    parameters = {**_case_defaults(case), **foam_settings(wildcards)}
    return math.prod(int(parameters.get(axis, 1)) for axis in ("nx", "ny", "nz"))


def _foam_job(wildcards):
    case = BENCHMARKS[wildcards.benchmark]["foam"]["case"]
    parameters = {**_case_defaults(case), **foam_settings(wildcards)}
    return case, parameters, foam_cells(wildcards)


def foam_threads(wildcards):
    """MPI ranks: one per FOAM_CELLS_PER_RANK cells, at least one."""
    return int(min(FOAM_MAX_RANKS, max(1, foam_cells(wildcards) // FOAM_CELLS_PER_RANK)))


def foam_mem_mb(wildcards, threads):
    base, per_rank, per_cell = FOAM_MEM_MB
    return _round_mb(base + per_rank * threads + per_cell * foam_cells(wildcards))


def foam_seconds(case, parameters, cells, ranks):
    cells_ref, end_ref, steps_ref, exponent, cell_step_s = FOAM_COST.get(case, (1000, 1.0, 10000, 1.0, 1e-5))
    end = float(parameters.get("endTime", end_ref))
    steps = steps_ref * (end / end_ref) * (cells / cells_ref) ** exponent
    return FOAM_START_S + steps * (FOAM_STEP_S + cells * cell_step_s) / _speedup(ranks)


def foam_runtime(wildcards, threads, attempt):
    return _minutes(foam_seconds(*_foam_job(wildcards), threads), attempt)


def foam_sample_mem_mb(wildcards):
    """foamlib reads every written time's fields (~10 values a cell), sampled onto the grid."""
    case, parameters, cells = _foam_job(wildcards)
    end, interval = float(parameters.get("endTime", 1.0)), float(parameters.get("writeInterval", 1.0))
    times = 1 + end / interval
    grid = BENCHMARKS[wildcards.benchmark]["grid"]
    points = math.prod(int(axis[2]) for axis in grid.values())
    return _round_mb(LIGHT_MEM_MB + 2 * times * (cells * 10 + points * 12) * 8 / 2**20)


# ---- dam-break study (workflow/rules/dam_break.smk): in-process runs, one thread each
def _study_scene(name, spacing, t_end):
    return _scene(name, (f"particles.spacing={spacing}", f"time.end={t_end}"))


def stability_runtime(wildcards, attempt):
    """Every distinct row is capped at stability_max_wall s; then the option-cost bench (~2 min)."""
    try:
        from validation.benchmarks import dam_break_stability as S

        rows = S.rows(float(DAM_BREAK_STUDY.get("stability_spacing", 0.0073)),
                      str(DAM_BREAK_STUDY.get("stability_rows", "default")))
        distinct = len({(name, frozenset(overrides)) for _, _, name, overrides in rows})
    except Exception:
        distinct = 30
    seconds = distinct * float(DAM_BREAK_STUDY.get("stability_max_wall", 240.0)) + 240.0
    return int(max(RUNTIME_FLOOR, math.ceil(1.25 * seconds / 60.0)) * attempt)


# validation/benchmarks/air_robustness.py's rows to 1 s, measured on this machine (one thread each, two to four
# runs at a time, issue 9 notes): the obstacle rows 60-1,720 s (air filling the tank at L/20:
# 1,110-1,720 s), the spillway at 6 mm 550-850 s, at 4 mm 2,460 s; 18 rows ~11,000 s in all
AIR_ROBUSTNESS_S = 11_000.0


def air_robustness_runtime(wildcards, attempt):
    """The measured sum, scaled with the end time (config air_robustness_t_end), x SAFETY."""
    t_end = float(DAM_BREAK_STUDY.get("air_robustness_t_end", 1.0))
    return _minutes(AIR_ROBUSTNESS_S * t_end + SPH_START_S, attempt)


def air_robustness_mem_mb(wildcards=None):
    """The largest row's scene (the spillway at 4 mm), + 500 for the summary."""
    try:
        from validation.benchmarks import air_robustness as A

        scenes = [_scene(r["scene"], tuple(r["overrides"])) for r in A.rows()]
    except Exception:
        scenes = [None]
    return max(sph_mem_mb_for(s) for s in scenes) + 500


def study_runs():
    """(scene, run count) of the study: three wall treatments, the obstacle with and without air."""
    spacing = DAM_BREAK_STUDY.get("spacing", 0.00365)
    obstacle = DAM_BREAK_STUDY.get("obstacle_spacing", spacing)
    t_end = DAM_BREAK_STUDY.get("t_end", 1.0)
    return [(_study_scene("dam_break", spacing, t_end), 3),
            (_study_scene("dam_break_obstacle", obstacle, t_end), 1),
            (_study_scene("dam_break_obstacle_air", obstacle, t_end), 1)]


def gate_runs():
    """(scene, run count) of the gate study: the instant release and one run per gate speed."""
    spacing = DAM_BREAK_STUDY.get("gate_spacing", 0.0073)
    t_end = DAM_BREAK_STUDY.get("t_end", 1.0)
    return [(_study_scene("dam_break", spacing, t_end), 1),
            (_study_scene("dam_break_gate", spacing, t_end), len(DAM_BREAK_STUDY.get("gate_speeds", [])))]


def gate_mem_mb(wildcards=None):
    runs = [scene for scene, _ in gate_runs() if scene is not None]
    return max([sph_mem_mb_for(scene) for scene in runs] or [SPH_FALLBACK_MEM_MB]) + 500  # + the figure


def gate_runtime(wildcards, attempt):
    runs = gate_runs()
    if any(scene is None for scene, _ in runs):
        return 120 * attempt
    seconds = sum(count * (sph_seconds(scene, 1) - SPH_START_S) for scene, count in runs) + SPH_START_S
    return _minutes(seconds, attempt)


def study_threads(wildcards=None):
    runs = [scene for scene, _ in study_runs() if scene is not None]
    return max([sph_threads_for(scene) for scene in runs] or [1])


def study_mem_mb(wildcards=None):
    runs = [scene for scene, _ in study_runs() if scene is not None]
    return max([sph_mem_mb_for(scene) for scene in runs] or [SPH_FALLBACK_MEM_MB]) + 500  # + figures


def study_runtime(wildcards, attempt):
    runs = study_runs()
    if any(scene is None for scene, _ in runs):
        return 120 * attempt
    threads = study_threads()
    seconds = sum(count * (sph_seconds(scene, threads) - SPH_START_S) for scene, count in runs) + SPH_START_S
    return _minutes(seconds, attempt)


# ---- priorities: the longest job first
# Snakemake starts, among the jobs whose inputs exist, those of highest priority first; without one it
# starts them in the DAG's order, and on two cores the longest runs (the stepped spillway's finest SPH
# run, the stability table) began an hour into the default profile and ran alone at its end. Each
# heavy rule's priority is its predicted wall time in minutes (the runtime above, before SAFETY and
# the attempt), so the longest start first and the short ones fill the other core (longest processing
# time first, Graham 1969); sph_kernels takes its benchmark's longest run's, which waits for it.
def _priority(seconds):
    return int(math.ceil(seconds / 60.0))


def _sph_priority(scene):
    return 0 if scene is None else _priority(sph_seconds(scene, sph_threads_for(scene)))


def sph_run_priority(wildcards):
    return _sph_priority(_sph_job_scene(wildcards))


def sph_kernels_priority(wildcards):
    return max([_sph_priority(s) for s in _sph_run_scenes(wildcards.benchmark)] or [0]) + 1


def foam_run_priority(wildcards):
    return _priority(foam_seconds(*_foam_job(wildcards), foam_threads(wildcards)))


def stability_priority(wildcards):
    """The capped rows' bound: the table is the profile's longest single job wherever it runs rows of real air."""
    return int(stability_runtime(wildcards, 1) / 1.25)


def gate_priority(wildcards):
    return int(gate_runtime(wildcards, 1) / SAFETY)


def study_priority(wildcards):
    return int(study_runtime(wildcards, 1) / SAFETY)
