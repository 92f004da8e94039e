"""Rule report_index: the HTML index (summary table) and the PDF."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from validation.scoring import baseline as B  # noqa: E402
from validation.report import figures as F  # noqa: E402
from validation.report import pages as P  # noqa: E402
from validation.report import pdf as PDF  # noqa: E402
from validation.scoring.versions import versions  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
sm = snakemake  # noqa: F821
records = [json.loads(Path(p).read_text()) for p in sm.input.metrics]
available = sm.params.available
skipped = {b: a["notes"] for b, a in available.items() if b not in sm.params.runnable}
disabled = [b for b, cfg in sm.params.benchmarks.items() if not cfg["enabled"]]
foam_info = next((r.get("foam_info") for r in records if r.get("foam_info")), {})
vers = versions(foam_info)
studies, study_pages = [], []
if "study_page" in sm.input.keys():  # the dam-break study (workflow/rules/dam_break.smk)
    from validation.benchmarks import dam_break as D

    studies.append(D.report_entry(json.loads(Path(sm.input.study_json).read_text()),
                                  json.loads(Path(sm.input.study_stability).read_text()),
                                  Path(sm.input.study_page).name))
    study_pages.append(sm.input.study_page)
summary = B.load(sm.input.summary)
baseline = B.load(sm.input.baseline) if "baseline" in sm.input.keys() else None
fig_dir = Path(sm.output.figures)
fig_dir.mkdir(parents=True, exist_ok=True)
if summary is None:  # the index reads summary.json; without one (never in the workflow) built from the records
    summary = B.build(records, sm.params.profile, vers)
headline = F.fig_headline(summary, fig_dir / "model_error_vs_reference.png")
trade = F.fig_index_trade(summary, fig_dir / "error_vs_solver_time.png")
if headline is None and trade is None:  # keep the directory non-empty
    (fig_dir / "README.txt").write_text("no figure: no benchmark has a scored check or a finished run\n")
Path(sm.output.index).parent.mkdir(parents=True, exist_ok=True)
P.index_page(records, skipped, disabled, sm.params.profile, vers, sm.output.index, studies, summary=summary,
             baseline=baseline, overview=f"{fig_dir.name}/{headline.name}" if headline else None,
             trade_figure=f"{fig_dir.name}/{trade.name}" if trade else None)
Path(sm.output.pdf).parent.mkdir(parents=True, exist_ok=True)
# the PDF is the HTML: the index, every benchmark's page, the studies, typeset for A4
n_pages = PDF.write_pdf([sm.output.index, *sm.input.pages, *study_pages], sm.output.pdf)
if summary is not None and baseline is not None:
    bad = B.regressions(B.diff(summary, baseline))
    log.info("baseline: %d regression(s) %s", len(bad), [r["key"] for r in bad])
log.info("index %s, pdf %s (%d pages): %d benchmarks, %d skipped", sm.output.index, sm.output.pdf, n_pages,
         len(records), len(skipped))
