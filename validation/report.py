"""The validation report: figures, a page per benchmark, the index and the PDF.

Reads what ``validation.compare`` wrote (``metrics.json``) plus the gridded
data, and writes plain HTML (no template engine: the pages are small); the PDF
is those pages typeset by WeasyPrint with the print stylesheet, so it says
what the HTML says, laid out the same way.
"""
from __future__ import annotations

import html
import json
import os
import platform
import re
import subprocess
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

SOLVER_NAME = {"sph": "SPH", "foam": "OpenFOAM"}
COLOUR = {"sph": "tab:blue", "foam": "tab:orange"}
PEER_COLOUR = ("tab:green", "tab:purple", "tab:brown", "tab:pink")
ROOT = Path(__file__).resolve().parents[1]


# ------------------------------------------------------------------ provenance

def _cmd(args) -> str:
    try:
        out = subprocess.run(args, capture_output=True, text=True, timeout=20, cwd=ROOT)
        return out.stdout.strip() if out.returncode == 0 else ""
    except (OSError, subprocess.TimeoutExpired):
        return ""


def openfoam_version(foam_info: dict | None = None) -> str:
    for key in ("openfoam_version", "foam_version", "version"):
        if foam_info and foam_info.get(key):
            return str(foam_info[key])
    if os.environ.get("WM_PROJECT_VERSION"):
        return os.environ["WM_PROJECT_VERSION"]
    deb = _cmd(["dpkg-query", "-W", "-f=${Version}", "openfoam"])
    return f"Debian openfoam {deb}" if deb else "unknown"


def versions(foam_info: dict | None = None) -> dict:
    """Versions of what made the results: code commit, Python packages, OpenFOAM."""
    import importlib.metadata as md

    out = {"python": platform.python_version(), "platform": platform.platform()}
    for pkg in ("sph-les-workbench", "numpy", "numba", "xarray", "netCDF4", "matplotlib", "meshio", "foamlib", "snakemake"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = "not installed"
    commit = _cmd(["git", "rev-parse", "--short", "HEAD"])
    dirty = _cmd(["git", "status", "--porcelain", "--untracked-files=no"])
    out["git_commit"] = (commit + ("+uncommitted changes" if dirty else "")) if commit else "unknown"
    out["openfoam"] = openfoam_version(foam_info)
    return out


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


def discretisation_points(d: dict):
    """(runs, errors, what) for a solver's discretisation record: the Richardson errors of
    every run where an order was found, else the coarser runs' distance to the finest."""
    rows = d.get("runs", [])
    if _finite(d.get("order")):
        pts = [r for r in rows if _finite(r.get("error")) and r["error"] > 0]
        return pts, [r["error"] for r in pts], "Richardson"
    pts = [r for r in rows[:-1] if _finite(r.get("difference_to_finest")) and r["difference_to_finest"] > 0]
    return pts, [r["difference_to_finest"] for r in pts], f"distance to the finest run {d.get('finest')}"


def _disc_label(solver, d):
    if _finite(d.get("order")):
        return f"{SOLVER_NAME[solver]}: observed order {_fmt(d['order'], 2)} (Richardson, {', '.join(r['res'] for r in d['runs'])})"
    return f"{SOLVER_NAME[solver]}: distance to its finest run {d.get('finest')} (no order, see the table)"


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


def fig_trade(record: dict, path) -> Path | None:
    """The speed-accuracy trade: each run's discretisation error (its distance to the converged
    solution of the same solver) against wall time and against particles / cells."""
    disc = record.get("discretisation") or {}
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.0))
    any_point, quantity = False, ""
    for solver in ("sph", "foam"):
        d = disc.get(solver) or {}
        pts, err, what = discretisation_points(d)
        if not pts:
            continue
        any_point, quantity = True, f"{d['quantity']} ({d.get('norm', '')})"
        for ax, x in ((axes[0], "wall_time_s"), (axes[1], "size")):
            ax.loglog([r[x] for r in pts], err, "o-", color=COLOUR[solver], label=_disc_label(solver, d))
            if what == "Richardson":  # what was measured: the distance of the coarser runs to the finest
                meas = [r for r in d["runs"][:-1] if _finite(r.get("difference_to_finest")) and r["difference_to_finest"] > 0]
                ax.loglog([r[x] for r in meas], [r["difference_to_finest"] for r in meas], "x", ms=7,
                          color=COLOUR[solver], label=f"{SOLVER_NAME[solver]}: measured distance to {d['finest']}")
            for r, e in zip(pts, err):
                ax.annotate(r["res"], (r[x], e), textcoords="offset points", xytext=(4, 4), fontsize=7)
    if not any_point:
        plt.close(fig)
        return None
    for ax in axes:
        ax.set_ylabel("discretisation error")
        _log_axes(ax)
    axes[0].set_xlabel("wall time of the run (s, snakemake benchmark record)")
    axes[1].set_xlabel("particles / cells")
    fig.suptitle(f"{record['benchmark']}: discretisation error of {quantity} against cost\n"
                 "(distance to the converged solution of the same solver)", fontsize=10)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.tight_layout(rect=(0, 0.01 + 0.04 * len(labels), 1, 1))
    fig.legend(handles, labels, loc="lower center", fontsize=7.5, ncol=1, frameon=False)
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
    ax.set_xlabel("particles / cells")
    ax.set_ylabel(name)
    _log_axes(ax, "x")  # a short range of sizes gets labelled 2 and 5 x 10^k ticks
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    against = me["reference"]
    ax.set_title(f"{record['benchmark']}: model error against {against}" +
                 ("\n(no theory or experiment: the other solver)" if me["kind"].endswith("_vs_foam") else ""), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def fig_overview(records: list[dict], path) -> Path | None:
    """Every benchmark's discretisation error against wall time, SPH and OpenFOAM (the index's figure)."""
    fig, ax = plt.subplots(figsize=(10, 5))
    markers = "osD^v<>P*X"
    any_point = False
    for i, rec in enumerate(records):
        for solver in ("sph", "foam"):
            d = (rec.get("discretisation") or {}).get(solver) or {}
            pts, err, what = discretisation_points(d)
            if not pts:
                continue
            any_point = True
            order = f", order {_fmt(d['order'], 2)}" if what == "Richardson" else ", vs finest"
            ax.loglog([r["wall_time_s"] for r in pts], err, "-", marker=markers[i % len(markers)], color=COLOUR[solver],
                      mfc=COLOUR[solver] if solver == "sph" else "white", alpha=0.85,
                      label=f"{rec['benchmark']} {SOLVER_NAME[solver]}{order}")
    if not any_point:
        plt.close(fig)
        return None
    _log_axes(ax)
    ax.set_xlabel("wall time of the run (s)")
    ax.set_ylabel("discretisation error (each benchmark's own quantity)")
    ax.set_title("Discretisation error against cost: SPH (filled, blue), OpenFOAM (open, orange)", fontsize=10)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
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
        y = u["y"].values
        if turbulent:
            us, nu = par["u_star"], par["nu"]
            axes[0].semilogx(y * us / nu, u.values / us, ls, color=COLOUR[solver], alpha=0.5 + 0.15 * int(res[1:]), label=lab)
            for comp, mk in (("u", "o"), ("v", "s"), ("w", "^")):
                r = _profile(ds, f"{comp}_rms", rms=True)
                if r is not None:
                    axes[1].plot(y / par["depth"], r.values / us, ls, marker=mk, ms=3, color=COLOUR[solver], alpha=0.4 + 0.2 * int(res[1:]))
        else:
            axes[0].plot(u.values, y, ls, color=COLOUR[solver], alpha=0.4 + 0.2 * int(res[1:]), label=lab)
            p = _profile(ds, "p_mean")
            if p is not None:
                axes[1].plot(p.values / (par.get("rho0", 1000.0) * par.get("g", 9.81) * par["depth"]), y / par["depth"], ls,
                             color=COLOUR[solver], alpha=0.4 + 0.2 * int(res[1:]), label=lab)
    if turbulent:
        yp = np.logspace(0.5, 3.2, 50)
        axes[0].semilogx(yp, M.log_law(yp, par.get("kappa", 0.41), par.get("B", 5.2)), "k:", label="log law")
        axes[0].set_xlabel("y+")
        axes[0].set_ylabel("u+")
        eta = np.linspace(0.1, 0.6, 20)
        ref = M.nezu_nakagawa_rms(eta)
        for comp in ("u", "v", "w"):
            axes[1].plot(eta, ref[comp], "k:", lw=1)
        axes[1].set_xlabel("y/h")
        axes[1].set_ylabel("u'/u*, v'/u*, w'/u* (o, s, ^); dotted: Nezu & Nakagawa")
    else:
        H = par["depth"]
        y = np.linspace(0, H, 100)
        axes[0].plot(M.laminar_open_channel_u(y, H, par["nu"], par.get("g", 9.81), par.get("slope_deg", 15.0)), y, "k:", label="analytic")
        axes[0].set_xlabel("u_mean (m/s)")
        axes[0].set_ylabel("y (m)")
        axes[1].plot(np.cos(np.radians(par.get("slope_deg", 15.0))) * (1 - y / H), y / H, "k:", label="hydrostatic")
        axes[1].set_xlabel("p_mean / (rho0 g H)")
        axes[1].set_ylabel("y / H")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{record['benchmark']}: time-mean profiles (x-averaged)")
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
    from validation import open_channel as OC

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
    axes[0].set_xlabel("x / L")
    axes[0].set_ylabel(f"time-mean depth / H (t >= {start:g} s)")
    axes[1].axhspan(0.99, 1.01, color="0.9", label="1 %")
    axes[1].set_xlabel("t (s)")
    axes[1].set_ylabel(f"mean mass flux since t = {start:g} s / (rho0 q)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{record['benchmark']}: depth along the channel and the mass ledger")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def fig_front(record, bench, series: dict, reference_data, path) -> Path | None:
    """Surge front Z = x/L against T = t sqrt(2g/L): the experiment with its spread as a band
    (two digitisations; other experiments), the published numerical fronts, SPH and OpenFOAM,
    each labelled with its score on the front metric (0 < T <= 2.7)."""
    from validation.compare import FRONT_T_MAX, read_curve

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
                color=COLOUR[solver], alpha=0.4 + 0.2 * int(res[1:]),
                label=f"{SOLVER_NAME[solver]} {res}" + (f": {_fmt(score, 3)}" if _finite(score) else ""))
    ax.axvline(T_max, color="0.4", lw=0.8, ls=":")
    ax.annotate(f"metrics stop at T = {T_max:g}", (T_max, 1.0), xytext=(-4, 4), textcoords="offset points",
                rotation=90, ha="right", va="bottom", fontsize=7, color="0.3")
    ax.set_xlim(0.0, 3.6)
    ax.set_ylim(0.9, 4.1)
    ax.set_xlabel("T = t sqrt(2g/L)")
    ax.set_ylabel("Z = x_front / L")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              title=f"{name or 'front'} (rel. RMS, 0 < T <= {T_max:g})" if name else None, title_fontsize=7)
    ax.set_title(f"{record['benchmark']}: surge front", fontsize=10)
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
            sc = ax.scatter(snap["x"].values[water], snap["y"].values[water], c=speed[water], s=dot, cmap="viridis",
                            vmin=0.0, vmax=vmax, rasterized=True)
            if (~water).any():
                ax.scatter(snap["x"].values[~water], snap["y"].values[~water], c="0.7", s=dot / 2, rasterized=True)
            what.append(f"SPH {float(snap.attrs.get('time', np.nan)):.3g} s")
        if vof is not None:
            ax.plot(vof[0][:, 0], vof[0][:, 1], "r.", ms=1.5, label="VOF alpha = 0.5")
            ax.legend(fontsize=7, loc="upper right")
            what.append(f"VOF {vof[1]:.3g} s")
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
    fig.suptitle(f"{record['benchmark']}: the finest SPH run's particles and the finest VOF interface", fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


# ------------------------------------------------------------------ html

# The print stylesheet, part of every page's CSS: what a browser's print-to-PDF and write_pdf
# (WeasyPrint, print media) lay out. A4 portrait; the tables shrink their font and wrap inside
# cells to fit the text width; a figure is never split; each page of the report starts a page.
PRINT_CSS = """@media print{
@page{size:A4;margin:14mm 11mm 15mm 11mm;
 @top-left{content:string(title);font:7.5pt sans-serif;color:#777}
 @bottom-right{content:counter(page) " / " counter(pages);font:7.5pt sans-serif;color:#777}}
body{max-width:none;margin:0;padding:0;font-size:9pt}
h1{font-size:15pt;string-set:title content()}h2{font-size:12pt}h3{font-size:10pt}
h1,h2,h3{break-after:avoid}
.nav,.screen-only{display:none}
a{color:inherit;text-decoration:none}
table{font-size:7pt;margin-bottom:0.5em}td,th{padding:1.5pt 3pt}tr,img,table.keep{break-inside:avoid}
img{max-width:100%;display:block;margin:0 auto}
details>summary{font-weight:bold}
pre{white-space:pre-wrap;overflow:visible;font-size:5.5pt;columns:4;column-gap:1em}
section.report-page+section.report-page{break-before:page}}"""


CSS = """body{font-family:sans-serif;max-width:1180px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;font-size:88%;max-width:100%}td,th{border:1px solid #bbb;padding:3px 6px;text-align:left;vertical-align:top;overflow-wrap:break-word}
th{background:#eee}.pass{background:#d7f5d7}.fail{background:#f8d0d0}.na{color:#888}
.regression{background:#f3a0a0;font-weight:bold}.fixed{background:#b8ecb8}.changed{color:#8a5a00}
.base{display:block;font-size:82%;color:#666}.id{white-space:nowrap}.small{font-size:85%;color:#444}
.note{background:#fff6d5;padding:0.5em 1em;border-left:4px solid #e0b000}
.lead{font-size:105%;background:#f3f7fb;padding:0.6em 1em;border-left:4px solid #5b8fc7}
img{max-width:100%}pre{background:#f6f6f6;padding:0.5em;overflow-x:auto;font-size:80%}
""" + PRINT_CSS


def _wrap(name: str) -> str:
    """A name for a table cell: escaped, with a line break allowed after each underscore, so that a
    long identifier (u_profile_rel_l2) does not widen its column past the page."""
    return html.escape(str(name)).replace("_", "_<wbr>")


def _cell_pass(p, change=None):
    """The pass cell; with the baseline's row, a regression or a fix is marked."""
    status = (change or {}).get("status")
    if p is None:
        text, cls = "–", "na"
    else:
        text, cls = ("pass", "pass") if p else ("FAIL", "fail")
    if status == "regression":
        was = {True: "pass", False: "FAIL", None: "–"}[change["baseline_pass"]]
        return f'<td class="regression">{text} (was {was})</td>'
    if status == "fixed":
        return f'<td class="fixed">{text} (was FAIL)</td>'
    return f'<td class="{cls}">{text}</td>'


def _baseline_note(change) -> str:
    """'was 0.084, +18 %' under a value, when a baseline row is given."""
    if not change or change["status"] == "unchanged":
        return ""
    if change["status"] == "new":
        return '<span class="base">new (not in the baseline)</span>'
    rel = change.get("relative_change")
    tail = f", {100 * rel:+.1f} %" if _finite(rel) else ""
    cls = "base changed" if change["status"] != "unchanged" else "base"
    return f'<span class="{cls}">was {_fmt(change.get("baseline"))}{tail}</span>'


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


def summary_rows(record, link=False, changes=None) -> str:
    """Rows of the summary table; ``changes``: validation.baseline.diff rows by key."""
    from validation.baseline import key

    changes = changes or {}
    rows = []
    for m in record["summary"]:
        b = record["benchmark"]
        bname = f'<a href="{b}.html">{b}</a>' if link else b  # short names, kept on one line (.id)
        cost = "<br>".join(
            f"{SOLVER_NAME[s]} {_fmt(m.get(f'{s}_cost_s'))} s ({_fmt(m.get(f'{s}_size'))})"
            for s in ("sph", "foam") if m.get(f"{s}_cost_s") is not None)
        against_foam = m["kind"] in ("front_vs_foam", "surface_distance_vs_foam")
        cells = []
        for s in ("sph", "foam"):
            change = changes.get(key(b, m["name"], s))
            if s == "foam" and against_foam and m["foam"] is None:
                value = "(the reference)"
            else:
                value = _fmt(m[s]) + (_baseline_note(change) if changes else "")
            cells.append(f"<td>{value}</td>{_cell_pass(m[f'{s}_pass'], change)}")
        rows.append(
            f"<tr><td class='id'>{bname}</td><td title='{html.escape(m['source'])}'>{_wrap(m['name'])}</td>{cells[0]}{cells[1]}"
            f"<td>{_reference_cell(m)}</td><td>{'≤' if m['sense'] == 'max' else '≥'} {_fmt(m['threshold'])}</td>"
            f"<td class='small'>{cost or '–'}</td></tr>")
    return "\n".join(rows)


SUMMARY_HEAD = ("<tr><th>benchmark</th><th>metric</th><th>SPH</th><th>pass</th><th>OpenFOAM</th>"
                "<th>pass</th><th>reference</th><th>threshold</th><th>cost of the finest run (wall time, particles/cells)</th></tr>")


def _versions_html(v: dict) -> str:
    return "<table class='keep'>" + "".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(str(x))}</td></tr>" for k, x in v.items()) + "</table>"


def lead_sentences(record: dict) -> str:
    """Two sentences on what the page's numbers mean: the model error, then the discretisation error."""
    me = record.get("model_error") or {}
    name = me.get("name", record.get("trade_metric"))
    row = next((m for m in record["summary"] if m["name"] == name), None)
    parts = []
    if row is not None:
        vals = ", ".join(f"{SOLVER_NAME[s]} {_fmt(row[s])}" for s in ("sph", "foam") if _finite(row.get(s)))
        peers = [p for p in me.get("peers", []) if _finite(p.get("value"))]
        spread = [s for s in me.get("spread", []) if _finite(s.get("value"))]
        first = (f"Model error: on {name} against {row['reference']} the finest runs score {vals or 'nothing yet'} "
                 f"(threshold {'≤' if row['sense'] == 'max' else '≥'} {_fmt(row['threshold'])})")
        if peers:
            first += "; the published " + ", ".join(f"{p['label']} scores {_fmt(p['value'])}" for p in peers)
        if spread:
            first += (f"; the reference itself is known only to within {_fmt(max(s['value'] for s in spread), 2)} "
                      f"on this metric ({', '.join(s['label'] for s in spread)})")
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
    return " ".join(html.escape(p) for p in parts)


def discretisation_table(record: dict) -> str:
    disc = record.get("discretisation") or {}
    rows = []
    for s in ("sph", "foam"):
        d = disc.get(s) or {}
        for r in d.get("runs", []):
            rows.append(f"<tr><td>{SOLVER_NAME[s]}</td><td>{r['res']}</td><td>{_fmt(r['dx'])}</td><td>{_fmt(r['size'])}</td>"
                        f"<td>{_fmt(r['wall_time_s'])}</td><td>{_fmt(r['difference_to_finest'])}</td><td>{_fmt(r['error'])}</td></tr>")
    if not rows:
        return "<p>No finished runs.</p>"
    notes = "".join(
        f"<li>{SOLVER_NAME[s]}: {html.escape(str(d.get('quantity')))} ({html.escape(d.get('norm', ''))}); reference: "
        f"{html.escape(str(d.get('reference')))}; observed order {_fmt(d.get('order'), 2)}"
        + (f" ({html.escape(d['note'])})" if d.get("note") else "") + "</li>"
        for s, d in disc.items() if d.get("runs"))
    return ("<table><tr><th>solver</th><th>res</th><th>dx (m)</th><th>particles/cells</th><th>wall time (s)</th>"
            "<th>distance to the finest run</th><th>discretisation error (Richardson)</th></tr>" + "".join(rows)
            + f"</table><ul class='small'>{notes}</ul>")


def peers_table(record: dict) -> str:
    """Every method on a metric with published peers: the runs, the peers and the reference's spread."""
    out = []
    for m in record["summary"]:
        if not m.get("peers"):
            continue
        rows = [f"<tr><td>{html.escape(p['label'])}</td><td>published numerical ({html.escape(p.get('source', ''))})</td>"
                f"<td>{_fmt(p.get('value'))}</td></tr>" for p in m["peers"]]
        for r in record["runs"]:
            v = r["metrics"].get(m["name"])
            rows.append(f"<tr><td>{SOLVER_NAME[r['solver']]} {r['res']}</td><td>this project, {_fmt(r['size'])} "
                        f"{'particles' if r['solver'] == 'sph' else 'cells'}</td><td>{_fmt(v)}</td></tr>")
        rows += [f"<tr><td>{html.escape(s['label'])}</td><td>the reference's spread ({html.escape(s.get('source', ''))})</td>"
                 f"<td>{_fmt(s.get('value'))}</td></tr>" for s in m.get("spread", [])]
        out.append(f"<h3>{m['name']}: every method on one metric</h3><p class='small'>Against {html.escape(m['reference'])}; "
                   f"threshold {'≤' if m['sense'] == 'max' else '≥'} {_fmt(m['threshold'])}: {html.escape(m['source'])}</p>"
                   "<table><tr><th>method</th><th>what</th><th>value</th></tr>" + "".join(rows) + "</table>")
    return "".join(out)


def benchmark_page(record: dict, bench: dict, figures: list[Path], out_path, figure_dir_name,
                   extra_html: str = "") -> None:
    """One benchmark's page; ``extra_html`` (a benchmark's own tables) goes after the figures."""
    notes = record.get("available", {}).get("notes", [])
    note_html = "".join(f'<p class="note">{html.escape(n)}</p>' for n in notes)
    run_rows = "".join(
        f"<tr><td>{SOLVER_NAME[r['solver']]}</td><td>{r['res']}</td><td>{_fmt(r['dx'])}</td><td>{_fmt(r['size'])}</td>"
        f"<td>{_fmt(r['wall_time_s'])}</td><td>{_fmt(r['max_rss_mb'])}</td><td>{html.escape(str(r['status']))}</td>"
        + "".join(f"<td>{_fmt(r['metrics'].get(m['name']))}</td>" for m in bench["metrics"]) + "</tr>"
        for r in record["runs"])
    metric_heads = "".join(f"<th>{_wrap(m['name'])}</th>" for m in bench["metrics"])
    sources = "".join(f"<li><b>{m['name']}</b> ({m['kind']}): {html.escape(m['source'])}</li>" for m in bench["metrics"])
    figs = "".join(f'<p><img src="{figure_dir_name}/{f.name}" alt="{f.stem}"></p>' for f in figures)
    foam_case = record.get("foam_case")
    text = f"""<!doctype html><html><head><meta charset="utf-8"><title>{record['benchmark']}</title><style>{CSS}</style></head><body>
<p class="nav"><a href="index.html">&larr; index</a></p>
<h1>{html.escape(record['title'])}</h1>
<p class="lead">{lead_sentences(record)}</p>
<p>{html.escape(record.get('description', ''))}</p>{note_html}
<h2>Summary (finest run of each solver)</h2>
<table>{SUMMARY_HEAD}{summary_rows(record)}</table>
<p class="small">The change of each metric against the stored baseline is on the <a href="index.html">index</a>.</p>
{peers_table(record)}
<h2>Discretisation error</h2>
<p class="small">Each run's distance to the converged solution of the same solver: with three resolutions by
generalised Richardson extrapolation (d_i = C (dx_i^p - dx_f^p) for the distances d_i of the coarser runs to the
finest, error C dx_i^p), else against the finest run without an order. No order is computed from an error against
theory or experiment.</p>
{discretisation_table(record)}
<h2>Runs</h2>
<table><tr><th>solver</th><th>res</th><th>dx (m)</th><th>particles/cells</th><th>wall time (s)</th><th>max RSS (MB)</th><th>status</th>{metric_heads}</tr>{run_rows}</table>
<h2>Figures</h2>{figs or '<p>No figures: no run produced data.</p>'}
{extra_html}
<h2>Thresholds and their sources</h2><ul>{sources}</ul>
<h2>What made these results</h2>
<p>SPH scene: <code>{html.escape(bench['sph']['scene'])}</code> (resolved scene of the finest run below).
OpenFOAM case: <code>foam_cases/{html.escape(str(foam_case))}</code>.</p>
<details><summary>resolved SPH scene</summary><pre>{html.escape(json.dumps(record.get('scene'), indent=1))}</pre></details>
<details><summary>OpenFOAM run record</summary><pre>{html.escape(json.dumps(record.get('foam_info'), indent=1))}</pre></details>
{_versions_html(record.get('versions', {}))}
</body></html>"""
    Path(out_path).write_text(text)


def _percent(rel) -> str:
    return f"{100 * rel:+.2f} %" if _finite(rel) else ""


def baseline_section(profile: str, summary: dict | None, baseline: dict | None, rows: list[dict]) -> str:
    """What changed against validation/baselines/<profile>.json, and how to refresh it."""
    refresh = f"python -m validation.baseline refresh {profile}"
    if summary is None:
        return ""
    if baseline is None:
        return (f"<p class='note'>No baseline for profile <b>{html.escape(profile)}</b> "
                f"(<code>validation/baselines/{html.escape(profile)}.json</code>): the change of each metric is not shown. "
                f"Create it from this run with <code>{refresh}</code> (or <code>make baseline PROFILE={html.escape(profile)}</code>) "
                "and commit it.</p>")
    counts = {s: sum(r["status"] == s for r in rows) for s in ("regression", "fixed", "changed", "unchanged", "new", "gone")}
    listed = [r for r in rows if r["status"] in ("regression", "fixed", "changed", "new", "gone")]
    body = "".join(
        f"<tr class='{r['status']}'><td>{r['status']}</td><td>{_wrap(r['benchmark'])}</td><td>{_wrap(r['metric'])}</td>"
        f"<td>{SOLVER_NAME.get(r['solver'], r['solver'])}</td><td>{_fmt(r['baseline'])}</td><td>{_fmt(r['value'])}</td>"
        f"<td>{_percent(r['relative_change'])}</td>"
        f"<td>{'' if r['threshold'] is None else ('≤ ' if r['sense'] == 'max' else '≥ ') + _fmt(r['threshold'])}</td></tr>"
        for r in listed)
    table = ("<table><tr><th>status</th><th>benchmark</th><th>metric</th><th>solver</th><th>baseline</th><th>this run</th>"
             "<th>change</th><th>threshold</th></tr>" + body + "</table>") if listed else "<p>Every metric as in the baseline.</p>"
    verdict = (f"<p class='regression'>{counts['regression']} metric(s) passed in the baseline and do not pass now: "
               "CI's smoke run fails on this.</p>" if counts["regression"] else "")
    return (f"<h2>Change against the baseline</h2><p>Baseline <code>validation/baselines/{html.escape(profile)}.json</code>: "
            f"commit {html.escape(str(baseline.get('git_commit')))}, {html.escape(str(baseline.get('created')))}; this run: commit "
            f"{html.escape(str(summary.get('git_commit')))} (<code>results/{html.escape(profile)}/summary.json</code>). "
            + ", ".join(f"{v} {k}" for k, v in counts.items())
            + f". Refresh it from this run with <code>{refresh}</code> and commit it with the change that moved the numbers.</p>"
            + verdict + table)


def index_page(records: list[dict], skipped: dict, disabled: list[str], profile: str, vers: dict, out_path,
               studies=(), summary: dict | None = None, baseline: dict | None = None, overview: str | None = None) -> None:
    """The index; ``studies``: dicts with "title", "page" (a link beside the index) and "summary" (lines);
    ``summary``, ``baseline``: this run's summary.json and the stored baseline (validation.baseline);
    ``overview``: the discretisation-against-cost figure, relative to the index."""
    from validation import baseline as B

    rows_diff = B.diff(summary, baseline) if summary is not None and baseline is not None else []
    changes = {r["key"]: r for r in rows_diff}
    rows = "\n".join(summary_rows(r, link=True, changes=changes) for r in records)
    studies_html = "".join(
        f'<li><a href="{html.escape(s["page"])}">{html.escape(s["title"])}</a>'
        + "<ul>" + "".join(f"<li>{html.escape(line)}</li>" for line in s.get("summary", [])) + "</ul></li>"
        for s in studies)
    skipped_html = "".join(f"<li><b>{b}</b>: {html.escape('; '.join(n))}</li>" for b, n in skipped.items())
    partial = "".join(
        f"<li><b>{r['benchmark']}</b>: {html.escape('; '.join(r['available']['notes']))}</li>"
        for r in records if r.get("available", {}).get("notes"))
    total = sum((x["wall_time_s"] or 0.0) for r in records for x in r["runs"] if x["wall_time_s"] is not None)
    figure = (f'<p><img src="{html.escape(overview)}" alt="discretisation error against cost"></p>' if overview else "")
    text = f"""<!doctype html><html><head><meta charset="utf-8"><title>SPH-LES validation</title><style>{CSS}</style></head><body>
<h1>SPH-LES validation report</h1>
{figure}
<p>Profile <b>{html.escape(profile)}</b>. Every benchmark is run with SPH and with its OpenFOAM twin at several
resolutions. Two errors are kept apart: the <b>discretisation error</b> (figure above, and each page's trade plot),
each run's distance to the converged solution of the same solver, and the <b>model error</b> (the table), the finest
run of each solver against theory, experiment or the other solver, beside the reference's own spread and the
published methods where there are any. Total solver wall time of this profile: {total:.0f} s.
<span class="screen-only">Hover a metric for the source of its threshold (each benchmark's page lists them).</span>
{'Under each value its change against the baseline.' if changes else ''}</p>
<table>{SUMMARY_HEAD}{rows}</table>
{baseline_section(profile, summary, baseline, rows_diff)}
{'<h2>Studies</h2><ul>' + studies_html + '</ul>' if studies_html else ''}
{'<h2>Run only in part</h2><ul>' + partial + '</ul>' if partial else ''}
{'<h2>Skipped (not implemented yet)</h2><ul class="note">' + skipped_html + '</ul>' if skipped_html else ''}
{'<h2>Disabled in this profile</h2><p>' + ', '.join(disabled) + '</p>' if disabled else ''}
<h2>Versions</h2>{_versions_html(vers)}
</body></html>"""
    Path(out_path).write_text(text)


# ------------------------------------------------------------------ pdf

def _body(page: Path) -> str:
    text = Path(page).read_text()
    m = re.search(r"<body[^>]*>(.*)</body>", text, re.S)
    return m.group(1) if m else text


def pdf_html(pages) -> str:
    """The report's own pages (index first) as one HTML document for print: each page's body in a
    section of its own, and a link to another of the pages turned into a link inside the document.
    The pages lie in one folder, so their figures' relative paths hold."""
    pages = [Path(p) for p in pages]
    names = {p.name for p in pages}

    def local(m):
        target = m.group(2)
        return f'{m.group(1)}"#page-{Path(target).stem}"' if target in names else m.group(0)

    sections = "".join(
        f'<section class="report-page" id="page-{p.stem}">'
        + re.sub(r'(href=)["\']([^"\'#]+)["\']', local, _body(p)) + "</section>"
        for p in pages)
    return (f'<!doctype html><html><head><meta charset="utf-8"><title>SPH-LES validation report</title>'
            f"<style>{CSS}</style></head><body>{sections}</body></html>")


def write_pdf(pages, out_path) -> int:
    """The PDF: the report's HTML pages (index, every benchmark, the studies), in that order, typeset
    by WeasyPrint with the print stylesheet (PRINT_CSS); returns the number of PDF pages."""
    import weasyprint

    pages = [Path(p) for p in pages]
    document = weasyprint.HTML(string=pdf_html(pages), base_url=str(pages[0].parent.resolve())).render()
    document.write_pdf(out_path)
    return len(document.pages)
