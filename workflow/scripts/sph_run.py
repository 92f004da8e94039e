"""Rule sph_run: `sph run SCENE --out DIR --set ...` with its output in the rule's log."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import run_solver, set_args, setup_logging, write_status  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
p = snakemake.params  # noqa: F821
out = Path(snakemake.output.run)  # noqa: F821
if not p.command:
    raise SystemExit("the sph command is not installed (pip install -e . in the project's .venv)")
cmd = [p.command, "run", p.scene, "--out", str(out)] + set_args(p.settings)
rc, wall = run_solver(cmd, snakemake.log[0], snakemake.threads, log)  # noqa: F821
ok = rc == 0 and (out / "run.json").exists()
write_status(out, solver="sph", command=cmd, exit_code=rc, wall_time_s=wall, ok=ok)
if not ok:
    log.error("sph run failed (exit %d); see the log above", rc)
    if p.fail_on_error:
        raise SystemExit(f"sph run failed with exit code {rc}")
