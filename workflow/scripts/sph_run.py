"""Rule sph_run: `sph run SCENE --out DIR --set ...` with its output in the rule's log.

The solver writes into ``run.partial/`` beside the rule's output ``run/``,
which it becomes when the run ends (finished, or failed: the report shows
it).  A run stopped by a signal (SIGTERM from a scheduler's time limit,
Ctrl-C: the solver writes a final snapshot, ``status: interrupted``, exit
130) fails the job and keeps ``run.partial/``; the next attempt of the same
command (a cluster profile's retry, or the next ``snakemake``) continues it
with ``sph run --resume``.  Snakemake removes a job's outputs before it runs
and after it fails, so the partial run lives outside them.  A fresh start empties
``run.partial/`` first, so ``sph run`` needs no ``--overwrite`` (it refuses a folder
holding a run: one this script could not empty stops here instead of mixing two runs).
"""
import json
import shutil
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import run_solver, set_args, setup_logging, write_status  # noqa: E402

INTERRUPTED = 130  # `sph run` after SIGTERM or Ctrl-C, once its final snapshot is written
RESUME_RECORD = "workflow_resume.json"

log = setup_logging(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
out = Path(snakemake.output.run)  # noqa: F821
work = out.with_name(out.name + ".partial")
if not p.command:
    raise SystemExit("the sph command is not installed (pip install -e . in the project's .venv)")
cmd = [p.command, "run", p.scene, "--out", str(work)] + set_args(p.settings)
job = {"command": cmd}
previous = json.loads((work / RESUME_RECORD).read_text()) if (work / RESUME_RECORD).exists() else None
resume = previous == job and any((work / "snapshots").glob("snap_*.nc"))
if resume:
    log.info("resuming the interrupted run in %s", work)
    cmd = cmd + ["--resume"]
else:
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    (work / RESUME_RECORD).write_text(json.dumps(job, indent=1))
rc, wall = run_solver(cmd, snakemake.log[0], snakemake.threads, log)  # noqa: F821
if rc == INTERRUPTED or rc < 0:
    raise SystemExit(f"sph run was interrupted (exit {rc}); {work} is kept, the next attempt resumes it")
(work / RESUME_RECORD).unlink()
shutil.rmtree(out, ignore_errors=True)
work.rename(out)
ok = rc == 0 and (out / "run.json").exists()
write_status(out, solver="sph", command=cmd, exit_code=rc, wall_time_s=wall, ok=ok, resumed=resume)
if not ok:
    log.error("sph run failed (exit %d); see the log above", rc)
    if p.fail_on_error:
        raise SystemExit(f"sph run failed with exit code {rc}")
