"""Rule sph_kernels: compile each distinct kernel set of a benchmark's SPH runs once.

Every run's scene (the benchmark's, or a variant's own, with its resolution's or variant's settings) is built here in turn, coarse
first; its ``Simulation.kernel_signature`` (the Numba types of the step) says whether an
earlier run already has its kernels.  Each new signature is compiled, or loaded from Numba's
cache (``Simulation.compile_kernels``), and so is the interpolation kernel of ``sph_grid``.
The ``sph_run`` jobs wait for this one, so they load what it compiled instead of each
compiling the same set beside the others, and no run's timed loop holds a compile.

Two benchmarks can share a kernel set (the dam break and the dam break with an obstacle): a
lock per signature (``results/<profile>/.kernel_locks/``) makes the second job wait for the
first and load what it compiled.  kernels.json: per run label its signature and particles;
per signature the seconds it took and whether it was compiled or found in the cache.  A scene that cannot be built is logged
and left to its run, which reports the error itself.
"""
import fcntl
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import set_args, setup_logging  # noqa: E402

from sph import interpolation, scene, simulation  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
start = time.perf_counter()
locks = Path(snakemake.output.kernels).parents[2] / ".kernel_locks"  # noqa: F821  (results/<profile>/)
locks.mkdir(exist_ok=True)
runs, kernels = {}, {}
for label, settings in p.runs.items():
    overrides = set_args(settings)[1::2]     # the KEY=VALUE of each --set sph_run passes
    try:
        sim = simulation.Simulation(scene.load(p.scenes.get(label, p.scene), overrides))
    except Exception as err:        # the run itself reports a bad scene, with its own exit status
        log.warning("%s: the scene cannot be built here (%s); its run compiles for itself", label, err)
        runs[label] = {"error": str(err)}
        continue
    signature = sim.kernel_signature()
    runs[label] = {"signature": signature, "particles": int(sim.n), "scene": sim.scene["name"]}
    if signature not in kernels:
        with open(locks / f"{signature}.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)     # another benchmark's job compiling the same set
            kernels[signature] = sim.compile_kernels()
        log.info("%s: kernel set %s, %.1f s (%s)", label, signature, kernels[signature]["seconds"],
                 "compiled" if kernels[signature]["compiled"] else "from the cache")
    del sim
record = {"scene": p.scene, "runs": runs, "kernels": kernels,
          "interpolation_seconds": interpolation.compile_kernels(),
          "wall_time_s": round(time.perf_counter() - start, 2)}
Path(snakemake.output.kernels).write_text(json.dumps(record, indent=1))  # noqa: F821
log.info("%d runs, %d kernel sets, %.1f s", len(runs), len(kernels), record["wall_time_s"])
