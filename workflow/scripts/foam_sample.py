"""Rule foam_sample: `python -m validation.foam sample DIR --grid SPEC --out fields.nc`.

A failed case yields an empty dataset marked status=failed, so the report
can show it instead of the workflow stopping.
"""
import json
import sys
from pathlib import Path

import xarray as xr

sys.path.insert(0, str(Path(__file__).parent))
from _common import read_status, run_solver, setup_logging  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
case = Path(snakemake.input.case)  # noqa: F821
out = Path(snakemake.output.fields)  # noqa: F821
status = read_status(case)
if status.get("ok", True):
    cmd = [sys.executable, "-m", "validation.foam", "sample", str(case),
           "--grid", json.dumps(snakemake.params.grid), "--out", str(out)]  # noqa: F821
    rc, _ = run_solver(cmd, snakemake.log[0], 1, log)  # noqa: F821
    if rc != 0 or not out.exists():
        raise SystemExit(f"sampling {case} failed (exit {rc})")
else:
    log.warning("case %s failed; writing an empty dataset", case)
    xr.Dataset(attrs={"status": "failed", "case_dir": str(case)}).to_netcdf(out)
