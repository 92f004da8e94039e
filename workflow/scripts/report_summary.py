"""Rule summary: results/<profile>/summary.json, every metric of the run (validation/scoring/baseline.py)."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from validation.scoring import baseline as B  # noqa: E402
from validation.scoring.versions import versions  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
sm = snakemake  # noqa: F821
records = [json.loads(Path(p).read_text()) for p in sm.input.metrics]
skipped = [b for b in sm.params.available if b not in sm.params.runnable]
disabled = [b for b, cfg in sm.params.benchmarks.items() if not cfg["enabled"]]
foam_info = next((r.get("foam_info") for r in records if r.get("foam_info")), {})
summary = B.build(records, sm.params.profile, versions(foam_info), skipped, disabled)
B.write(summary, sm.output.summary)
log.info("summary %s: %d metrics of %d benchmarks", sm.output.summary, len(summary["metrics"]), len(records))
