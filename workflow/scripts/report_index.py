"""Rule report_index: the HTML index (summary table) and the PDF."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from validation import report as R  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
sm = snakemake  # noqa: F821
records = [json.loads(Path(p).read_text()) for p in sm.input.metrics]
figures = {r["benchmark"]: sorted(Path(d).glob("*.png")) for r, d in zip(records, sm.input.figures)}
available = sm.params.available
skipped = {b: a["notes"] for b, a in available.items() if b not in sm.params.runnable}
disabled = [b for b, cfg in sm.params.benchmarks.items() if not cfg["enabled"]]
foam_info = next((r.get("foam_info") for r in records if r.get("foam_info")), {})
vers = R.versions(foam_info)
studies = []
if "study_page" in sm.input.keys():  # the dam-break study (workflow/rules/dam_break.smk)
    from validation import dam_break as D

    studies.append(D.report_entry(json.loads(Path(sm.input.study_json).read_text()),
                                  json.loads(Path(sm.input.study_stability).read_text()),
                                  Path(sm.input.study_page).name, sorted(Path(sm.input.study_figures).glob("*.png"))))
Path(sm.output.index).parent.mkdir(parents=True, exist_ok=True)
R.index_page(records, skipped, disabled, sm.params.profile, vers, sm.output.index, studies)
Path(sm.output.pdf).parent.mkdir(parents=True, exist_ok=True)
R.write_pdf(records, figures, skipped, disabled, sm.params.profile, vers, sm.output.pdf, studies)
log.info("index %s, pdf %s: %d benchmarks, %d skipped", sm.output.index, sm.output.pdf, len(records), len(skipped))
