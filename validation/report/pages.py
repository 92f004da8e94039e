"""The report's pages: a page per benchmark and the index, from Jinja2 templates.

The templates (``templates/``: ``base.html``, ``index.html``, ``benchmark.html``) share
one stylesheet (``report.css``, screen and print) and one table macro (``macros.html``,
through ``validation.report.tables``). A benchmark's page reads what
``validation.scoring.compare`` wrote (``metrics.json``); the index reads summary.json
(``validation.scoring.baseline``) alone, its verdict, findings, flags and cost table
``validation.scoring.verdict``'s. The figures are drawn beforehand
(``validation.report.figures``; a benchmark's own by its module in
``validation.benchmarks``) and come in as paths.
"""
from __future__ import annotations

import html
import json
from pathlib import Path

from validation import metrics as M
from validation import vocabulary
from validation.report import tables
from validation.report.tables import html_table
from validation.report.text import check_label, finite, fmt
from validation.scoring import baseline as B
from validation.scoring import verdict as V
from validation.vocabulary import SOLVER_NAME


CSS = tables.stylesheet()


def render(template: str, **context) -> str:
    return tables.env().get_template(template).render(css=CSS, **context)


def _wrap(name: str) -> str:
    """A name for a table cell: escaped, with a line break allowed after each underscore."""
    return html.escape(str(name)).replace("_", "_<wbr>")


def flat_record(obj, prefix="") -> str:
    """A machine record (resolved scene, OpenFOAM run record) one setting a line, "a.b.c: value", lists
    of plain values and small objects kept on their line: complete, and a third of the lines of indented JSON."""
    lines = []

    def walk(o, key):
        if isinstance(o, dict) and o and (len(json.dumps(o)) > 90 or any(isinstance(v, (dict, list)) for v in o.values())):
            for k, v in o.items():
                walk(v, f"{key}.{k}" if key else str(k))
        elif isinstance(o, list) and o and any(isinstance(v, dict) for v in o):
            for i, v in enumerate(o):
                walk(v, f"{key}[{i}]")
        else:
            lines.append(f"{key}: {json.dumps(o)}")

    walk(obj, prefix)
    return "\n".join(lines)


FLAG_TAG = {"regression": "regression", "fail": "fail", "failed": "run failed", "noise": "within noise", "window": "short window",
            "grows": "grows", "reference": "reference", "timing": "timing"}


def _tagged(flags, link=False):
    """The flags with their tags; on the index (``link``) the timing notes of every benchmark in one line."""
    out = [dict(f, tag=FLAG_TAG[f["kind"]]) for f in flags if not (link and f["kind"] == "timing")]
    timing = [f for f in flags if f["kind"] == "timing"]
    if link and timing:
        out.append({"kind": "timing", "tag": FLAG_TAG["timing"], "benchmark": None,
                    "text": "solver times estimated from their siblings' cost per particle step (marked * in the "
                            "cost table), their own 10 or more times it (Numba compiling inside the timed loop): " + ", ".join(
                                f"{f['benchmark']} {SOLVER_NAME[f['solver']]} {f['res']} ({f['ratio']:.0f}x)" for f in timing)})
    return out


def _cell_pass(p, change=None, state=None) -> dict:
    """The pass cell; with the baseline's row, a regression or a fix is marked; ``state`` "noise"
    (validation.metrics.state): within its own noise of the threshold, neither pass nor FAIL."""
    status = (change or {}).get("status")
    if state == "noise" and p is not None:
        return {"html": "within noise", "class": "noise",
                "title": f"within {M.NOISE_BAND:g} standard deviations of its own noise of the threshold: "
                         "round-off decides pass or fail"}
    text, cls = ("not scored", "none") if p is None else (("pass", "pass") if p else ("FAIL", "fail"))
    if status == "regression":
        was = {True: "pass", False: "FAIL", None: "–"}[change["baseline_pass"]]
        return {"html": f"{text} (was {was})", "class": "regression"}
    if status == "fixed":
        return {"html": f"{text} (was FAIL)", "class": "fixed"}
    return {"html": text, "class": cls}


def _noise_note(noise) -> str:
    """' ± band' (metrics.NOISE_BAND standard deviations of the value's own noise), where it has one."""
    if not finite(noise):
        return ""
    return (f' <span class="small" title="{M.NOISE_BAND:g} standard deviations of its own noise">'
            f'± {fmt(M.NOISE_BAND * noise)}</span>')


def _baseline_note(change) -> str:
    if not change or change["status"] == "unchanged":
        return ""
    if change["status"] == "new":
        return '<span class="base">new (not scored in the baseline)</span>'
    rel = change.get("relative_change")
    tail = f", {100 * rel:+.1f} %" if finite(rel) else ""
    return f'<span class="base changed">was {fmt(change.get("baseline"))}{tail}</span>'


def _reference_cell(m) -> str:
    text = html.escape(m["reference"])
    peers = [p for p in m.get("peers", []) if finite(p.get("value"))]
    spread = [s for s in m.get("spread", []) if finite(s.get("value"))]
    if peers:
        text += "<br><span class='small'>published: " + ", ".join(
            f"{html.escape(p['label'].split(' (')[0])} {fmt(p['value'])}" for p in peers) + "</span>"
    if spread:
        text += f"<br><span class='small'>reference spread up to {fmt(max(s['value'] for s in spread), 2)}</span>"
    return text


SUMMARY_HEAD = ["benchmark", "check (against; norm)", "SPH", "SPH verdict", "OpenFOAM", "OpenFOAM verdict",
                "reference", "threshold", "cost of the finest run (solver time, particles / cells)"]


def summary_rows(record, link=False, changes=None) -> list[list]:
    """Rows of the summary table (cells for the table macro); ``changes``: baseline diff rows by key."""
    changes = changes or {}
    runs = {(r["solver"], r["res"]): r for r in record.get("runs", [])}
    rows = []
    for m in record["summary"]:
        b = record["benchmark"]
        bname = f'<a href="{b}.html">{b}</a>' if link else b
        cost = []
        for s in ("sph", "foam"):
            fin = (record.get("discretisation") or {}).get(s, {}).get("finest")
            r = runs.get((s, fin)) if fin else None
            t = (r or {}).get("solver_time_s", m.get(f"{s}_cost_s"))
            if m.get(f"{s}_cost_s") is not None:
                cost.append(f"{SOLVER_NAME[s]} {fmt(t)} s ({fmt(m.get(f'{s}_size'))})")
        against_foam = vocabulary.against(m["kind"]) == "twin"
        cells = []
        for s in ("sph", "foam"):
            change = changes.get(B.key(b, m["name"], s))
            if s == "foam" and against_foam and m["foam"] is None:
                value = "(the reference)"
            else:
                value = fmt(m[s]) + _noise_note(m.get(f"{s}_noise")) + (_baseline_note(change) if changes else "")
            cells += [{"html": value}, _cell_pass(m[f"{s}_pass"], change, m.get(f"{s}_state"))]
        sense = "≤" if m["sense"] == "max" else "≥"
        thr = f"{sense} {fmt(m['threshold'])}" if m.get("threshold") is not None else "not scored"
        rows.append([{"html": bname, "class": "id"},
                     {"html": html.escape(check_label(m)), "title": m["source"]},
                     *cells, {"html": _reference_cell(m)}, thr, {"html": "<br>".join(cost) or "–", "class": "small"}])
    return rows


def _versions_rows(v: dict) -> list[list]:
    return [[k, str(x)] for k, x in v.items()]


def lead_sentences(record: dict) -> str:
    """What the page's numbers mean: the model error, then the discretisation error (plain text)."""
    me = record.get("model_error") or {}
    name = me.get("name", record.get("trade_metric"))
    row = next((m for m in record["summary"] if m["name"] == name), None)
    parts = []
    if row is not None:
        vals = ", ".join(f"{SOLVER_NAME[s]} {fmt(row[s])}" for s in ("sph", "foam") if finite(row.get(s)))
        peers = [p for p in me.get("peers", []) if finite(p.get("value"))]
        spread = [s for s in me.get("spread", []) if finite(s.get("value"))]
        first = (f"Model error: on {check_label(row)} against {row['reference']} the finest runs score {vals or 'nothing yet'} "
                 f"(threshold {'≤' if row['sense'] == 'max' else '≥'} {fmt(row['threshold'])})")
        if peers:
            first += "; the published " + ", ".join(f"{p['label']} scores {fmt(p['value'])}" for p in peers)
        if spread:
            first += (f"; the reference itself is known only to within {fmt(max(s['value'] for s in spread), 2)} "
                      f"on this check ({', '.join(s['label'] for s in spread)})")
        parts.append(first + ".")
    disc = record.get("discretisation") or {}
    bits = []
    for s in ("sph", "foam"):
        d = disc.get(s) or {}
        if not d.get("runs"):
            continue
        if finite(d.get("order")):
            bits.append(f"{SOLVER_NAME[s]} {fmt(d['error_finest'])} at its finest run, observed order {fmt(d['order'], 2)}")
        elif len(d["runs"]) > 1:
            bits.append(f"{SOLVER_NAME[s]} {fmt(d['runs'][-2]['difference_to_finest'])} between "
                        f"{d['runs'][-2]['res']} and {d['finest']} (no order)")
        else:
            bits.append(f"{SOLVER_NAME[s]}: one resolution, no estimate")
    if bits:
        q = next((d["quantity"] for d in disc.values() if d.get("quantity")), "")
        parts.append(f"Discretisation error (distance to the converged solution of the same solver, {q}): "
                     + "; ".join(bits) + "; where it is far below the model error, resolution is not what is missing.")
    return " ".join(parts)


DISC_HEAD = ["solver", "resolution", "dx (m)", "particles / cells", "solver time (s)", "job wall time (s)",
             "distance to the finest run", "discretisation error (Richardson)"]


def discretisation_rows(record: dict, estimated: dict | None = None) -> tuple[list, list]:
    """The discretisation table; ``estimated``: {(solver, res): time} of runs whose solver time the trade
    estimates (validation.scoring.verdict: Numba compiling inside the timed loop), shown beside the record's."""
    disc = record.get("discretisation") or {}
    estimated = estimated or {}
    rows = []
    for s in ("sph", "foam"):
        d = disc.get(s) or {}
        for r in d.get("runs", []):
            t = fmt(r.get("solver_time_s"))
            if (s, r["res"]) in estimated:
                t += f" (estimated {fmt(estimated[(s, r['res'])], 2)}*)"
            rows.append([SOLVER_NAME[s], r["res"], fmt(r["dx"]), fmt(r["size"]), t, fmt(r["wall_time_s"]),
                         fmt(r["difference_to_finest"]), fmt(r["error"])])
    notes = [f"{SOLVER_NAME[s]}: {d.get('quantity')} ({d.get('norm', '')}); reference: {d.get('reference') or 'none (one run: nothing to compare it with)'}; "
             f"observed order {fmt(d.get('order'), 2)}" + (f" ({d['note']})" if d.get("note") else "")
             for s, d in disc.items() if d.get("runs")]
    return rows, notes


def peers_sections(record: dict) -> list[dict]:
    """Every method on a check with published peers: the runs, the peers and the reference's spread."""
    out = []
    for m in record["summary"]:
        if not m.get("peers"):
            continue
        rows = [[p["label"], f"published numerical ({p.get('source', '')})", fmt(p.get("value"))] for p in m["peers"]]
        for r in record["runs"]:
            rows.append([f"{SOLVER_NAME[r['solver']]} {r['res']}",
                         f"this project, {fmt(r['size'])} {'particles' if r['solver'] == 'sph' else 'cells'}",
                         fmt(r["metrics"].get(m["name"]))])
        rows += [[s["label"], f"the reference's spread ({s.get('source', '')})", fmt(s.get("value"))]
                 for s in m.get("spread", [])]
        out.append({"title": check_label(m), "rows": rows,
                    "note": f"Against {m['reference']}; threshold {'≤' if m['sense'] == 'max' else '≥'} "
                            f"{fmt(m['threshold'])}: {m['source']}"})
    return out


TRADE_HEAD = ["benchmark", "solver", "error", "slope (log error / log time)", "to the threshold", "10 %", "5 %", "2 %"]


def _reach_cell(reach, estimated=()) -> dict:
    if reach is None:
        return {"html": "–", "class": "unreached"}
    how, t = reach["how"], reach["time"]
    if how == "measured":
        star = "*" if reach["res"] in estimated else ""
        return {"html": f"<span class='measured'>{fmt(t, 2)} s</span> ({reach['res']}{star})"}
    if how == "extrapolated":
        return {"html": f"<span class='extrapolated'>~{fmt(t, 2)} s, extrapolated</span>"}
    return {"html": "not reached", "class": "unreached"}


def trade_rows(trade: list[dict], link=False) -> list[list]:
    """The "cost to reach" table's rows from validation.scoring.verdict.trade."""
    rows = []
    for t in trade:
        b = f'<a href="{t["benchmark"]}.html">{t["benchmark"]}</a>' if link else t["benchmark"]
        for what in ("model", "discretisation"):
            if what == "model" and t["reference_is_this_solver"]:
                continue
            pts = t[what]
            if not pts:
                continue
            slope = t["model_slope"] if what == "model" else t["discretisation_slope"]
            name = (f"model error: {t['label'].removesuffix(' (–)')}" if what == "model" else
                    f"discretisation error ({t['discretisation_kind']}"
                    + (f", order {fmt(t['order'], 2)})" if finite(t.get("order")) else ")"))
            cells = [{"html": b, "class": "id"}, SOLVER_NAME[t["solver"]], name,
                     fmt(slope, 2) if finite(slope) else "– (not asymptotic)" if what == "discretisation" else "–"]
            thr = t["reach"].get("threshold")
            est = t.get("estimated", ())
            cells.append(_reach_cell(thr[what], est) if thr else {"html": "–", "class": "unreached"})
            for target in (0.10, 0.05, 0.02):
                r = t["reach"].get(V.percent(target)) or (thr if thr and abs(thr["target"] - target) < 1e-12 else None)
                cells.append(_reach_cell(r[what], est) if r else {"html": "–", "class": "unreached"})
            rows.append(cells)
    return rows


# figure stem -> (title, what to look for); {b} the benchmark's title
FIGURES = {
    "trade": ("Error against the solver's own wall time",
              "Left: the model error of each run against the benchmark's reference, the threshold dashed and the "
              "region that passes shaded; right: the discretisation error (distance to the solver's own converged "
              "solution), with the fitted slope. Look for where each solver's line crosses the threshold, and for "
              "a model error that stays flat while the discretisation error falls: then resolution is not what "
              "is missing."),
    "model_error": ("Model error against resolution",
                    "The trade metric of every run against particles / cells, the reference's own spread grey, "
                    "published methods dash-dotted, the threshold dashed. A run inside the grey band agrees with the "
                    "reference as well as the reference agrees with itself."),
    "profiles": ("Time-mean profiles",
                 "Every run (lighter: coarser) against the analytic or empirical profile (black, dotted). Look for "
                 "where the runs leave the reference: near the bed, or in the outer layer."),
    "front": ("Surge front",
              "Z = x_front / L against T = t sqrt(2g/L): the experiment (squares) with the envelope of the experimental "
              "fronts (grey), the published methods, SPH and OpenFOAM with their scores. The metric stops at the "
              "dotted line, before a front that runs ahead reaches the far wall."),
    "open_channel": ("Depth and mass ledger",
                     "Left: the time-mean depth along the channel (the OpenFOAM twin has a rigid lid at H); right: the "
                     "mean mass flux in and out since the window's start against rho0 q. Look for departures beyond "
                     "the 1 % band."),
    "snapshots": ("Snapshots", "{vof}"),
    "history": ("Time histories",
                "Bulk velocity, first-row speed against the log law, the wall model's u* and the RMS of row 5 against "
                "time, every SPH run and variant. Look at whether the statistics window starts after the spin-up "
                "has died down."),
    "particle_window": ("Statistics straight from the particles",
                        "u+ against y+ and the RMS intensities over the window (solid) and its two halves (dashed, "
                        "dotted), the twin over its averaging window in orange. Halves that differ mean the window "
                        "is too short for converged statistics."),
    "history_long": ("Time histories over the long window",
                     "As the time histories above, for the runs over the long window (issue 21: 10 H/u* of "
                     "statistics after 5 of spin-up): the paper's scheme beside the best combination measured. "
                     "Look for a bulk velocity that still drifts, and a first row that walks off the log law."),
    "particle_window_long": ("Statistics over the long window",
                             "u+ and the RMS intensities of the long window's runs over that window (solid) and "
                             "its two halves (dashed, dotted), the twin's over the same window in orange, against "
                             "the log law and Nezu & Nakagawa (black). Here the halves are long enough to say "
                             "whether a run has converged."),
    "stress_budget": ("Who carries the shear",
                      "For each SPH run, the streamwise momentum flux across the planes between the first rows "
                      "over the window: the pressure pairs' part (grey: the particle arrangement's), the viscous "
                      "pairs' (green) and the resolved Reynolds stress -rho u'v' (blue, its share of the three "
                      "beside each bar); the black tick is the equilibrium rho u*^2 (1 - y/H). In a resolved LES "
                      "the blue bars would reach the ticks."),
    "spectrum": ("Eddies or particle noise",
                 "The Fourier modes along x of u' (left) and -u'v' (right) at y/H 0.5, each mode's share of the "
                 "total over the window, against k H; the dashed lines are the share a mode of uncorrelated "
                 "samples holds (particle noise is flat there). Eddies put most of both into the waves longer "
                 "than H, left of the grey line, as the OpenFOAM twin does (its row of cells at mid-depth, in "
                 "OpenFOAM's colours, where the profile's twin wrote it)."),
    "flux_balance": ("Flux balance",
                     "Water in and out over 5-pass windows (SPH ledgers) and their imbalance; the 1 % line is the "
                     "steadiness criterion. The shaded span is where every window balances."),
    "surface": ("Time-mean surface and boundary layer",
                "The water fraction 0.5 surface along the bed normals and the boundary layer's edge, SPH and the twin."),
    "edge_profiles": ("Velocity at the step edges",
                      "Velocity along the pseudo-bottom, normal to it, at every step edge: SPH against the twin."),
    "air_fraction": ("Time-mean air fraction in the cavities",
                     "The cavity eddies' centres (crosses) and strengths, each run."),
}


def figure_entries(figures, figure_dir_name, start=1, vof=False) -> list[dict]:
    out = []
    for i, f in enumerate(figures):
        f = Path(f)
        title, caption = FIGURES.get(f.stem, (f.stem.replace("_", " ").capitalize(), ""))
        caption = caption.format(vof=(
            "The finest SPH run's particles coloured by speed (its air, where it has any, grey) over the finest "
            "OpenFOAM run's VOF alpha = 0.5 "
            "interface (orange) at the same times. Look for where the free surfaces part." if vof else
            "The finest SPH run's particles coloured by speed at the snapshot times (a single-phase case: OpenFOAM "
            "has no interface to draw). Look for how evenly the particles fill the domain and where the flow is fastest."))
        out.append({"number": start + i, "src": f"{figure_dir_name}/{f.name}", "title": title, "caption": caption})
    return out


def _record_summary(record: dict, baseline: dict | None = None):
    """The summary of one benchmark (validation.scoring.baseline.build) and its diff against the baseline,
    the same reading the index makes of summary.json."""
    s = B.build([record], "page", record.get("versions", {}))
    rows = None
    if baseline is not None:
        mine = {k: v for k, v in baseline.get("metrics", {}).items() if v.get("benchmark") == record["benchmark"]}
        rows = B.diff(s, dict(baseline, metrics=mine))
    return s, rows


def benchmark_page(record: dict, bench: dict, figures: list[Path], out_path, figure_dir_name,
                   extra_html: str = "", baseline: dict | None = None, extra_figures=()) -> None:
    """One benchmark's page; ``extra_html`` (a benchmark's own tables) goes after the figures, and
    ``extra_figures`` (that section's figures) after it, numbered on; ``baseline``: the profile's stored
    baseline, for the lead box's regressions."""
    summary, diff_rows = _record_summary(record, baseline)
    b = record["benchmark"]
    flags = _tagged(V.flags(summary, diff_rows, b))
    cells = (V.matrix(summary) or [{"cells": {}}])[0]["cells"]
    verdicts = []
    for s in ("sph", "foam"):
        c = cells.get(s)
        if not c:
            continue
        if c["status"] == "none":
            verdicts.append({"status": "none", "text": f"{SOLVER_NAME[s]}: not scored"})
        else:
            within = f", {c['noise']} within noise of the threshold" if c.get("noise") else ""
            verdicts.append({"status": c["status"],
                             "text": f"{SOLVER_NAME[s]}: {'FAIL' if c['status'] == 'fail' else 'pass'} "
                                     f"({c['passed']} of {c['scored']} checks pass{within})"})
    names = [m["name"] for m in bench["metrics"]]
    labels = {m["name"]: check_label(m) for m in record["summary"]}
    runs_rows = [[SOLVER_NAME[r["solver"]], r["res"], fmt(r["dx"]), fmt(r["size"]), fmt(r.get("solver_time_s")),
                  fmt(r["wall_time_s"]), fmt(r["max_rss_mb"]), str(r["status"])]
                 + [fmt(r["metrics"].get(n)) for n in names] for r in record["runs"]]
    runs_head = ["solver", "resolution", "dx (m)", "particles / cells", "solver time (s)", "job wall time (s)",
                 "max RSS (MB)", "status"] + [labels.get(n, n.replace("_", " ")).split(", ")[0] for n in names]
    trade = V.trade(summary)
    estimated = {(t["solver"], res): time for t in trade for time, _, res in t["model"] + t["discretisation"]
                 if res in t.get("estimated", ())}
    disc_rows, disc_notes = discretisation_rows(record, estimated)
    vof = "alpha_water" in json.dumps(record.get("foam_info") or {}) or any(
        m["kind"] in ("front_vs_experiment", "front_vs_foam", "surface_distance_vs_foam") or m["kind"].startswith("spillway")
        for m in bench["metrics"])
    text = render(
        "benchmark.html", title=record["title"], benchmark=b, verdicts=verdicts, flags=flags,
        lead=lead_sentences(record), description=record.get("description", ""),
        notes=(record.get("available") or {}).get("notes", []),
        summary_head=SUMMARY_HEAD, summary_rows=summary_rows(record), peers=peers_sections(record),
        trade_head=TRADE_HEAD, trade_rows=trade_rows(trade),
        disc_head=DISC_HEAD, disc_rows=disc_rows, disc_notes=disc_notes,
        figures=figure_entries(figures, figure_dir_name, vof=vof), extra_html=extra_html,
        extra_figures=figure_entries(extra_figures, figure_dir_name, start=len(figures) + 1, vof=vof),
        runs_head=runs_head, runs_rows=runs_rows,
        sources=[{"label": labels.get(m["name"], m["name"]), "name": m["name"], "source": m["source"]}
                 for m in bench["metrics"]],
        scene_name=bench["sph"]["scene"], foam_case=record.get("foam_case"),
        scene_res=record.get("scene_res"), foam_res=record.get("foam_res"),
        scene_json=flat_record(record.get("scene")), foam_json=flat_record(record.get("foam_info")),
        versions=_versions_rows(record.get("versions", {})))
    Path(out_path).write_text(text)


def _percent(rel) -> str:
    return f"{100 * rel:+.2f} %" if finite(rel) else ""


def baseline_section(profile: str, summary: dict | None, baseline: dict | None, rows: list[dict]) -> str:
    """What changed against validation/baselines/<profile>.json, and how to refresh it."""
    refresh = f"python -m validation.scoring.baseline refresh {profile}"
    if summary is None:
        return ""
    if baseline is None:
        return (f"<p class='note'>No baseline for profile <b>{html.escape(profile)}</b> "
                f"(<code>validation/baselines/{html.escape(profile)}.json</code>): the change of each check is not shown. "
                f"Create it from this run with <code>{refresh}</code> (or <code>make baseline PROFILE={html.escape(profile)}</code>) "
                "and commit it.</p>")
    counts = {s: sum(r["status"] == s for r in rows)
              for s in ("regression", "noise", "fixed", "changed", "unchanged", "new", "gone")}
    listed = [r for r in rows if r["status"] in ("regression", "noise", "fixed", "changed", "new", "gone")]
    metrics = summary.get("metrics", {})
    body = [{"class": r["status"], "cells": [
        "within noise" if r["status"] == "noise" else r["status"], {"html": _wrap(r["benchmark"])},
        check_label(metrics.get(r["key"]) or {"metric": r["metric"], "kind": "", "name": r["metric"]}),
        SOLVER_NAME.get(r["solver"], r["solver"]), fmt(r["baseline"]),
        {"html": fmt(r["value"]) + _noise_note(r.get("noise"))}, _percent(r["relative_change"]),
        "" if r["threshold"] is None else ("≤ " if r["sense"] == "max" else "≥ ") + fmt(r["threshold"])]}
        for r in listed]
    table = (html_table(["status", "benchmark", "check", "solver", "baseline", "this run", "change", "threshold"], body)
             if listed else "<p>Every check as in the baseline.</p>")
    n = counts["regression"]
    verdict = (f"<p class='regression'>{V.n_checks(n)} passed in the baseline and {'does' if n == 1 else 'do'} "
               "not pass now: "
               "CI's smoke run fails on this.</p>" if counts["regression"] else "")
    return (f"<h2>Change against the baseline</h2><p>Baseline <code>validation/baselines/{html.escape(profile)}.json</code>: "
            f"commit {html.escape(str(baseline.get('git_commit')))}, {html.escape(str(baseline.get('created')))}; this run: commit "
            f"{html.escape(str(summary.get('git_commit')))} (<code>results/{html.escape(profile)}/summary.json</code>). "
            + ", ".join(f"{v} {k}" for k, v in counts.items())
            + f". Refresh it from this run with <code>{refresh}</code> and commit it with the change that moved the numbers.</p>"
            + verdict + table)


def _matrix_cell(row, s) -> dict:
    c = row["cells"][s]
    page = html.escape(row["page"])
    if c["status"] == "none":
        return {"html": f'<a href="{page}"><span class="cell-main">not scored</span></a>', "class": "none"}
    main = {"pass": "pass", "fail": "FAIL", "noise": "pass"}[c["status"]]
    within = f' · {c["noise"]} within noise' if c.get("noise") else ""
    if c.get("runs_failed"):     # its checks rest on the other runs: said in the cell, not only in the flags
        n = len(c["runs_failed"])
        within += f' · {n} run{"s" if n > 1 else ""} failed ({", ".join(c["runs_failed"])})'
    groups = " · ".join(f"{vocabulary.AGAINST_LABEL[g].split(' (')[0]} {v['passed']}/{v['scored']}"
                        for g, v in c["groups"].items())
    return {"html": f'<a href="{page}"><span class="cell-main">{main} {c["passed"]}/{c["scored"]}{within}</span>'
                    f'<span class="cell-groups">{html.escape(groups)}</span></a>',
            "class": c["status"], "title": "; ".join(c["failing"] + [f"{x}: within noise" for x in c.get("within_noise", [])])}


def count_line(summary: dict, diff_rows) -> str:
    c = V.counts(summary)
    per = c["per_solver"]
    noise = c.get("noise", 0)
    line = (f"{c['pass'] + c['fail'] + noise} checks scored: {c['pass']} pass, {c['fail']} fail"
            + (f", {noise} within their own noise of the threshold (round-off decides)" if noise else "")
            + "".join(f"; {SOLVER_NAME[s]} {per[s]['pass']} of {per[s]['pass'] + per[s]['fail'] + per[s].get('noise', 0)}"
                      for s in ("sph", "foam") if s in per)
            + f". {c['none']} not scored.")
    if diff_rows is not None:
        n = sum(r["status"] == "regression" for r in diff_rows)
        line += f" {n} regression{'s' if n != 1 else ''} against the baseline."
    return line


def index_page(records: list[dict], skipped: dict, disabled: list[str], profile: str, vers: dict, out_path,
               studies=(), summary: dict | None = None, baseline: dict | None = None, overview: str | None = None,
               trade_figure: str | None = None) -> None:
    """The index: the verdict (matrix, count, findings, flags), the headline figure, the cost for a
    given error, every check, the change against the baseline. Everything in its first part reads
    ``summary`` (summary.json) alone; without one it is built from ``records``.
    ``overview``: the headline figure (model error against each benchmark's reference), ``trade_figure``
    the errors against solver time, both relative to the index."""
    if summary is None:
        summary = B.build(records, profile, vers)
    rows_diff = B.diff(summary, baseline) if baseline is not None else None
    changes = {r["key"]: r for r in rows_diff or []}
    matrix = V.matrix(summary)
    matrix_rows = [[{"html": f'<a href="{html.escape(r["page"])}">{html.escape(r["title"])}</a>'},
                    _matrix_cell(r, "sph"), _matrix_cell(r, "foam")] for r in matrix]
    total = sum((x.get("solver_time_s") or 0.0) for b in summary.get("benchmarks", {}).values() for x in b.get("runs", []))
    n_fig = 1
    headline = None
    if overview:
        headline = {"number": n_fig, "src": overview, "title": "Model error against each benchmark's reference",
                    "caption": "Each check's score at the finest run of each solver, divided by its threshold: left of "
                               "1 (shaded) passes. SPH blue circles, OpenFOAM orange squares; the grey bar is the "
                               "reference's own uncertainty on that check, where it is known. Look for the checks "
                               "right of the line, and for a score inside the grey bar (the reference cannot tell)."}
        n_fig += 1
    trade_fig = None
    if trade_figure:
        trade_fig = {"number": n_fig, "src": trade_figure, "title": "Error against solver time, every benchmark",
                     "caption": "The trade metric of every run (solid) and its discretisation error (dashed) against the "
                                "solver's own wall time, SPH blue, OpenFOAM orange, the threshold black. Read across at "
                                "a given error for what each solver costs to get there."}
    text = render(
        "index.html", title="SPH-LES validation report", profile=profile,
        commit=summary.get("git_commit", vers.get("git_commit", "unknown")), n_benchmarks=len(matrix),
        total_time=f"{total:.0f} s", count_line=count_line(summary, rows_diff),
        matrix_head=["benchmark", "SPH", "OpenFOAM"], matrix_rows=matrix_rows, noise_band=f"{M.NOISE_BAND:g}",
        findings=V.findings(summary, rows_diff), flags=_tagged(V.flags(summary, rows_diff), link=True),
        headline=headline, trade_head=TRADE_HEAD, trade_rows=trade_rows(V.trade(summary), link=True),
        trade_figure=trade_fig, has_baseline=bool(changes),
        summary_head=SUMMARY_HEAD, summary_rows=[row for r in records for row in summary_rows(r, link=True, changes=changes)],
        baseline_html=baseline_section(profile, summary, baseline, rows_diff or []),
        studies=list(studies), partial=[(r["benchmark"], "; ".join(r["available"]["notes"])) for r in records
                                        if (r.get("available") or {}).get("notes")],
        skipped=[(b, "; ".join(n)) for b, n in skipped.items()], disabled=list(disabled),
        versions=_versions_rows(vers))
    Path(out_path).write_text(text)
