"""The validation report: figures, a page per benchmark, the index and the PDF.

Reads what ``validation.scoring.compare`` wrote (``metrics.json``) and the run's
``summary.json`` (``validation.scoring.baseline``), plus the gridded data. The pages are
Jinja2 templates (``validation/templates/``) with one stylesheet and one table
macro; the index's verdict, findings, flags and cost table are read from the
summary alone (``validation.scoring.verdict``); colours and metric words come from
``validation.style``. The PDF is those pages typeset by WeasyPrint with the
stylesheet's print rules: contents, each page from a new page, the machine
records in an appendix.
"""
from __future__ import annotations

import html
import json
import re
from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from sph.output import snapshots as run_snapshots  # noqa: E402
from validation import metrics as M  # noqa: E402
from validation import surface as S  # noqa: E402

from validation.report import style  # noqa: E402
from validation import vocabulary  # noqa: E402
from validation.vocabulary import SOLVER_NAME  # noqa: E402
COLOUR = style.SOLVER_COLOUR
PEER_COLOUR = style.OTHER


# ------------------------------------------------------------------ figures

def _fmt(v, digits=3):
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "–"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, (int, float)):
        return f"{v:.{digits}g}"
    return str(v)


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)


def _tick_label(v, _pos=None) -> str:
    return f"{v:g}" if 1e-3 <= v < 1e4 else f"{v:.0e}"


def _log_axes(ax, which="xy"):
    ax.grid(True, which="both", alpha=0.3)
    # labelled minor ticks on a short log range overlap: only 2 and 5 x 10^k, and only where the
    # axis spans under two decades (else it has labelled decades enough)
    limits = {"x": (ax.xaxis, ax.get_xlim()), "y": (ax.yaxis, ax.get_ylim())}
    for axis, (lo, hi) in (limits[k] for k in which):
        if lo > 0 and hi / lo < 100:  # under one decade: every integer multiple
            subs = (2.0, 5.0) if hi / lo >= 10 else (2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0)
            axis.set_minor_locator(matplotlib.ticker.LogLocator(subs=subs))
            axis.set_minor_formatter(matplotlib.ticker.FuncFormatter(_tick_label))
        else:
            axis.set_minor_formatter(matplotlib.ticker.NullFormatter())


def _trade_axes(ax_model, ax_disc, row, show_threshold=True):
    """One solver's row of validation.scoring.verdict.trade on a model-error and a discretisation-error axis."""
    s = row["solver"]
    col = COLOUR[s]
    if ax_model is not None and row["model"] and not row["reference_is_this_solver"]:
        t, e, res = zip(*row["model"])
        slope = f", slope {_fmt(row['model_slope'], 2)}" if _finite(row.get("model_slope")) else ""
        ax_model.loglog(t, e, "o-", color=col, label=f"{SOLVER_NAME[s]}{slope}")
        for ti, ei, ri in row["model"]:
            ri = ri + ("*" if ri in row.get("estimated", ()) else "")
            ax_model.annotate(ri, (ti, ei), textcoords="offset points", xytext=(4, 4), fontsize=7, color=col)
    if ax_disc is not None and row["discretisation"]:
        t, e, res = zip(*row["discretisation"])
        what = (f"order {_fmt(row['order'], 2)}, slope {_fmt(row['discretisation_slope'], 2)}"
                if row["asymptotic"] and _finite(row.get("discretisation_slope")) else "distance to the finest run, no order")
        ax_disc.loglog(t, e, "s--", color=col, mfc="white", label=f"{SOLVER_NAME[s]}: {what}")
        for ti, ei, ri in row["discretisation"]:
            ri = ri + ("*" if ri in row.get("estimated", ()) else "")
            ax_disc.annotate(ri, (ti, ei), textcoords="offset points", xytext=(4, 4), fontsize=7, color=col)


def _threshold_band(ax, threshold):
    if not _finite(threshold) or threshold <= 0:
        return
    ax.axhline(threshold, color=style.REFERENCE_COLOUR, ls="--", lw=0.9, label=f"threshold {_fmt(threshold)}")
    lo = min(ax.get_ylim()[0], threshold / 3)
    ax.axhspan(lo, threshold, color=style.PASS_BAND, zorder=0)


def fig_trade(record: dict, path) -> Path | None:
    """The speed-accuracy trade as the index's table reads it (validation.scoring.verdict.trade): the model
    error (the trade metric against the reference) and the discretisation error (against the solver's
    own converged solution) of every run against the solver's own wall time, start-up apart."""
    from validation.scoring import baseline as B
    from validation.scoring import verdict as V

    rows = V.trade(B.build([record], "page", {}))
    if not any(r["model"] or r["discretisation"] for r in rows):
        return None
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    threshold = None
    for r in rows:
        _trade_axes(axes[0], axes[1], r)
        threshold = r["threshold"] if _finite(r.get("threshold")) else threshold
    label = (rows[0]["label"] if rows else "").removesuffix(" (–)")
    if axes[0].has_data():
        _threshold_band(axes[0], threshold)
        axes[0].set_title(f"model error: {label}", fontsize=9, wrap=True)
        axes[0].legend(fontsize=7.5)
    else:
        axes[0].text(0.5, 0.5, "no model error on the trade metric", ha="center", va="center", transform=axes[0].transAxes)
    axes[0].set_ylabel("model error (–)")
    disc = record.get("discretisation") or {}
    q = next((f"{d['quantity']}, {d.get('norm', '')}" for d in disc.values() if d.get("quantity")), "")
    axes[1].set_title(f"discretisation error: {q}", fontsize=9, wrap=True)
    axes[1].set_ylabel("discretisation error (–)")
    if axes[1].has_data():
        axes[1].legend(fontsize=7.5)
    for ax in axes:
        ax.set_xlabel("solver wall time (s), start-up apart")
        if ax.has_data():
            _log_axes(ax)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def fig_headline(summary: dict, path) -> Path | None:
    """The index's headline: every check against theory, experiment or the twin at the finest run of
    each solver, as score / threshold on one axis (left of 1 passes), with the reference's own
    uncertainty where known; read from summary.json alone."""
    from validation.scoring import verdict as V

    rows = {}
    for m in V.checks(summary):
        if m.get("against") not in ("theory", "experiment", "twin") or not _finite(m.get("threshold")):
            continue
        if m["threshold"] <= 0 or m.get("sense", "max") != "max":
            continue
        rows.setdefault((m["benchmark"], m["metric"]), {})[m["solver"]] = m
    rows = {k: v for k, v in rows.items() if any(_finite(m.get("value")) for m in v.values())}
    if not rows:
        return None
    import textwrap

    keys = list(rows)
    fig, ax = plt.subplots(figsize=(11, 0.42 * len(keys) + 1.4))
    ax.axvspan(1e-4, 1.0, color=style.PASS_BAND, zorder=0)
    ax.axvline(1.0, color=style.REFERENCE_COLOUR, lw=1.0, ls="--")
    lo, hi = 1.0, 1.0
    for i, k in enumerate(keys):
        y = len(keys) - 1 - i
        for s, mk, dy in (("sph", "o", 0.13), ("foam", "s", -0.13)):
            m = rows[k].get(s)
            if m is None or not _finite(m.get("value")) or m["value"] <= 0:
                continue
            r = m["value"] / m["threshold"]
            lo, hi = min(lo, r), max(hi, r)
            ax.plot(r, y + dy, mk, color=COLOUR[s], ms=7, label=SOLVER_NAME[s], zorder=3)
        # the reference's own uncertainty on the check (its spread; the twin's own discretisation error), once
        unc = [(m.get("reference_uncertainty") or {}).get("value") for m in rows[k].values()]
        unc = [u for u in unc if _finite(u) and u > 0]
        if unc:
            u = max(unc) / next(iter(rows[k].values()))["threshold"]
            lo, hi = min(lo, u), max(hi, u)
            # the bar runs from the axis' left edge: a score inside it is as close as the reference is to itself
            ax.plot([1e-4, u], [y, y], "-", color="0.55", lw=5, alpha=0.45, zorder=1, solid_capstyle="butt")
    ax.set_yticks(range(len(keys)))
    ax.set_yticklabels([textwrap.fill(f"{b}: {V.label(next(iter(rows[(b, n)].values())))}", 58)
                        for b, n in reversed(keys)], fontsize=7.5)
    ax.set_xscale("log")
    ax.set_xlim(max(lo / 2, 1e-3), hi * 2)
    ax.set_ylim(-0.6, len(keys) - 0.4)
    ax.set_xlabel("score / threshold at the finest run (left of 1 passes)")
    handles, labels = ax.get_legend_handles_labels()
    seen = {}
    for h, l in zip(handles, labels):
        seen.setdefault(l, h)
    seen["the reference's own uncertainty"] = plt.Line2D([], [], color="0.55", lw=5, alpha=0.45)
    ax.legend(seen.values(), seen.keys(), fontsize=7.5, loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=3, frameon=False)
    ax.grid(True, axis="x", which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def fig_index_trade(summary: dict, path) -> Path | None:
    """Every benchmark's trade metric (solid) and discretisation error (dashed) against solver time,
    one panel a benchmark, both solvers (from summary.json)."""
    from validation.scoring import verdict as V

    rows = V.trade(summary)
    names = [b for b in summary.get("benchmarks", {}) if any((r["model"] or r["discretisation"]) for r in rows
                                                            if r["benchmark"] == b)]
    if not names:
        return None
    ncol = min(3, len(names))
    nrow = -(-len(names) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(11, 3.1 * nrow + 0.4), squeeze=False)
    for ax, b in zip(axes.flat, names):
        threshold = None
        for r in (r for r in rows if r["benchmark"] == b):
            _trade_axes(ax, ax, r)
            threshold = r["threshold"] if _finite(r.get("threshold")) else threshold
        if ax.has_data():
            _threshold_band(ax, threshold)
            _log_axes(ax)
            for axis in (ax.xaxis, ax.yaxis):  # a small panel: labelled decades only, minor ticks unlabelled
                axis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        title = (summary["benchmarks"][b].get("title") or b.replace("_", " "))
        ax.set_title(title if len(title) <= 40 else title[:38].rstrip() + "…", fontsize=8.5)
        ax.set_xlabel("solver time (s)", fontsize=8)
        ax.set_ylabel("error (–)", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes.flat[len(names):]:
        ax.remove()
    handles = [plt.Line2D([], [], color=COLOUR["sph"], marker="o", label="SPH, model error"),
               plt.Line2D([], [], color=COLOUR["sph"], marker="s", mfc="white", ls="--", label="SPH, discretisation error"),
               plt.Line2D([], [], color=COLOUR["foam"], marker="o", label="OpenFOAM, model error"),
               plt.Line2D([], [], color=COLOUR["foam"], marker="s", mfc="white", ls="--",
                          label="OpenFOAM, discretisation error"),
               plt.Line2D([], [], color="k", ls="--", label="threshold")]
    fig.legend(handles=handles, loc="lower center", ncol=5, fontsize=7.5, frameon=False)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def fig_model_error(record: dict, path) -> Path | None:
    """The model error: the trade metric of every run against theory or experiment, with the
    reference's own spread as a band and the published peers on the same metric."""
    me = record.get("model_error")
    if not me:
        return None
    name = me["name"]
    fig, ax = plt.subplots(figsize=(8, 4.4))
    any_point = False
    for solver in ("sph", "foam"):
        if solver == "foam" and vocabulary.against(me["kind"]) == "twin":
            continue  # the twin's runs against its own finest run are its discretisation error (fig_trade), not a model error
        rs = [r for r in record["runs"] if r["solver"] == solver and _finite(r["metrics"].get(name)) and _finite(r["size"])]
        if not rs:
            continue
        any_point = True
        ax.semilogx([r["size"] for r in rs], [r["metrics"][name] for r in rs], "o-", color=COLOUR[solver],
                    label=SOLVER_NAME[solver])
        for r in rs:
            ax.annotate(r["res"], (r["size"], r["metrics"][name]), textcoords="offset points", xytext=(4, 4), fontsize=7)
    if not any_point:
        plt.close(fig)
        return None
    spread = [s for s in me.get("spread", []) if _finite(s.get("value"))]
    if spread:
        top = max(s["value"] for s in spread)
        ax.axhspan(0.0, top, color="0.88", zorder=0,
                   label=f"within the reference's own spread (up to {_fmt(top, 2)})")
        for s in spread:
            ax.axhline(s["value"], color="0.55", lw=0.8, ls=":", zorder=0)
            ax.annotate(f"{s['label']} {_fmt(s['value'], 2)}", (1.0, s["value"]), xycoords=("axes fraction", "data"),
                        xytext=(-4, 2), textcoords="offset points", ha="right", fontsize=6.5, color="0.35")
    for i, p in enumerate(x for x in me.get("peers", []) if _finite(x.get("value"))):
        ax.axhline(p["value"], color=PEER_COLOUR[i % len(PEER_COLOUR)], lw=1.2, ls="-.",
                   label=f"{p['label']}: {_fmt(p['value'], 3)} (published)")
    if _finite(me.get("threshold")):
        ax.axhline(me["threshold"], color="k", ls="--", lw=0.8, label=f"threshold {_fmt(me['threshold'])}")
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel("particles (SPH) / cells (OpenFOAM)")
    row = next((m for m in record.get("summary", []) if m["name"] == name), {})
    ax.set_ylabel(_mlabel(dict(row, kind=me["kind"], name=name)) + " (–)", fontsize=8)
    _log_axes(ax, "x")  # a short range of sizes gets labelled 2 and 5 x 10^k ticks
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    against = me["reference"]
    ax.set_title(f"{record['title']}: model error against {against}" +
                 ("\n(no theory or experiment: the other solver)" if me["kind"].endswith("_vs_foam") else ""), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def _profile(ds, name, rms=False):
    if name not in ds:
        return None
    da = ds[name] ** 2 if rms else ds[name]
    da = da.mean([d for d in da.dims if d in ("x", "z")])
    return np.sqrt(da) if rms else da


def fig_profiles(record, bench, stats: dict, path) -> Path | None:
    """Mean velocity (and pressure / RMS) profiles of every run against the reference."""
    par = bench.get("parameters", {})
    kinds = {m["kind"] for m in bench["metrics"]}
    if not stats or not kinds & {"laminar_u_profile", "log_law_u_plus", "rms_intensity", "hydrostatic_p",
                                 "open_channel_u_profile"}:
        return None
    turbulent = "log_law_u_plus" in kinds
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    for (solver, res), ds in sorted(stats.items()):
        u = _profile(ds, "u_mean")
        if u is None:
            continue
        ls = "-" if solver == "sph" else "--"
        lab = f"{SOLVER_NAME[solver]} {res}"
        col = style.res_colour(solver, res, sum(1 for k in stats if k[0] == solver))
        y = u["y"].values
        if turbulent:
            us, nu = par["u_star"], par["nu"]
            axes[0].semilogx(y * us / nu, u.values / us, ls, color=col, label=lab)
            for comp, mk in (("u", "o"), ("v", "s"), ("w", "^")):
                r = _profile(ds, f"{comp}_rms", rms=True)
                if r is not None:
                    axes[1].plot(y / par["depth"], r.values / us, ls, marker=mk, ms=3, color=col)
        else:
            axes[0].plot(u.values, y, ls, color=col, label=lab)
            p = _profile(ds, "p_mean")
            if p is not None:
                axes[1].plot(p.values / (par.get("rho0", 1000.0) * par.get("g", 9.81) * par["depth"]), y / par["depth"], ls,
                             color=col, label=lab)
    if turbulent:
        yp = np.logspace(0.5, 3.2, 50)
        axes[0].semilogx(yp, M.log_law(yp, par.get("kappa", 0.41), par.get("B", 5.2)), "k:", label="log law")
        axes[0].set_xlabel("y+ = y u* / nu (–)")
        axes[0].set_ylabel("u+ = u_mean / u* (–)")
        eta = np.linspace(0.1, 0.6, 20)
        ref = M.nezu_nakagawa_rms(eta)
        for comp in ("u", "v", "w"):
            axes[1].plot(eta, ref[comp], "k:", lw=1)
        axes[1].set_xlabel("y / H (–)")
        axes[1].set_ylabel("RMS / u* (–)")
        axes[1].set_title("u' (o), v' (s), w' (^); Nezu & Nakagawa (1993) black dotted", fontsize=9)
    else:
        H = par["depth"]
        y = np.linspace(0, H, 100)
        axes[0].plot(M.laminar_open_channel_u(y, H, par["nu"], par.get("g", 9.81), par.get("slope_deg", 15.0)), y, "k:", label="analytic")
        axes[0].set_xlabel("time-mean u (m/s)")
        axes[0].set_ylabel("y (m)")
        axes[1].plot(np.cos(np.radians(par.get("slope_deg", 15.0))) * (1 - y / H), y / H, "k:", label="hydrostatic")
        axes[1].set_xlabel("time-mean p / (rho0 g H) (–)")
        axes[1].set_ylabel("y / H (–)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{record['title']}: time-mean profiles (x-averaged)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def fig_open_channel(record, bench, runs, path) -> Path | None:
    """open_channel: the time-mean depth along the channel (SPH particles; the OpenFOAM
    twin's rigid lid is H) and the mean mass flux in and out since the window's start
    (the snapshots' mass_in / mass_out ledgers) against rho0 q."""
    if not any(m["kind"].startswith("open_channel_") for m in bench["metrics"]):
        return None
    from validation.benchmarks import open_channel as OC

    par = bench.get("parameters", {})
    H, L = par["depth"], par.get("L", 0.1)
    start = float(bench.get("statistics", {}).get("start", 0.0))
    sph = sorted([r for r in runs if r.solver == "sph" and r.ok and r.run_dir is not None], key=lambda r: r.res)
    if not sph:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    reference = par.get("rho0", 1000.0) * M.open_channel_flux(H, par["nu"], par.get("g", 9.81), par.get("slope_deg", 15.0))
    for r in sph:
        alpha = 0.4 + 0.2 * int(r.res[1:])
        xc, depth = OC.depth_profile(r.run_dir, r.info, par, start)
        if xc is not None:
            axes[0].plot(xc / L, depth / H, "-", color=COLOUR["sph"], alpha=alpha, label=f"SPH {r.res}")
        book = OC.ledger(r.run_dir)
        t = book["time"]
        later = (t >= start - 1e-12)
        if later.sum() > 1 and np.isfinite(book["mass_in"]).any():
            i0 = int(np.flatnonzero(later)[0])
            t, dt = t[i0 + 1:], t[i0 + 1:] - t[i0]
            for key, ls in (("mass_in", "-"), ("mass_out", "--")):
                rate = (book[key][i0 + 1:] - book[key][i0]) / dt
                axes[1].plot(t, rate / reference, ls, color=COLOUR["sph"], alpha=alpha,
                             label=f"SPH {r.res} {key.split('_')[1]}")
    axes[0].axhline(1.0, color=COLOUR["foam"], ls="--", label="OpenFOAM (rigid lid at H)")
    axes[0].axhspan(0.99, 1.01, color="0.9", label="1 %")
    axes[0].set_xlabel("x / L (–)")
    axes[0].set_ylabel(f"time-mean depth / H (t >= {start:g} s)")
    axes[1].axhspan(0.99, 1.01, color="0.9", label="1 %")
    axes[1].set_xlabel("t (s)")
    axes[1].set_ylabel(f"mean mass flux since t = {start:g} s / (rho0 q)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{record['title']}: depth along the channel and the mass ledger", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def fig_front(record, bench, series: dict, reference_data, path) -> Path | None:
    """Surge front Z = x/L against T = t sqrt(2g/L): the experiment with its spread as a band
    (two digitisations; other experiments), the published numerical fronts, SPH and OpenFOAM,
    each labelled with its score on the front metric (0 < T <= 2.7)."""
    from validation.scoring.compare import FRONT_T_MAX, read_curve

    kinds = {m["kind"] for m in bench["metrics"]}
    if not kinds & {"front_vs_experiment", "front_vs_foam"}:
        return None
    if not any("front_x" in s and s.sizes.get("time", 0) for s in series.values()):
        return None
    par = bench.get("parameters", {})
    tf, lf = M.koshizuka_scaling(par.get("L", 0.146), par.get("g", 9.81))
    ref_dir = Path(reference_data)
    metric = next((m for m in bench["metrics"] if m["kind"] == "front_vs_experiment"), None)
    row = next((m for m in record["summary"] if metric and m["name"] == metric["name"]), {})
    T_max = (metric or {}).get("options", {}).get("T_max", FRONT_T_MAX)
    fig, ax = plt.subplots(figsize=(10.5, 5.2))
    if metric is not None and (ref_dir / metric["options"]["reference"]).exists():
        Ta, Za = read_curve(ref_dir / metric["options"]["reference"])
        curves = [(Ta, Za)]
        spread = row.get("spread", [])
        for s in spread:
            if s.get("file") and (ref_dir / s["file"]).exists():
                curves.append(read_curve(ref_dir / s["file"]))
        T = np.linspace(0.0, 3.6, 181)
        inside = [np.where((T >= c[0].min()) & (T <= c[0].max()), np.interp(T, c[0], c[1]), np.nan) for c in curves]
        stack = np.vstack(inside)
        have = np.isfinite(stack).any(axis=0)
        ax.fill_between(T[have], np.nanmin(stack[:, have], axis=0), np.nanmax(stack[:, have], axis=0), color="0.87",
                        label="envelope of the experimental fronts below")
        ax.plot(Ta, Za, "ks", ms=4, label="Koshizuka et al. (1995): the reference")
        for s, mk in zip(spread, "^v<>"):
            if s.get("file") and (ref_dir / s["file"]).exists():
                Ts, Zs = read_curve(ref_dir / s["file"])
                ax.plot(Ts, Zs, mk, color="0.35", mfc="none", ms=5, label=f"{s['label']}: {_fmt(s.get('value'), 2)}")
        for i, p in enumerate(row.get("peers", [])):
            if p.get("file") and (ref_dir / p["file"]).exists():
                Tp, Zp = read_curve(ref_dir / p["file"])
                ax.plot(Tp, Zp, "-.", lw=1.4, color=PEER_COLOUR[i % len(PEER_COLOUR)],
                        label=f"{p['label']}: {_fmt(p.get('value'), 3)}")
    name = metric["name"] if metric else None
    values = {(r["solver"], r["res"]): r["metrics"].get(name) for r in record["runs"]} if name else {}
    for (solver, res), s in sorted(series.items()):
        if "front_x" not in s or s.sizes.get("time", 0) == 0:
            continue
        score = values.get((solver, res))
        ax.plot(s["time"].values * tf, s["front_x"].values * lf, "-" if solver == "sph" else "--",
                color=style.res_colour(solver, res, sum(1 for k in series if k[0] == solver)),
                label=f"{SOLVER_NAME[solver]} {res}" + (f": {_fmt(score, 3)}" if _finite(score) else ""))
    ax.axvline(T_max, color="0.4", lw=0.8, ls=":")
    ax.annotate(f"metrics stop at T = {T_max:g}", (T_max, 1.0), xytext=(-4, 4), textcoords="offset points",
                rotation=90, ha="right", va="bottom", fontsize=7, color="0.3")
    ax.set_xlim(0.0, 3.6)
    ax.set_ylim(0.9, 4.1)
    ax.set_xlabel("T = t sqrt(2g/L) (–)")
    ax.set_ylabel("Z = x_front / L (–)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              title=f"{name or 'front'} (rel. RMS, 0 < T <= {T_max:g})" if name else None, title_fontsize=7)
    ax.set_title(f"{record['title']}: surge front", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def _nearest_snapshot(run_dir, t):
    paths = run_snapshots(run_dir)
    best, best_dt = None, np.inf
    for p in paths:
        with xr.open_dataset(p) as s:
            dt = abs(float(s.attrs.get("time", np.nan)) - t)
            if dt < best_dt:
                best, best_dt = s.load(), dt
    return best


def _vof_contour(foam_fields, t):
    """The finest VOF run's alpha = 0.5 points nearest time t (z-averaged in 3D), or None."""
    if foam_fields is None or "alpha_water" not in foam_fields or "time" not in foam_fields.dims:
        return None
    a = foam_fields["alpha_water"].sel(time=t, method="nearest")
    if "z" in a.dims:
        a = a.mean("z")
    c = S.contour(a)
    return (c, float(a["time"])) if len(c) else None


def _obstacles(record) -> list[tuple]:
    """(x, y, width, height) of the solid obstacles of the finest run's resolved scene (its walls of
    kind box that stand inside the tank), to draw over the snapshots."""
    out = []
    walls = (record.get("scene") or {}).get("walls") or []
    for w in walls if isinstance(walls, list) else []:
        if not isinstance(w, dict):
            continue
        box = w.get("box")
        if w.get("obstacle") or w.get("name") == "obstacle":
            if box and len(box) >= 4:
                out.append((box[0], box[2], box[1] - box[0], box[3] - box[2]))
    if not out and record.get("benchmark") == "dam_break_obstacle":
        from validation.benchmarks.dam_break_obstacle_jet import OBSTACLE  # (x0, x1, height) of the published case
        out.append((OBSTACLE[0], 0.0, OBSTACLE[1] - OBSTACLE[0], OBSTACLE[2]))
    return out


def fig_snapshots(record, bench, run_dir, foam_fields, path) -> Path | None:
    """Finest-run SPH particles over the finest VOF 0.5 interface at the same times. A time with
    neither is left out, and with none at all there is no figure (a single-phase OpenFOAM twin has
    no interface to draw); the panels take the aspect of what they show."""
    panels = []
    for t in bench.get("snapshot_times", []):
        snap = _nearest_snapshot(run_dir, t) if run_dir else None
        vof = _vof_contour(foam_fields, t)
        if snap is not None or vof is not None:
            panels.append((t, snap, vof))
    if not panels:
        return None
    xs = np.concatenate([v for _, snap, vof in panels for v in
                         ([snap["x"].values] if snap is not None else []) + ([vof[0][:, 0]] if vof else [])])
    ys = np.concatenate([v for _, snap, vof in panels for v in
                         ([snap["y"].values] if snap is not None else []) + ([vof[0][:, 1]] if vof else [])])
    aspect = max(np.ptp(ys), 1e-9) / max(np.ptp(xs), 1e-9)
    n = len(panels)
    ncol = 1 if aspect < 0.6 else min(n, 3)  # wide strips one under the other, else up to three a row
    nrow = -(-n // ncol)
    width = 11.0
    panel_h = min(max((width - 1.2) / ncol * aspect + 0.8, 2.2), 7.5)
    # a particle's dot 0.9 r0 across, r0 = (mass / rho)^(1/d): its share of the plane (of space in 3D)
    dot = 2.0
    snap = next((snap for _, snap, _ in panels if snap is not None and {"mass", "rho"} <= set(snap)), None)
    if snap is not None:
        r0 = float(np.median(snap["mass"].values / snap["rho"].values)) ** (1 / (3 if "z" in snap else 2))
        dot = float(np.clip((0.9 * r0 / max(np.ptp(xs), 1e-12) * (width - 1.5) / ncol * 72) ** 2, 0.5, 120.0))
    speeds = [np.hypot(snap["u"].values, snap["v"].values) for _, snap, _ in panels if snap is not None]
    vmax = max((float(np.nanmax(s)) for s in speeds if s.size), default=1.0) or 1.0
    fig, axes = plt.subplots(nrow, ncol, figsize=(width, panel_h * nrow + 0.3), squeeze=False, sharex=True, sharey=True,
                             layout="constrained")
    sc = None
    for ax, (t, snap, vof) in zip(axes.flat, panels):
        what = []
        if snap is not None:
            phase = snap["phase"].values if "phase" in snap else np.zeros(snap.sizes["particle"])
            speed = np.hypot(snap["u"].values, snap["v"].values)
            water = phase == 0
            sc = ax.scatter(snap["x"].values[water], snap["y"].values[water], c=speed[water], s=dot, cmap=style.SPEED_CMAP,
                            vmin=0.0, vmax=vmax, rasterized=True)
            if (~water).any():
                ax.scatter(snap["x"].values[~water], snap["y"].values[~water], c=style.PHASE_COLOUR["air"], s=dot / 2,
                           rasterized=True, label="SPH air")
            what.append(f"SPH {float(snap.attrs.get('time', np.nan)):.3g} s")
        if vof is not None:
            ax.plot(vof[0][:, 0], vof[0][:, 1], ".", color=COLOUR["foam"], ms=1.5, label="OpenFOAM VOF alpha = 0.5")
            what.append(f"VOF {vof[1]:.3g} s")
        for rect in _obstacles(record):
            ax.add_patch(plt.Rectangle(rect[:2], rect[2], rect[3], color=style.GEOMETRY_COLOUR, zorder=3,
                                       label="obstacle"))
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="upper right", markerscale=4)
        ax.set_aspect("equal")
        ax.set_title(f"t = {t:g} s ({', '.join(what)})", fontsize=9)
    for ax in axes.flat[n:]:
        ax.remove()
    for ax in axes[-1]:
        ax.set_xlabel("x (m)")
    for ax in axes[:, 0]:
        ax.set_ylabel("y (m)")
    if sc is not None:
        fig.colorbar(sc, ax=axes, label="|u| (m/s), SPH water", shrink=0.8, aspect=30)
    have_sph = any(snap is not None for _, snap, _ in panels)
    have_vof = any(vof is not None for _, _, vof in panels)
    what = " and ".join(w for w, ok in (("the finest SPH run's particles", have_sph),
                                        ("the finest OpenFOAM run's VOF interface", have_vof)) if ok)
    fig.suptitle(f"{record.get('title', record['benchmark'])}: {what}", fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


# ------------------------------------------------------------------ html
#
# Pages from Jinja2 templates (validation/templates/): one stylesheet (report.css), one table
# macro (macros.html: a <thead> that WeasyPrint repeats on every page a table spans); the
# index reads summary.json alone (validation.scoring.verdict).

from validation.report.tables import TEMPLATES, env as _env, html_table  # noqa: E402,F401


def stylesheet() -> str:
    """The report's one stylesheet (screen and print), inlined in every page."""
    return (TEMPLATES / "report.css").read_text()


CSS = stylesheet()


def render(template: str, **context) -> str:
    return _env().get_template(template).render(css=CSS, **context)


def _wrap(name: str) -> str:
    """A name for a table cell: escaped, with a line break allowed after each underscore."""
    return html.escape(str(name)).replace("_", "_<wbr>")


def _mlabel(m: dict) -> str:
    """A check's words without the '(–)' of a dimensionless norm."""
    return (m.get("label") or vocabulary.metric_label(m.get("kind", ""), None, m.get("name") or m.get("metric"))).removesuffix(" (–)")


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


FLAG_TAG = {"regression": "regression", "fail": "fail", "noise": "within noise", "window": "short window",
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
    if not _finite(noise):
        return ""
    return (f' <span class="small" title="{M.NOISE_BAND:g} standard deviations of its own noise">'
            f'± {_fmt(M.NOISE_BAND * noise)}</span>')


def _baseline_note(change) -> str:
    if not change or change["status"] == "unchanged":
        return ""
    if change["status"] == "new":
        return '<span class="base">new (not scored in the baseline)</span>'
    rel = change.get("relative_change")
    tail = f", {100 * rel:+.1f} %" if _finite(rel) else ""
    return f'<span class="base changed">was {_fmt(change.get("baseline"))}{tail}</span>'


def _reference_cell(m) -> str:
    text = html.escape(m["reference"])
    peers = [p for p in m.get("peers", []) if _finite(p.get("value"))]
    spread = [s for s in m.get("spread", []) if _finite(s.get("value"))]
    if peers:
        text += "<br><span class='small'>published: " + ", ".join(
            f"{html.escape(p['label'].split(' (')[0])} {_fmt(p['value'])}" for p in peers) + "</span>"
    if spread:
        text += f"<br><span class='small'>reference spread up to {_fmt(max(s['value'] for s in spread), 2)}</span>"
    return text


SUMMARY_HEAD = ["benchmark", "check (against; norm)", "SPH", "SPH verdict", "OpenFOAM", "OpenFOAM verdict",
                "reference", "threshold", "cost of the finest run (solver time, particles / cells)"]


def summary_rows(record, link=False, changes=None) -> list[list]:
    """Rows of the summary table (cells for the table macro); ``changes``: baseline diff rows by key."""
    from validation.scoring.baseline import key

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
                cost.append(f"{SOLVER_NAME[s]} {_fmt(t)} s ({_fmt(m.get(f'{s}_size'))})")
        against_foam = vocabulary.against(m["kind"]) == "twin"
        cells = []
        for s in ("sph", "foam"):
            change = changes.get(key(b, m["name"], s))
            if s == "foam" and against_foam and m["foam"] is None:
                value = "(the reference)"
            else:
                value = _fmt(m[s]) + _noise_note(m.get(f"{s}_noise")) + (_baseline_note(change) if changes else "")
            cells += [{"html": value}, _cell_pass(m[f"{s}_pass"], change, m.get(f"{s}_state"))]
        sense = "≤" if m["sense"] == "max" else "≥"
        thr = f"{sense} {_fmt(m['threshold'])}" if m.get("threshold") is not None else "not scored"
        rows.append([{"html": bname, "class": "id"},
                     {"html": html.escape(_mlabel(m)), "title": m["source"]},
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
        vals = ", ".join(f"{SOLVER_NAME[s]} {_fmt(row[s])}" for s in ("sph", "foam") if _finite(row.get(s)))
        peers = [p for p in me.get("peers", []) if _finite(p.get("value"))]
        spread = [s for s in me.get("spread", []) if _finite(s.get("value"))]
        first = (f"Model error: on {_mlabel(row)} against {row['reference']} the finest runs score {vals or 'nothing yet'} "
                 f"(threshold {'≤' if row['sense'] == 'max' else '≥'} {_fmt(row['threshold'])})")
        if peers:
            first += "; the published " + ", ".join(f"{p['label']} scores {_fmt(p['value'])}" for p in peers)
        if spread:
            first += (f"; the reference itself is known only to within {_fmt(max(s['value'] for s in spread), 2)} "
                      f"on this check ({', '.join(s['label'] for s in spread)})")
        parts.append(first + ".")
    disc = record.get("discretisation") or {}
    bits = []
    for s in ("sph", "foam"):
        d = disc.get(s) or {}
        if not d.get("runs"):
            continue
        if _finite(d.get("order")):
            bits.append(f"{SOLVER_NAME[s]} {_fmt(d['error_finest'])} at its finest run, observed order {_fmt(d['order'], 2)}")
        elif len(d["runs"]) > 1:
            bits.append(f"{SOLVER_NAME[s]} {_fmt(d['runs'][-2]['difference_to_finest'])} between "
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
            t = _fmt(r.get("solver_time_s"))
            if (s, r["res"]) in estimated:
                t += f" (estimated {_fmt(estimated[(s, r['res'])], 2)}*)"
            rows.append([SOLVER_NAME[s], r["res"], _fmt(r["dx"]), _fmt(r["size"]), t, _fmt(r["wall_time_s"]),
                         _fmt(r["difference_to_finest"]), _fmt(r["error"])])
    notes = [f"{SOLVER_NAME[s]}: {d.get('quantity')} ({d.get('norm', '')}); reference: {d.get('reference')}; "
             f"observed order {_fmt(d.get('order'), 2)}" + (f" ({d['note']})" if d.get("note") else "")
             for s, d in disc.items() if d.get("runs")]
    return rows, notes


def peers_sections(record: dict) -> list[dict]:
    """Every method on a check with published peers: the runs, the peers and the reference's spread."""
    out = []
    for m in record["summary"]:
        if not m.get("peers"):
            continue
        rows = [[p["label"], f"published numerical ({p.get('source', '')})", _fmt(p.get("value"))] for p in m["peers"]]
        for r in record["runs"]:
            rows.append([f"{SOLVER_NAME[r['solver']]} {r['res']}",
                         f"this project, {_fmt(r['size'])} {'particles' if r['solver'] == 'sph' else 'cells'}",
                         _fmt(r["metrics"].get(m["name"]))])
        rows += [[s["label"], f"the reference's spread ({s.get('source', '')})", _fmt(s.get("value"))]
                 for s in m.get("spread", [])]
        out.append({"title": _mlabel(m), "rows": rows,
                    "note": f"Against {m['reference']}; threshold {'≤' if m['sense'] == 'max' else '≥'} "
                            f"{_fmt(m['threshold'])}: {m['source']}"})
    return out


TRADE_HEAD = ["benchmark", "solver", "error", "slope (log error / log time)", "to the threshold", "10 %", "5 %", "2 %"]


def _reach_cell(reach, estimated=()) -> dict:
    if reach is None:
        return {"html": "–", "class": "unreached"}
    how, t = reach["how"], reach["time"]
    if how == "measured":
        star = "*" if reach["res"] in estimated else ""
        return {"html": f"<span class='measured'>{_fmt(t, 2)} s</span> ({reach['res']}{star})"}
    if how == "extrapolated":
        return {"html": f"<span class='extrapolated'>~{_fmt(t, 2)} s, extrapolated</span>"}
    return {"html": "not reached", "class": "unreached"}


def trade_rows(trade: list[dict], link=False) -> list[list]:
    """The "cost to reach" table's rows from validation.scoring.verdict.trade."""
    from validation.scoring.verdict import percent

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
                    + (f", order {_fmt(t['order'], 2)})" if _finite(t.get("order")) else ")"))
            cells = [{"html": b, "class": "id"}, SOLVER_NAME[t["solver"]], name,
                     _fmt(slope, 2) if _finite(slope) else "– (not asymptotic)" if what == "discretisation" else "–"]
            thr = t["reach"].get("threshold")
            est = t.get("estimated", ())
            cells.append(_reach_cell(thr[what], est) if thr else {"html": "–", "class": "unreached"})
            for target in (0.10, 0.05, 0.02):
                r = t["reach"].get(percent(target)) or (thr if thr and abs(thr["target"] - target) < 1e-12 else None)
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
                        "dotted). Halves that differ mean the window is too short for converged statistics."),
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
            "The finest SPH run's particles coloured by speed (air grey) over the finest OpenFOAM run's VOF alpha = 0.5 "
            "interface (orange) at the same times. Look for where the free surfaces part." if vof else
            "The finest SPH run's particles coloured by speed at the snapshot times (a single-phase case: OpenFOAM "
            "has no interface to draw). Look for how evenly the particles fill the domain and where the flow is fastest."))
        out.append({"number": start + i, "src": f"{figure_dir_name}/{f.name}", "title": title, "caption": caption})
    return out


def _record_summary(record: dict, baseline: dict | None = None):
    """The summary of one benchmark (validation.scoring.baseline.build) and its diff against the baseline,
    the same reading the index makes of summary.json."""
    from validation.scoring import baseline as B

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
    from validation.scoring import verdict as V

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
    labels = {m["name"]: _mlabel(m) for m in record["summary"]}
    runs_rows = [[SOLVER_NAME[r["solver"]], r["res"], _fmt(r["dx"]), _fmt(r["size"]), _fmt(r.get("solver_time_s")),
                  _fmt(r["wall_time_s"]), _fmt(r["max_rss_mb"]), str(r["status"])]
                 + [_fmt(r["metrics"].get(n)) for n in names] for r in record["runs"]]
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
    return f"{100 * rel:+.2f} %" if _finite(rel) else ""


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
        _mlabel(metrics.get(r["key"]) or {"metric": r["metric"], "kind": "", "name": r["metric"]}),
        SOLVER_NAME.get(r["solver"], r["solver"]), _fmt(r["baseline"]),
        {"html": _fmt(r["value"]) + _noise_note(r.get("noise"))}, _percent(r["relative_change"]),
        "" if r["threshold"] is None else ("≤ " if r["sense"] == "max" else "≥ ") + _fmt(r["threshold"])]}
        for r in listed]
    table = (html_table(["status", "benchmark", "check", "solver", "baseline", "this run", "change", "threshold"], body)
             if listed else "<p>Every check as in the baseline.</p>")
    verdict = (f"<p class='regression'>{counts['regression']} check(s) passed in the baseline and do not pass now: "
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
    groups = " · ".join(f"{vocabulary.AGAINST_LABEL[g].split(' (')[0]} {v['passed']}/{v['scored']}"
                        for g, v in c["groups"].items())
    return {"html": f'<a href="{page}"><span class="cell-main">{main} {c["passed"]}/{c["scored"]}{within}</span>'
                    f'<span class="cell-groups">{html.escape(groups)}</span></a>',
            "class": c["status"], "title": "; ".join(c["failing"] + [f"{x}: within noise" for x in c.get("within_noise", [])])}


def count_line(summary: dict, diff_rows) -> str:
    from validation.scoring import verdict as V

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
    from validation.scoring import baseline as B
    from validation.scoring import verdict as V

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


# ------------------------------------------------------------------ pdf

def _body(page: Path) -> str:
    text = Path(page).read_text()
    m = re.search(r"<body[^>]*>(.*)</body>", text, re.S)
    return m.group(1) if m else text


RECORDS = re.compile(r"<!--records-->(.*?)<!--/records-->", re.S)


def pdf_html(pages) -> str:
    """The report's own pages (index first) as one HTML document for print: a table of contents, each
    page's body in a section of its own (each from a new page), the machine records (resolved scenes,
    OpenFOAM records) moved to an appendix, and a link to another of the pages turned into a link inside
    the document. The pages lie in one folder, so their figures' relative paths hold."""
    pages = [Path(p) for p in pages]
    names = {p.name for p in pages}

    def local(m):
        target = m.group(2)
        return f'{m.group(1)}"#page-{Path(target).stem}"' if target in names else m.group(0)

    sections, appendix, toc = [], [], []
    for p in pages:
        body = _body(p)
        title = re.search(r"<h1[^>]*>(.*?)</h1>", body, re.S)
        toc.append((p.stem, re.sub(r"<[^>]+>", "", title.group(1)).strip() if title else p.stem))
        for rec in RECORDS.findall(body):
            # open the <details> for print, each record under its benchmark's name
            rec = rec.replace("<details>", "<details open>")
            appendix.append(f'<h2>{html.escape(toc[-1][1])}</h2>{rec}')
        body = RECORDS.sub('<p class="small">The resolved SPH scene, the OpenFOAM run record and the versions are in '
                           'the <a href="#appendix">appendix</a>.</p>', body)
        sections.append(f'<section class="report-page" id="page-{p.stem}">'
                        + re.sub(r'(href=)["\']([^"\'#]+)["\']', local, body) + "</section>")
    toc_html = ('<section class="toc" id="contents"><h1>SPH-LES validation report: contents</h1><ol>'
                + "".join(f'<li><a href="#page-{stem}">{html.escape(t)}</a></li>' for stem, t in toc)
                + ('<li><a href="#appendix">Appendix: machine records</a></li>' if appendix else "") + "</ol></section>")
    appendix_html = ('<section class="appendix" id="appendix"><h1>Appendix: machine records</h1>'
                     '<p class="small">The resolved SPH scene of each benchmark\'s finest SPH run and the run record of '
                     'its finest OpenFOAM run, as the pages\' "What made these results" names them.</p>'
                     + "".join(appendix) + "</section>") if appendix else ""
    return (f'<!doctype html><html><head><meta charset="utf-8"><title>SPH-LES validation report</title>'
            f"<style>{CSS}</style></head><body>{toc_html}{''.join(sections)}{appendix_html}</body></html>")


def write_pdf(pages, out_path) -> int:
    """The PDF: the report's HTML pages (index, every benchmark, the studies), in that order, typeset
    by WeasyPrint with the print part of the stylesheet; returns the number of PDF pages."""
    import weasyprint

    pages = [Path(p) for p in pages]
    document = weasyprint.HTML(string=pdf_html(pages), base_url=str(pages[0].parent.resolve())).render()
    document.write_pdf(out_path)
    return len(document.pages)
