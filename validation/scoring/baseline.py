"""The run's summary and its stored baseline: a report that tracks change.

Every ``snakemake validate`` writes ``results/<profile>/summary.json`` (rule
``summary``): every metric of every benchmark and solver (finest run) with its
threshold, sense, pass, cost and reference, the discretisation error and
observed order of each solver, the published peers, the git commit and the
versions.  ``validation/baselines/<profile>.json`` is the last summary
committed; the report's index shows each metric's change against it, and CI's
smoke run (``scripts/ci_smoke.sh``) fails when a metric crosses its threshold
the wrong way: it passed in the baseline and does not now (fails, or can no
longer be computed).

    python -m validation.scoring.baseline check smoke     # the change; exit 1 on a regression
    python -m validation.scoring.baseline diff smoke      # the same, never fails
    python -m validation.scoring.baseline refresh smoke   # results/smoke/summary.json -> validation/baselines/smoke.json

(``make baseline PROFILE=smoke`` runs the refresh); commit the refreshed file
with the change that moved the numbers, saying why.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import shutil
import sys
from pathlib import Path

from validation import metrics as M
from validation import vocabulary

ROOT = Path(__file__).resolve().parents[2]
BASELINES = ROOT / "validation" / "baselines"
SOLVERS = ("sph", "foam")
# a relative change below this is shown as unchanged (runs on another machine differ in round-off)
TOLERANCE = 1e-3


def summary_path(profile: str) -> Path:
    return ROOT / "results" / profile / "summary.json"


def baseline_path(profile: str) -> Path:
    return BASELINES / f"{profile}.json"


def _finite(v):
    return v if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else None


def key(benchmark: str, metric: str, solver: str) -> str:
    return f"{benchmark}/{metric}/{solver}"


def build(records: list[dict], profile: str, versions: dict, skipped=(), disabled=()) -> dict:
    """The summary of one profile's run from the compare records (``metrics.json``)."""
    metrics, peers, benchmarks = {}, {}, {}
    for rec in records:
        b = rec["benchmark"]
        disc = rec.get("discretisation") or {}
        for m in rec["summary"]:
            spread = [v for v in (_finite(x.get("value")) for x in m.get("spread", [])) if v is not None]
            for s in SOLVERS:
                # the metric on every finished run of this solver, coarsest first (does it fall under refinement?)
                mine = sorted((r for r in rec.get("runs", []) if r["solver"] == s and r.get("ok", True)),
                              key=lambda r: -(r.get("dx") or 0.0))
                trend = [{"res": r["res"], "size": _finite(r.get("size")),
                          "value": _finite((r.get("metrics") or {}).get(m["name"]))} for r in mine]
                metrics[key(b, m["name"], s)] = {
                    "benchmark": b, "metric": m["name"], "solver": s, "kind": m["kind"],
                    "label": m.get("label") or vocabulary.metric_label(m["kind"], None, m["name"]),
                    "against": m.get("against") or vocabulary.against(m["kind"]),
                    "value": _finite(m.get(s)), "threshold": m.get("threshold"), "sense": m.get("sense", "max"),
                    "pass": m.get(f"{s}_pass"), "reference": m.get("reference"),
                    # one standard deviation of the value over round-off (validation.metrics.state), or None
                    "noise": _finite(m.get(f"{s}_noise")),
                    "cost_s": _finite(m.get(f"{s}_cost_s")), "size": _finite(m.get(f"{s}_size")),
                    "trend": trend, "reference_uncertainty": _reference_uncertainty(m, s, spread, disc),
                }
            scored = [{"label": p["label"], "value": _finite(p.get("value"))} for p in m.get("peers", [])]
            if scored:
                peers[f"{b}/{m['name']}"] = scored
        for s, d in (rec.get("discretisation") or {}).items():
            if not d.get("runs"):
                continue
            rows = d["runs"]
            richardson = _finite(d.get("order")) is not None
            value = _finite(d.get("error_finest")) if richardson else (
                _finite(rows[-2]["difference_to_finest"]) if len(rows) > 1 else None)
            what = (f"discretisation error of the finest run ({d['finest']}), {d['reference']}" if richardson else
                    f"difference of {rows[-2]['res']} to the finest run {d['finest']}" if len(rows) > 1 else "one run only")
            common = {"benchmark": b, "solver": s, "threshold": None, "sense": "max", "pass": None,
                      "cost_s": _finite(rows[-1].get("wall_time_s")), "size": _finite(rows[-1].get("size"))}
            metrics[key(b, "discretisation_error", s)] = {
                **common, "metric": "discretisation_error", "kind": "discretisation",
                "value": value, "reference": f"{d['quantity']} ({d.get('norm', '')}): {what}"}
            metrics[key(b, "observed_order", s)] = {
                **common, "metric": "observed_order", "kind": "discretisation", "value": _finite(d.get("order")),
                "reference": d.get("note") or f"{d['quantity']}, {d['reference']}"}
        benchmarks[b] = {
            "title": rec.get("title", b), "page": f"{b}.html", "trade_metric": rec.get("trade_metric"),
            "notes": (rec.get("available") or {}).get("notes", []),
            "windows": rec.get("windows") or {},
            "runs": [{"solver": r["solver"], "res": r["res"], "dx": r["dx"], "size": _finite(r["size"]),
                      "wall_time_s": _finite(r["wall_time_s"]),
                      "solver_time_s": _finite(r.get("solver_time_s", r["wall_time_s"])), "status": r["status"],
                      "steps": _finite(r.get("steps")),
                      "ok": r.get("ok", r["status"] == "finished"),
                      **({"t_reached": _finite(r.get("t_reached")), "message": r.get("message")}
                         if not r.get("ok", r["status"] == "finished") else {}),
                      "metrics": {k: _finite(v) for k, v in (r.get("metrics") or {}).items() if not k.startswith("_")}}
                     for r in rec["runs"]],
            "discretisation": {
                s: {"quantity": d.get("quantity"), "norm": d.get("norm"), "order": _finite(d.get("order")),
                    "finest": d.get("finest"),
                    "runs": [{"res": x["res"], "size": _finite(x.get("size")),
                              "solver_time_s": _finite(x.get("solver_time_s", x.get("wall_time_s"))),
                              "error": _finite(x.get("error")),
                              "difference_to_finest": _finite(x.get("difference_to_finest"))} for x in d["runs"]]}
                for s, d in disc.items() if d.get("runs")},
        }
    return {
        "profile": profile,
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "git_commit": versions.get("git_commit", "unknown"),
        "versions": versions,
        "metrics": metrics, "peers": peers, "benchmarks": benchmarks,
        "skipped": list(skipped), "disabled": list(disabled),
    }


def _reference_uncertainty(m: dict, solver: str, spread: list, disc: dict) -> dict | None:
    """How well the reference itself is known on this metric: the largest of its own spread (other
    data of the reference scored on the metric) and, where the reference is the other solver's finest
    run, that run's own discretisation error on the same quantity. None where neither is known."""
    out = None
    if spread:
        out = {"value": max(spread), "what": "the reference's own spread (other data scored on this metric)"}
    if (m.get("against") or vocabulary.against(m.get("kind", ""))) == "twin" and solver == "sph":
        d = disc.get("foam") or {}
        if d.get("runs") and m.get("solution") and d.get("quantity") == m.get("solution"):
            rows = d["runs"]
            v = _finite(d.get("error_finest")) if _finite(d.get("order")) is not None else (
                _finite(rows[-2].get("difference_to_finest")) if len(rows) > 1 else None)
            if v is not None and (out is None or v > out["value"]):
                how = "Richardson error" if _finite(d.get("order")) is not None else \
                    f"distance of {rows[-2]['res']} to {d.get('finest')}"
                out = {"value": v, "what": f"the twin's own discretisation error ({how})"}
    return out


def write(summary: dict, path) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(json.dumps(summary, indent=1, sort_keys=False) + "\n")


def load(path) -> dict | None:
    p = Path(path)
    return json.loads(p.read_text()) if p.exists() else None


def diff(summary: dict, baseline: dict | None, tolerance=TOLERANCE) -> list[dict]:
    """Every metric of the summary and the baseline, side by side.

    ``status``: ``regression`` (passed in the baseline, does not pass now: fails, or
    is no longer computed), ``noise`` (within its own noise of the threshold now,
    ``validation.metrics.state``: neither a regression nor a fix, whichever side it
    lies), ``fixed`` (failed in the baseline, passes now),
    ``changed`` (relative change above ``tolerance``), ``unchanged``, ``new`` (not
    in the baseline, or scored now and only reported there: no threshold), ``gone`` (in the
    baseline, not in this summary)."""
    now = summary.get("metrics", {})
    before = (baseline or {}).get("metrics", {})
    rows = []
    for k in list(now) + [k for k in before if k not in now]:
        a, b = now.get(k), before.get(k)
        e = a or b
        row = {"key": k, "benchmark": e["benchmark"], "metric": e["metric"], "solver": e["solver"],
               "threshold": e.get("threshold"), "sense": e.get("sense", "max"),
               "value": a.get("value") if a else None, "baseline": b.get("value") if b else None,
               "pass": a.get("pass") if a else None, "baseline_pass": b.get("pass") if b else None,
               "noise": a.get("noise") if a else None, "change": None, "relative_change": None}
        if row["value"] is not None and row["baseline"] is not None:
            row["change"] = row["value"] - row["baseline"]
            scale = abs(row["baseline"])
            row["relative_change"] = row["change"] / scale if scale > 0 else (0.0 if row["change"] == 0 else math.inf)
        if a is None:
            row["status"] = "gone"
        elif b is None or (b.get("threshold") is None and a.get("threshold") is not None):
            # not in the baseline, or scored now where the baseline only reported it: new, never a
            # regression (a metric given a threshold cannot have crossed it)
            row["status"] = "new"
        elif M.state(a.get("value"), a.get("threshold"), a.get("sense", "max"), a.get("noise")) == "noise":
            row["status"] = "noise"
        elif row["baseline_pass"] is True and row["pass"] is not True:
            row["status"] = "regression"
        elif row["baseline_pass"] is False and row["pass"] is True:
            row["status"] = "fixed"
        elif (row["value"] is None) != (row["baseline"] is None) or (
                row["relative_change"] is not None and abs(row["relative_change"]) > tolerance):
            row["status"] = "changed"
        else:
            row["status"] = "unchanged"
        rows.append(row)
    return rows


def regressions(rows: list[dict]) -> list[dict]:
    return [r for r in rows if r["status"] == "regression"]


def _num(v):
    return "-" if v is None else f"{v:.4g}"


def format_rows(rows: list[dict], show=("regression", "noise", "fixed", "changed", "new", "gone")) -> str:
    lines = []
    for r in rows:
        if r["status"] not in show:
            continue
        rel = "" if r["relative_change"] is None else f" ({100 * r['relative_change']:+.2f} %)"
        thr = "" if r["threshold"] is None else f", threshold {'<=' if r['sense'] == 'max' else '>='} {r['threshold']:g}"
        band = "" if r.get("noise") is None else f" (noise {_num(r['noise'])})"
        lines.append(f"{r['status']:10s} {r['key']}: {_num(r['baseline'])} -> {_num(r['value'])}{band}{rel}{thr}")
    return "\n".join(lines)


def check(summary: dict, baseline: dict | None, out=sys.stdout) -> int:
    """Print the change; 1 if any metric crossed its threshold the wrong way, else 0."""
    if baseline is None:
        print("baseline: none for this profile; nothing to compare (create one with "
              "`python -m validation.scoring.baseline refresh PROFILE`)", file=out)
        return 0
    rows = diff(summary, baseline)
    counts = {s: sum(r["status"] == s for r in rows)
              for s in ("regression", "noise", "fixed", "changed", "unchanged", "new", "gone")}
    print(f"baseline {baseline.get('git_commit', '?')} ({baseline.get('created', '?')}) -> "
          f"this run {summary.get('git_commit', '?')}: " + ", ".join(f"{v} {k}" for k, v in counts.items()), file=out)
    text = format_rows(rows)
    if text:
        print(text, file=out)
    bad = regressions(rows)
    if bad:
        print(f"baseline: {len(bad)} metric(s) passed in the baseline and do not pass now", file=out)
        return 1
    return 0


def refresh(summary_file, baseline_file) -> Path:
    """Copy a run's summary to the baseline (the file to commit)."""
    src, dst = Path(summary_file), Path(baseline_file)
    if not src.exists():
        raise FileNotFoundError(f"{src} does not exist: run `snakemake validate` for this profile first")
    json.loads(src.read_text())  # a broken file is not a baseline
    dst.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(src, dst)
    return dst


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m validation.scoring.baseline", description=__doc__.splitlines()[0])
    p.add_argument("command", choices=("check", "diff", "refresh"))
    p.add_argument("profile", help="smoke, default, paper")
    p.add_argument("--summary", help="the run's summary (default results/PROFILE/summary.json)")
    p.add_argument("--baseline", help="the baseline (default validation/baselines/PROFILE.json)")
    a = p.parse_args(argv)
    summary_file = Path(a.summary) if a.summary else summary_path(a.profile)
    baseline_file = Path(a.baseline) if a.baseline else baseline_path(a.profile)
    if a.command == "refresh":
        dst = refresh(summary_file, baseline_file)
        print(f"baseline: {summary_file} -> {dst}; commit it with the change that moved the numbers")
        return 0
    summary = load(summary_file)
    if summary is None:
        print(f"baseline: {summary_file} does not exist: run `snakemake validate` for this profile first", file=sys.stderr)
        return 2
    code = check(summary, load(baseline_file))
    return code if a.command == "check" else 0


if __name__ == "__main__":
    raise SystemExit(main())
