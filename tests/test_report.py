"""The report: pages, the PDF typeset from them, figures that draw only what has data."""
import shutil
import subprocess

import numpy as np
import pytest
import xarray as xr

from validation import metrics as M
from validation.report import figures as F
from validation.report import pages as P
from validation.report import pdf as PDF

METRIC = {"name": "u_profile_rel_l2", "kind": "laminar_u_profile", "reference": "analytic u(y)", "threshold": 0.05,
          "sense": "max", "source": "project choice", "sph": 0.0123, "foam": 0.0045, "sph_pass": True, "foam_pass": True,
          "sph_cost_s": 12.0, "foam_cost_s": 3.0, "sph_size": 800, "foam_size": 40, "spread": [], "peers": []}


def _record(name="laminar_channel"):
    runs = [{"solver": s, "res": f"r{i}", "dx": dx, "size": n, "wall_time_s": w, "max_rss_mb": 200.0, "status": "finished",
             "ok": True, "metrics": {"u_profile_rel_l2": e}}
            for s, rows in (("sph", [(0.002, 200, 4.0, 0.04), (0.001, 800, 12.0, 0.0123)]),
                            ("foam", [(0.002, 10, 1.0, 0.01), (0.001, 40, 3.0, 0.0045)]))
            for i, (dx, n, w, e) in enumerate(rows)]
    disc = {s: {"quantity": "u(y)", "norm": "rel. L2", "reference": f"{s} r1", "finest": "r1", "order": None,
                "runs": [{"res": "r0", "dx": 0.002, "size": 200, "wall_time_s": 4.0, "difference_to_finest": 0.01,
                          "error": None}, {"res": "r1", "dx": 0.001, "size": 800, "wall_time_s": 12.0,
                                           "difference_to_finest": 0.0, "error": None}]}
            for s in ("sph", "foam")}
    return {"benchmark": name, "title": "Laminar open channel on a 15 degree slope", "description": "Paper case 1.",
            "available": {"notes": []}, "summary": [dict(METRIC)], "runs": runs, "discretisation": disc,
            "model_error": {k: METRIC[k] for k in ("name", "kind", "reference", "threshold", "sense", "source",
                                                   "spread", "peers")},
            "trade_metric": "u_profile_rel_l2", "scene": {"fluid": [{"box": [0, 0.04, 0, 0.02]}]}, "foam_info": {},
            "foam_case": name, "versions": {"python": "3.11"}}


@pytest.fixture
def report_dir(tmp_path):
    """An index and one benchmark page, as the workflow writes them."""
    record = _record()
    bench = {"metrics": [{"name": "u_profile_rel_l2", "kind": "laminar_u_profile", "source": "project choice"}],
             "sph": {"scene": "laminar_channel"}}
    P.benchmark_page(record, bench, [], tmp_path / "laminar_channel.html", "laminar_channel_figures")
    P.index_page([record], {}, [], "smoke", {"python": "3.11"}, tmp_path / "index.html")
    return tmp_path


def test_pdf_html_is_every_page_in_order_with_links_inside_the_document(report_dir):
    text = PDF.pdf_html([report_dir / "index.html", report_dir / "laminar_channel.html"])
    assert text.index('id="page-index"') < text.index('id="page-laminar_channel"')
    assert 'href="#page-laminar_channel"' in text and 'href="#page-index"' in text
    assert 'href="laminar_channel.html"' not in text
    assert "@page{size:A4" in text  # the print stylesheet


def test_pdf_is_the_html_typeset(report_dir, tmp_path):
    out = tmp_path / "report.pdf"
    pages = PDF.write_pdf([report_dir / "index.html", report_dir / "laminar_channel.html"], out)
    assert pages >= 2 and out.read_bytes().startswith(b"%PDF")
    if shutil.which("pdftotext") is None:
        pytest.skip("pdftotext (poppler-utils) absent: the PDF's text is not read back")
    text = subprocess.run(["pdftotext", "-layout", str(out), "-"], capture_output=True, text=True, check=True).stdout
    # the summary table laid out as a table: metric, values and threshold on one line, as in the HTML
    row = next(line for line in text.splitlines() if "0.0123" in line and "0.0045" in line)
    assert "pass" in row and "0.05" in row
    assert "Laminar open channel on a 15 degree slope" in text  # the benchmark's page follows the index
    assert "SPH-LES validation report" in text


def test_every_table_of_the_pdf_fits_the_text_width(tmp_path):
    """No table is wider than A4's text width (the PDF has no horizontal scroll to fall back on), even with
    a long metric name."""
    weasyprint = pytest.importorskip("weasyprint")
    record = _record()
    record["summary"][0]["name"] = "surface_distance_vs_foam_rel_l2_" * 6
    P.index_page([record], {}, [], "smoke", {"python": "3.11"}, tmp_path / "index.html")
    pages = [tmp_path / "index.html"]
    document = weasyprint.HTML(string=PDF.pdf_html(pages), base_url=str(tmp_path)).render()

    def tables(box):
        if type(box).__name__ == "TableBox":
            yield box
        for child in getattr(box, "children", []):
            yield from tables(child)

    found = 0
    for page in document.pages:
        content = page._page_box.children[0]  # the page's html box: its width is the text width
        for table in tables(page._page_box):
            found += 1
            assert table.margin_width() <= content.width + 0.5
    assert found


def test_snapshot_figure_draws_no_empty_axes(tmp_path):
    """A single-phase OpenFOAM twin without an SPH run has nothing to draw: no figure; with an interface, a panel."""
    bench = {"snapshot_times": [0.5, 1.0]}
    record = {"benchmark": "turbulent_channel"}
    fields = xr.Dataset({"u": (("time", "x", "y"), np.zeros((1, 4, 4)))},
                        coords={"time": [0.5], "x": np.linspace(0, 1, 4), "y": np.linspace(0, 1, 4)})
    assert F.fig_snapshots(record, bench, None, fields, tmp_path / "s.png") is None
    x, y = np.linspace(0, 1, 20), np.linspace(0, 0.5, 10)
    alpha = (y[None, None, :] < 0.25).astype(float) * np.ones((1, 20, 1))
    vof = xr.Dataset({"alpha_water": (("time", "x", "y"), alpha)}, coords={"time": [1.0], "x": x, "y": y})
    out = F.fig_snapshots(record, {"snapshot_times": [1.0]}, None, vof, tmp_path / "s.png")
    assert out is not None and out.exists()


def _stats(u_scale):
    y = np.linspace(0.001, 0.019, 10)
    u = u_scale * (0.02 * y - y ** 2 / 2) * 9.81 * np.sin(np.radians(15.0)) / 1e-6
    return xr.Dataset({"u_mean": (("x", "y"), np.tile(u, (3, 1))),
                       "p_mean": (("x", "y"), np.tile(1000 * 9.81 * (0.02 - y), (3, 1)))},
                      coords={"x": [0.0, 0.01, 0.02], "y": y})


@pytest.fixture
def full_report(tmp_path, monkeypatch):
    """A synthetic report as the workflow writes it, figures included; every axis label drawn is kept."""
    import matplotlib.figure

    from validation.scoring import baseline as B

    labels = []
    save = matplotlib.figure.Figure.savefig

    def keep(fig, *a, **k):
        for ax in fig.axes:
            labels.extend([ax.get_xlabel(), ax.get_ylabel(), ax.get_title()])
        labels.append(fig._suptitle.get_text() if fig._suptitle else "")
        return save(fig, *a, **k)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", keep)
    record = _record()
    bench = {"metrics": [{"name": "u_profile_rel_l2", "kind": "laminar_u_profile", "source": "project choice"}],
             "sph": {"scene": "laminar_channel"}, "parameters": {"depth": 0.02, "nu": 1e-6, "slope_deg": 15.0}}
    figs = tmp_path / "laminar_channel_figures"
    figs.mkdir()
    stats = {("sph", "r0"): _stats(0.9), ("sph", "r1"): _stats(0.97), ("foam", "r0"): _stats(0.99), ("foam", "r1"): _stats(1.0)}
    made = [F.fig_trade(record, figs / "trade.png"), F.fig_model_error(record, figs / "model_error.png"),
            F.fig_profiles(record, bench, stats, figs / "profiles.png")]
    assert all(f is not None for f in made)
    P.benchmark_page(record, bench, made, tmp_path / "laminar_channel.html", figs.name)
    summary = B.build([record], "smoke", {"git_commit": "abc"})
    idx = tmp_path / "index_figures"
    idx.mkdir()
    head, trade = F.fig_headline(summary, idx / "headline.png"), F.fig_index_trade(summary, idx / "trade.png")
    assert head is not None and trade is not None
    P.index_page([record], {}, [], "smoke", {"python": "3.11"}, tmp_path / "index.html", summary=summary,
                 overview=f"{idx.name}/{head.name}", trade_figure=f"{idx.name}/{trade.name}")
    return tmp_path, labels, record


def test_every_figure_exists_every_table_has_a_header_no_heading_or_axis_is_a_metric_id(full_report):
    from tests.report_checks import problems, read

    folder, labels, record = full_report
    ids = [m["name"] for m in record["summary"]] + ["u_profile_rel_l2"]
    assert problems(folder, ids) == []
    assert len(read(folder / "index.html").images) == 2 and len(read(folder / "laminar_channel.html").images) == 3
    drawn = [text for text in labels if text]
    assert drawn and not [t for t in drawn if any(i in t for i in ids)], drawn


def test_index_leads_with_the_verdict_read_from_the_summary(full_report):
    folder, _, _ = full_report
    text = (folder / "index.html").read_text()
    verdict = text.index("<h2>Verdict</h2>")
    assert verdict < text.index("Key findings") < text.index("<img") < text.index("Every check")
    assert "2 checks scored: 2 pass, 0 fail" in text  # SPH 0.0123 and OpenFOAM 0.0045 against 0.05
    assert 'href="laminar_channel.html"' in text[verdict:text.index("Key findings")]  # each cell links its page
    page = (folder / "laminar_channel.html").read_text()
    assert "Figure 1." in page and "Figure 3." in page  # numbered captions
    assert "SPH: pass (1 of 1 checks pass)" in page


def test_a_fail_is_in_the_lead_box_and_on_the_index(tmp_path):
    record = _record()
    record["summary"][0].update(sph=0.08, sph_pass=False)
    bench = {"metrics": [{"name": "u_profile_rel_l2", "kind": "laminar_u_profile", "source": "project choice"}],
             "sph": {"scene": "laminar_channel"}}
    P.benchmark_page(record, bench, [], tmp_path / "laminar_channel.html", "laminar_channel_figures")
    P.index_page([record], {}, [], "smoke", {"python": "3.11"}, tmp_path / "index.html")
    page = (tmp_path / "laminar_channel.html").read_text()
    lead = page[page.index('class="lead"'):page.index("</div>")]
    assert "SPH fails" in lead and "0.08" in lead
    index = (tmp_path / "index.html").read_text()
    assert "SPH fails" in index[:index.index("Every check")]


def test_a_check_within_its_noise_is_said_so_on_the_page_and_the_index_not_failed(tmp_path):
    """issue 25 item 6: 0.06 against <= 0.05 with a noise of 0.008 (band 0.016) is 'within noise' in the
    lead box, the checks table, the matrix and the count; with 0.002 it is a FAIL as before."""
    bench = {"metrics": [{"name": "u_profile_rel_l2", "kind": "laminar_u_profile", "source": "project choice"}],
             "sph": {"scene": "laminar_channel"}}
    for noise, within in ((0.008, True), (0.002, False)):
        record = _record()
        record["summary"][0].update(sph=0.06, sph_pass=False, sph_noise=noise,
                                    sph_state=M.state(0.06, 0.05, "max", noise))
        P.benchmark_page(record, bench, [], tmp_path / "laminar_channel.html", "laminar_channel_figures")
        P.index_page([record], {}, [], "smoke", {"python": "3.11"}, tmp_path / "index.html")
        page = (tmp_path / "laminar_channel.html").read_text()
        lead = page[page.index('class="lead"'):page.index("</div>")]
        index = (tmp_path / "index.html").read_text()
        head = index[:index.index("Every check")]
        if within:
            assert "within noise" in lead and "SPH fails" not in lead and "0.06 ± 0.016" in lead
            assert "± 0.016" in page[page.index("Checks (finest run"):] and ">within noise<" in page
            assert "1 within their own noise of the threshold" in head and "SPH fails" not in head
            assert '<td class="noise"' in head
        else:
            assert "SPH fails" in lead and "within noise" not in lead
            assert "within their own noise" not in head


def test_the_pdf_has_contents_a_section_per_page_and_the_records_in_an_appendix(report_dir):
    text = PDF.pdf_html([report_dir / "index.html", report_dir / "laminar_channel.html"])
    assert text.index('id="contents"') < text.index('id="page-index"') < text.index('id="appendix"')
    appendix = text[text.index('id="appendix"'):]
    assert "Resolved SPH scene" in appendix and "Resolved SPH scene" not in text[:text.index('id="appendix"')]
    assert "thead{display:table-header-group}" in text.replace(" ", "")


@pytest.mark.full
def test_the_smoke_report_reads(tmp_path):
    """The smoke profile's report (made by `snakemake validate --configfile config/smoke.yaml` when absent):
    every figure a page references exists, every table has a header, no heading is a metric id."""
    import json
    from pathlib import Path

    from tests.report_checks import problems

    root = Path(__file__).resolve().parents[1]
    report = root / "reports" / "html" / "smoke"
    if not (report / "index.html").exists():
        subprocess.run([str(root / ".venv" / "bin" / "snakemake"), "validate", "--cores", "2", "--configfile",
                        "config/smoke.yaml"], cwd=root, check=True, timeout=3600)
    summary = json.loads((root / "results" / "smoke" / "summary.json").read_text())
    ids = {m["metric"] for m in summary["metrics"].values()}
    assert problems(report, ids) == []


def test_no_figure_runs_past_its_pdf_page(tmp_path):
    """A figure taller than A4 (the spillway's air fraction of five runs) is scaled to its page, caption and
    all, and a table split across pages repeats its header."""
    weasyprint = pytest.importorskip("weasyprint")
    import matplotlib.pyplot as plt

    record = _record()
    record["runs"] = record["runs"] * 30  # a long runs table: it spans pages
    figs = tmp_path / "laminar_channel_figures"
    figs.mkdir()
    fig = plt.figure(figsize=(8, 30))
    fig.savefig(figs / "profiles.png", dpi=40)
    plt.close(fig)
    bench = {"metrics": [{"name": "u_profile_rel_l2", "kind": "laminar_u_profile", "source": "project choice"}],
             "sph": {"scene": "laminar_channel"}}
    P.benchmark_page(record, bench, [figs / "profiles.png"], tmp_path / "laminar_channel.html", figs.name)
    document = weasyprint.HTML(string=PDF.pdf_html([tmp_path / "laminar_channel.html"]), base_url=str(tmp_path)).render()

    def boxes(box, *names):
        if type(box).__name__ in names:
            yield box
        for child in getattr(box, "children", []):
            yield from boxes(child, *names)

    images = 0
    for page in document.pages:
        area = page._page_box  # its content box is the page's text area
        top, bottom = area.content_box_y(), area.content_box_y() + area.height
        for img in boxes(area, "InlineReplacedBox", "BlockReplacedBox"):
            images += 1
            assert img.position_y >= top - 0.5 and img.position_y + img.margin_height() <= bottom + 0.5
    assert images
    # the runs table over several pages: each page that holds a part of it starts with its header
    headed = [p for p in document.pages if any("RSS" in getattr(t, "text", "")
                                               for t in boxes(p._page_box, "TextBox"))]
    assert len(headed) >= 2


def test_a_figure_that_does_not_fit_the_rest_of_a_pdf_page_leaves_at_most_half_of_it_empty(tmp_path):
    """issue 23: a figure keeps its caption and moves to the next page whole when it does not fit; so each,
    caption and all, is at most half the text area tall (the report's square and tall multi-panel shapes
    included), and two of them share a page."""
    weasyprint = pytest.importorskip("weasyprint")
    import matplotlib.pyplot as plt

    figs = tmp_path / "laminar_channel_figures"
    figs.mkdir()
    made = []
    for name, size in (("profiles", (11, 9.7)), ("snapshots", (8.8, 8.8)), ("front", (8, 30))):
        fig = plt.figure(figsize=size)
        fig.savefig(figs / f"{name}.png", dpi=40)
        plt.close(fig)
        made.append(figs / f"{name}.png")
    bench = {"metrics": [{"name": "u_profile_rel_l2", "kind": "laminar_u_profile", "source": "project choice"}],
             "sph": {"scene": "laminar_channel"}}
    P.benchmark_page(_record(), bench, made, tmp_path / "laminar_channel.html", figs.name)
    document = weasyprint.HTML(string=PDF.pdf_html([tmp_path / "laminar_channel.html"]), base_url=str(tmp_path)).render()

    def figures(box):
        if getattr(box, "element_tag", None) == "figure":
            yield box
            return
        for child in getattr(box, "children", []):
            yield from figures(child)

    per_page = []
    for page in document.pages:
        area = page._page_box
        found = list(figures(area))
        per_page.append(len(found))
        for f in found:
            assert f.margin_height() <= 0.5 * area.height, (f.margin_height(), area.height)
    assert sum(per_page) == len(made) and max(per_page) >= 2
