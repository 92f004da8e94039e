"""Rule report_page: the figures and the HTML page of one benchmark."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from validation.scoring.compare import foam_statistics, foam_series, load_runs, finest_ok  # noqa: E402,F401
from validation.report import figures as F  # noqa: E402
from validation.report import pages as P  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
sm = snakemake  # noqa: F821
bench = sm.params.benchmark
record = json.loads(Path(sm.input.metrics).read_text())
inputs = {k: list(v) for k, v in sm.input.items() if k != "metrics"}
runs = load_runs(inputs, bench)
fig_dir = Path(sm.output.figures)
fig_dir.mkdir(parents=True, exist_ok=True)

stats = {(r.solver, r.res): r.statistics for r in runs if r.ok}
series = {(r.solver, r.res): r.series for r in runs if r.ok}
sph_fin, foam_fin = finest_ok(runs, "sph"), finest_ok(runs, "foam")
sph_dir = None
if sph_fin is not None and sph_fin.ok:
    sph_dir = inputs["sph_runs"][int(sph_fin.res[1:])]
foam_fields = foam_fin.fields if foam_fin is not None and foam_fin.ok else None

figures = []
for make in (
    lambda: F.fig_trade(record, fig_dir / "trade.png"),
    lambda: F.fig_model_error(record, fig_dir / "model_error.png"),
    lambda: F.fig_profiles(record, bench, stats, fig_dir / "profiles.png"),
    lambda: F.fig_front(record, bench, series, sm.params.reference_data, fig_dir / "front.png"),
    lambda: F.fig_open_channel(record, bench, runs, fig_dir / "open_channel.png"),
    lambda: F.fig_snapshots(record, bench, sph_dir, foam_fields, fig_dir / "snapshots.png"),
):
    try:
        f = make()
    except Exception:  # one broken figure must not lose the page
        log.exception("figure failed")
        f = None
    if f is not None:
        figures.append(f)
extra_html, extra_figures = "", []
if sm.wildcards.benchmark == "stepped_spillway":  # its own figures, animation and tables
    from validation.benchmarks import stepped_spillway_figures as SF
    try:
        from validation.scoring.compare import load_variants
        more, extra_html = SF.page(record, bench, runs, fig_dir, load_variants(inputs, bench))
        figures += more
    except Exception:
        log.exception("stepped_spillway figures failed")
if sm.wildcards.benchmark == "turbulent_channel":  # history and the window's halves, from the particles
    from validation.benchmarks import turbulent_channel as TC
    from validation.scoring.compare import load_variants
    try:
        start = float(bench.get("statistics", {}).get("start", 0.0))
        end = float(bench["sph"]["set"].get("time.end", start))
        long = bench.get("long_window") or {}

        def window_of(variant, default):
            """(t0, t1, label suffix) of a variant: config <benchmark>.long_window if it says window: long."""
            if variant.get("window") != "long":
                return (*default, "")
            t0, t1 = float(long["start"]), float(long["end"])
            return t0, t1, f", long window {t0:g}-{t1:g} s"

        dirs = [Path(inputs["sph_runs"][int(r.res[1:])]) for r in runs if r.solver == "sph" and r.ok]
        labels, windows = [None] * len(dirs), [(start, end)] * len(dirs)
        # the scene's variants (config sph.variants), one spacing each, labelled as the profile says
        defs = {f"v_{v['name']}": v for v in bench["sph"].get("variants", [])}
        for path in inputs.get("sph_variant_runs", []):
            v = defs.get(Path(path).parent.name, {})
            if (Path(path) / "run.json").exists():
                dirs.append(Path(path))
                spacing = bench["sph"]["spacings"][v.get("resolution", 0)]
                t0, t1, suffix = window_of(v, (start, end))
                windows.append((t0, t1))
                labels.append(f"{v.get('label', Path(path).parent.name)}, r0 = {spacing:g} m{suffix}")
        foam_start = float(bench["foam"].get("set", {}).get("averageStart", start))
        foam_end = float(bench["foam"].get("set", {}).get("endTime", end))
        depth = float(bench["parameters"]["depth"])
        twins = [{"label": f"OpenFOAM dx = {r.dx:g} m", "fields": r.fields, "start": foam_start, "end": foam_end,
                  "depth": depth, "log": Path(inputs["foam_cases"][int(r.res[1:])]) / "log.pimpleFoam"}
                 for r in runs if r.solver == "foam" and r.ok]
        foam_defs = {f"v_{v['name']}": v for v in bench["foam"].get("variants", [])}
        cases = {Path(c).parent.name: Path(c) for c in inputs.get("foam_variant_cases", [])}
        for r in load_variants(inputs, bench):       # the twin's variants (config foam.variants)
            v = foam_defs.get(r.res, {})
            t0, t1, suffix = window_of(v, (foam_start, foam_end))
            if r.ok:
                twins.append({"label": f"OpenFOAM dx = {r.dx:g} m, {v.get('label', r.res)}{suffix}", "fields": r.fields,
                              "start": t0, "end": t1, "depth": depth, "log": cases[r.res] / "log.pimpleFoam"})
        more, html_tc = TC.page(dirs, start, end, fig_dir, float(bench["parameters"]["u_star"]),
                                float(bench["parameters"]["nu"]), labels=labels, foam=twins, windows=windows)
        extra_figures += more  # drawn in their own section, after its heading and tables
        extra_html += html_tc
    except Exception:
        log.exception("turbulent_channel particle statistics failed")
if not figures and not extra_figures:  # keep the directory non-empty for snakemake's report
    (fig_dir / "README.txt").write_text("no figures: no run produced data\n")
baseline = None
if "baseline" in sm.input.keys():  # the lead box names a regression against the stored baseline
    from validation.scoring import baseline as B
    baseline = B.load(sm.input.baseline)
P.benchmark_page(record, bench, figures, sm.output.page, fig_dir.name, extra_html=extra_html, baseline=baseline,
                 extra_figures=extra_figures)
log.info("page %s with %d figures", sm.output.page, len(figures))
