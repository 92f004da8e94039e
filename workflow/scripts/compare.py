"""Rule compare: every metric for every run; the summary; the observed order."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from validation.scoring.compare import dump, evaluate, load_runs, provenance  # noqa: E402
from validation.scoring.versions import versions  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
sm = snakemake  # noqa: F821
bench = sm.params.benchmark
inputs = {k: list(v) for k, v in sm.input.items()}
runs = load_runs(inputs, bench)
record = evaluate(bench, runs, sm.params.reference_data)
made = provenance(runs)  # the finest runs' scene and OpenFOAM record (not the first found, r0)
record.update(
    benchmark=sm.wildcards.benchmark, title=bench["title"], description=bench.get("description", ""),
    available=sm.params.available, foam_case=bench["foam"]["case"], versions=versions(made["foam_info"]),
    **made,
)
for r in record["runs"]:
    log.info("%s %s dx=%.4g size=%s wall=%.1fs %s", r["solver"], r["res"], r["dx"], r["size"], r["wall_time_s"], r["metrics"])
dump(record, sm.output.metrics)
