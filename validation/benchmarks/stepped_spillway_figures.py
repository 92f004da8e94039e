"""The stepped_spillway page: figures, the animation and the regime / cavity tables.

Everything here reads the runs the workflow already made (``validation.scoring.compare.Run``:
gridded fields, the SPH run folders with their snapshots and ledgers) and the numbers of
``validation.benchmarks.stepped_spillway``; nothing is run again.  ``page(record, bench, runs,
fig_dir)`` returns (figures, html) for ``validation.report.pages.benchmark_page``.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from sph.output import snapshots as run_snapshots  # noqa: E402
from validation import metrics as M  # noqa: E402
from validation.benchmarks import stepped_spillway as SS  # noqa: E402
from validation.report.tables import html_table  # noqa: E402

from validation.report import style  # noqa: E402
from validation.vocabulary import SOLVER_NAME as NAME  # noqa: E402

# the report's palette (validation/report/style.py): SPH blue, OpenFOAM orange, a variant of the twin green
COLOUR = {**style.SOLVER_COLOUR, "variant": style.OTHER[0]}
WATER, AIR = style.PHASE_COLOUR["water"], style.PHASE_COLOUR["air"]


def _ok(runs, solver):
    return sorted([r for r in runs if r.solver == solver and r.ok and "time" in r.fields.dims],
                  key=lambda r: -r.dx)


def _shade(runs, r):
    """Lighter for coarser runs of the same solver; a variant full."""
    mine = _ok(runs, r.solver)
    return 0.35 + 0.65 * (mine.index(r) + 1) / len(mine) if r in mine else 1.0


def _label(r):
    if r.res.startswith("v_"):
        return f"{NAME[r.solver]} {r.info.get('label', r.res)} ({r.dx * 1000:g} mm)"
    return f"{NAME[r.solver]} {r.res} ({r.dx * 1000:g} mm)"


def _colour(r):
    return COLOUR["variant"] if r.res.startswith("v_") else COLOUR[r.solver]


def _curves(runs, variants):
    """Every run to draw: SPH and the twin, coarse to fine, then the twin's variants."""
    return _ok(runs, "sph") + _ok(runs, "foam") + [v for v in variants if v.ok and "time" in v.fields.dims]


def _steps(ax, geom, **kw):
    e = geom["edges"]
    pts = [[-0.02, e[0][1] + 0.02 * math.tan(geom["theta"])], list(e[0])]
    for k in range(1, len(e)):
        pts += [[e[k - 1][0], e[k][1]], list(e[k])]
    pts += [[geom["outlet_x"], 0.0]]
    pts = np.array(pts)
    ax.plot(pts[:, 0], pts[:, 1], color="k", lw=1.0, **kw)


def fig_flux(runs, bench, path) -> Path | None:
    """Item 3: the water fluxes in and out over 5-pass windows ending at each snapshot, per SPH
    resolution, with the limit a window's imbalance must pass to be out of balance (1 % and
    NOISE_K of its own standard deviations, SS.steady_window) and the steady window shaded."""
    sph = [r for r in _ok(runs, "sph") if r.run_dir is not None]
    if not sph:
        return None
    passes = SS.pass_time()
    window = SS.STEADY_WINDOW_PASSES * passes
    books = [(r, SS.ledger(r.run_dir)) for r in sph]
    fluxes = [(r, b, SS.window_fluxes(b["time"], b["water"]["mass_in"], b["water"]["mass_out"], window)) for r, b in books]
    if not any(np.isfinite(np.asarray(f["in"], float)).any() for _, _, f in fluxes):
        return None  # no run as long as one 5-pass window: nothing to draw (the runs table says so)
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for r, book, f in fluxes:
        t, w = book["time"], book["water"]
        a = _shade(runs, r)
        axes[0].plot(t, f["in"], "-", color=COLOUR["sph"], alpha=a, label=f"{_label(r)} in")
        axes[0].plot(t, f["out"], "--", color=COLOUR["sph"], alpha=a, label=f"{_label(r)} out")
        axes[1].plot(t, 100 * f["imbalance"], "-", color=COLOUR["sph"], alpha=a, label=_label(r))
        steady = SS.steady_window(t, w["mass_in"], w["mass_out"], window)
        limit = SS.STEADY_TOLERANCE + SS.NOISE_K * steady["noise"]
        axes[1].plot(t, 100 * limit, ":", color=COLOUR["sph"], alpha=a, lw=1, label=f"{_label(r)} out of balance above")
        t0 = steady["start"]
        if math.isfinite(t0):   # the windows from t0 on: they end from t0 + window
            axes[1].axvspan(t0 + window, t[-1], color=COLOUR["sph"], alpha=0.08 * a)
    rho_q = 1000.0 * SS.regime()["q"]
    axes[0].axhline(rho_q, color="k", ls=":", lw=1, label="rho q of the inflow law")
    axes[0].set_ylabel(f"mean water flux over {window:.2f} s (kg/(m s))")
    axes[1].axhline(100 * SS.STEADY_TOLERANCE, color="k", ls=":", lw=1, label=f"{100 * SS.STEADY_TOLERANCE:g} %")
    axes[1].set_ylabel("|in - out| / in (%)")
    for ax in axes:
        ax.set_xlabel("t (s), window end")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    axes[1].set_yscale("log")
    fig.suptitle(f"Stepped spillway: flux balance over windows of {SS.STEADY_WINDOW_PASSES:g} passes ({window:.2f} s)\n"
                 f"dotted blue: {100 * SS.STEADY_TOLERANCE:g} % + {SS.NOISE_K:g} standard deviations of a window's own "
                 "noise; shaded: the window ends from which no window is above it", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def fig_surface(runs, bench, start, path, variants=()) -> Path | None:
    """Item 4: the time-mean surface (water fraction 0.5 along the bed normals) over the chute
    and the tail, and the boundary-layer edge (0.99 of the profile's maximum), every run."""
    have = _curves(runs, variants)
    if not have:
        return None
    par = bench.get("parameters", {})
    fig, axes = plt.subplots(3, 1, figsize=(11, 8.5), gridspec_kw={"height_ratios": [2.2, 1, 1]})
    geom = None
    for r in have:
        q = SS.run_quantities(r, par, start)
        s = q["summary"]
        geom, st = s["geometry"], s["stations"]
        a = _shade(runs, r)
        pts = st["origin"] + s["surface"][:, None] * st["normal"]
        axes[0].plot(pts[:, 0], pts[:, 1], color=_colour(r), alpha=a, lw=1.2, label=_label(r))
        axes[1].plot(st["distance"], 1000 * s["surface"], color=_colour(r), alpha=a, lw=1.2)
        axes[2].plot(st["distance"], 1000 * s["boundary_layer"], color=_colour(r), alpha=a, lw=1.2)
    _steps(axes[0], geom)
    e = geom["edges"]
    axes[0].plot([e[0][0], e[-1][0]], [e[0][1], e[-1][1]], "k:", lw=0.8, label="pseudo-bottom")
    axes[0].set_aspect("equal")
    axes[0].set_xlim(-0.02, geom["outlet_x"] + 0.01)
    axes[0].set_ylim(-0.005, 0.25)
    axes[0].set_xlabel("x (m)")
    axes[0].set_ylabel("y (m)")
    axes[0].legend(fontsize=7, ncol=2)
    d = SS.regime()["depth"]
    axes[1].axhline(1000 * d, color="k", ls=":", lw=1, label=f"inflow depth d = {1000 * d:.2f} mm")
    axes[1].set_ylabel("surface height\nnormal to the bed (mm)")
    axes[2].set_ylabel("boundary layer\n(u = 0.99 u_max, mm)")
    for ax in axes[1:]:
        ax.axvline(geom["chute_length"], color="0.5", lw=0.8)
        ax.text(geom["chute_length"], ax.get_ylim()[1], " toe", va="top", fontsize=7)
        for k in range(1, geom["steps"]):
            ax.axvline(k * geom["chute_length"] / geom["steps"], color="0.85", lw=0.8)
        ax.set_xlabel("distance along the pseudo-bottom, then the floor (m)")
        ax.grid(True, alpha=0.3)
    axes[1].legend(fontsize=7)
    fig.suptitle(f"Stepped spillway: time-mean surface and boundary layer, t >= {start:g} s", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def fig_edge_profiles(runs, bench, start, path, variants=()) -> Path | None:
    """Item 4: the time-mean velocity along the pseudo-bottom, normal to it, at each step edge
    (0: the inlet's edge), with each run's surface there (dotted)."""
    have = _curves(runs, variants)
    if not have:
        return None
    par = bench.get("parameters", {})
    n_edges = SS.geometry()["steps"] + 1
    fig, axes = plt.subplots(1, n_edges, figsize=(12, 4), sharey=True)
    for r in have:
        s = SS.run_quantities(r, par, start)["summary"]
        a = _shade(runs, r)
        for k, ax in enumerate(axes):
            ax.plot(s["edge_u_t"][k], 1000 * s["edge_n"], color=_colour(r), alpha=a, lw=1.2,
                    label=_label(r) if k == 0 else None)
            if np.isfinite(s["edge_surface"][k]):
                ax.axhline(1000 * s["edge_surface"][k], color=_colour(r), alpha=a, ls=":", lw=1)
    for k, ax in enumerate(axes):
        ax.set_title(f"edge {k}" + (" (inlet)" if k == 0 else " (toe)" if k == n_edges - 1 else ""), fontsize=9)
        ax.set_xlabel("u along the slope (m/s)")
        ax.set_ylim(0, 60)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("distance normal to the pseudo-bottom (mm)")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="lower center", ncol=4, fontsize=7)
    fig.suptitle(f"Stepped spillway: time-mean velocity profiles at the step edges, t >= {start:g} s "
                 "(dotted: each run's surface)", fontsize=10)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def fig_air(runs, bench, start, path, variants=()) -> Path | None:
    """Item 4: the time-mean air fraction of the finest run of each solver (and of the twin's
    variants), the cavities' vortex centres (psi extreme), and what each cavity holds."""
    fin = [m[-1] for m in (_ok(runs, "sph"), _ok(runs, "foam")) if m]
    fin += [v for v in variants if v.ok and "time" in v.fields.dims]
    if not fin:
        return None
    par = bench.get("parameters", {})
    fig, axes = plt.subplots(len(fin), 1, figsize=(11, 3.4 * len(fin)), squeeze=False)
    for ax, r in zip(axes[:, 0], fin):
        s = SS.run_quantities(r, par, start)["summary"]
        m = s["mean"]
        air = 1.0 - np.clip(m["alpha_water"], 0, 1)
        im = ax.pcolormesh(m["x"], m["y"], air.T, vmin=0, vmax=1, cmap="Blues_r", shading="nearest")
        _steps(ax, s["geometry"])
        for c in s["cavities"]:
            if np.isfinite(c["psi"]):
                ax.plot(*c["centre"], "x", color="k", ms=7)
                ax.annotate(f"psi {c['psi'] * 1000:.1f} l/(s m)\nair {100 * c['air_fraction']:.0f} %",
                            c["centre"], xytext=(6, -4), textcoords="offset points", fontsize=7, color="k",
                            va="top", bbox=dict(fc="white", alpha=0.75, lw=0, pad=1))
        ax.set_aspect("equal")
        ax.set_xlim(-0.01, s["geometry"]["outlet_x"])
        ax.set_ylim(0, 0.25)
        ax.set_title(f"{_label(r)}: time-mean air fraction, t in [{m['window'][0]:.2f}, {m['window'][1]:.2f}] s "
                     f"({m['samples']} samples); x: cavity vortex centres", fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        fig.colorbar(im, ax=ax, fraction=0.02, pad=0.01, label="time-mean air fraction (–)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def animation(run_dir, path, frames: int = 80, fps: int = 10) -> Path | None:
    """Item 5: the particles of one SPH run, water and air in two colours, as a GIF (every
    snapshot up to ``frames`` of them, evenly picked; the title says the time)."""
    import xarray as xr
    from PIL import Image

    paths = run_snapshots(run_dir)
    if not paths:
        return None
    pick = paths if len(paths) <= frames else [paths[i] for i in np.linspace(0, len(paths) - 1, frames).astype(int)]
    geom = SS.geometry()
    images = []
    fig, ax = plt.subplots(figsize=(11, 3.0), dpi=90)
    for p in pick:
        with xr.open_dataset(p) as s:
            x, y, ph, t = s["x"].values, s["y"].values, s["phase"].values, float(s.attrs["time"])
            kind = s["kind"].values if "kind" in s else np.zeros_like(ph)
        ax.clear()
        fluid = kind == 0
        size = 2.5   # points^2: particles of 4-6 mm on a 1 m wide frame of 990 px
        ax.scatter(x[fluid & (ph != 0)], y[fluid & (ph != 0)], s=size, c=AIR, lw=0)
        ax.scatter(x[fluid & (ph == 0)], y[fluid & (ph == 0)], s=size, c=WATER, lw=0)
        _steps(ax, geom)
        ax.set_aspect("equal")
        ax.set_xlim(-0.04, geom["outlet_x"] + 0.01)
        ax.set_ylim(-0.005, 0.26)
        ax.set_axis_off()
        ax.set_title(f"stepped spillway, SPH particles: water (blue), air (grey), t = {t:.2f} s", fontsize=9)
        fig.tight_layout()
        fig.canvas.draw()
        images.append(Image.fromarray(np.asarray(fig.canvas.buffer_rgba())[..., :3]).convert("P", palette=Image.ADAPTIVE, colors=16))
    plt.close(fig)
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0, optimize=True)
    strip(images, Path(path).with_name("animation_strip.png"))
    return Path(path)


def strip(images, path, n: int = 6, columns: int = 2) -> Path | None:
    """The animation for print: ``n`` frames evenly picked, in a grid ``columns`` wide (PDF)."""
    from PIL import Image

    if not images:
        return None
    pick = [images[i] for i in sorted(set(np.linspace(0, len(images) - 1, min(n, len(images))).astype(int)))]
    w, h = pick[0].size
    rows = -(-len(pick) // columns)
    sheet = Image.new("RGB", (w * min(columns, len(pick)), h * rows), "white")
    for k, im in enumerate(pick):
        sheet.paste(im.convert("RGB"), ((k % columns) * w, (k // columns) * h))
    sheet.save(path)
    return Path(path)



def _fmt(v, digits=3):
    if v is None:
        return "-"
    try:
        v = float(v)
    except (TypeError, ValueError):
        return str(v)               # html_table escapes every cell
    return "-" if not math.isfinite(v) else f"{v:.{digits}g}"


def _pm(value, noise) -> str:
    """'value ± noise' (noise one standard deviation), or the value alone where it has none."""
    if noise is None or not math.isfinite(noise):
        return _fmt(value)
    return f"{_fmt(value)} ± {_fmt(noise)}"


def _with_band(value, band) -> str:
    """'value [lo, hi]' where a band is known."""
    if not band or not all(b is not None and math.isfinite(b) for b in band) or band[0] == band[1] == value:
        return _fmt(value)
    return f"{_fmt(value)} [{_fmt(band[0])}, {_fmt(band[1])}]"


def section(runs, bench, start, animation_name=None, variants=()) -> str:
    """The regime numbers, every run's window and flux balance and the cavities, as HTML."""
    g = SS.regime()
    regime = html_table(["quantity", "value"], [
        ["q (m2/s)", _fmt(g["q"])], ["mean / surface velocity (m/s)", f"{_fmt(g['mean_velocity'])} / {_fmt(g['surface_velocity'])}"],
        ["Froude", _fmt(g["froude"])], ["d_c / h (skimming above 1.11 Chanson, 0.8 Rajaratnam)", _fmt(g["dc_over_h"])],
        ["F* = q / sqrt(g sin theta k^3)", _fmt(g["F_star"])],
        ["inception length, Chanson 1994 / Hunt & Kadavy 2010 (m)",
         f"{_fmt(g['inception_length_chanson'])} / {_fmt(g['inception_length_hunt_kadavy'])} (chute {_fmt(g['chute_length'])})"],
        ["one pass over chute and tail (s)", _fmt(g["pass_time"])],
    ])
    par = bench.get("parameters", {})
    rows, cav_rows = [], []
    for r in _curves(runs, variants):
        q = SS.run_quantities(r, par, start)
        s = q["summary"]
        rows.append([_label(r), f"{_fmt(q['window'][0])}-{_fmt(q['window'][1])}", _fmt(q["window_passes"]),
                     _with_band(q.get("steady_start"), q.get("steady_start_band")),
                     _pm(q.get("steady_passes"), q.get("steady_passes_noise")),
                     _pm(100 * q.get("flux_imbalance", float("nan")), 100 * q.get("flux_imbalance_noise", float("nan"))),
                     _fmt(q.get("mass_residual"))])
        for c in s["cavities"]:
            cav_rows.append([_label(r), c["step"], f"({_fmt(c['centre'][0])}, {_fmt(c['centre'][1])})",
                             _fmt(1000 * c["psi"]), _fmt(100 * c["air_fraction"]), _fmt(1e4 * c["air_area"])])
    vs_rows = []
    sph = _ok(runs, "sph")
    twins = ([_ok(runs, "foam")[-1]] if _ok(runs, "foam") else []) + [v for v in variants if v.ok and "time" in v.fields.dims]
    L = par.get("L", 0.05)
    for s_run in sph:
        a = SS.run_quantities(s_run, par, start)["summary"]
        for t_run in twins:
            b = SS.run_quantities(t_run, par, start)["summary"]
            vs_rows.append([_label(s_run), _label(t_run), _fmt(SS.surface_difference(a, b, L)),
                            _fmt(SS.edge_profile_difference(a, b))])
    if len(twins) == 2:   # the twin's two models against each other: how much the model matters
        a, b = (SS.run_quantities(t, par, start)["summary"] for t in twins)
        vs_rows.append([_label(twins[1]), _label(twins[0]), _fmt(SS.surface_difference(b, a, L)),
                        _fmt(SS.edge_profile_difference(b, a))])
    vs_table = html_table(["run", "against", "surface, mean |difference| / step height",
                       "velocity at step edges 1-4, relative L2"], vs_rows)
    runs_table = html_table(["run", "window (s)", "passes in it", "steady from (s) [band]", "steady passes ± noise",
                         "|in - out| / in over the window ± noise (%)", "mass residual (relative, worst phase)"], rows)
    cav_table = html_table(["run", "cavity", "vortex centre (m)", "psi at the centre (l/(s m))", "air fraction (%)",
                        "air held (cm2 per m)"], cav_rows)
    strip_name = animation_name.rsplit("/", 1)[0] + "/animation_strip.png" if animation_name else None
    anim = (f'<h2>Animation</h2><figure class="screen-only"><img src="{animation_name}" alt="animation of the particles">'
            '<figcaption>The finest SPH run, every snapshot (0.05 s apart), at 10 frames per second: water blue, air '
            'grey.</figcaption></figure>'
            f'<figure class="print-only"><img src="{strip_name}" alt="frames of the animation">'
            '<figcaption>The finest SPH run: six frames of the animation, evenly spaced in time (left to right, '
            'top to bottom); water blue, air grey.</figcaption></figure>'
            if animation_name else "")
    return f"""<h2>Flow regime</h2>{regime}
<h2>SPH against the twin's RANS and LES runs</h2>{vs_table}
<p class="small">Every SPH resolution against the finest RANS twin and the twin's variants (the metrics above
use the RANS twin); the last row compares the twin's two models with each other.</p>
<h2>Windows and balances</h2>{runs_table}
<p class="small">Steady from: the first time after which no window of {SS.STEADY_WINDOW_PASSES:g} passes is out of
balance, |in - out| / in over {100 * SS.STEADY_TOLERANCE:g} % by more than {SS.NOISE_K:g} standard deviations of the
window's own noise (the scatter of the water held over the run's windows; SPH ledgers); the band: the start with the
limit one standard deviation higher and lower. ± noise: one standard deviation (a value within
{M.NOISE_BAND:g} of them of its threshold is within noise: round-off decides it). OpenFOAM: in - out from the change
of the case's water volume over the window, its noise from that volume's scatter about its line.</p>
<h2>Step cavities</h2>{cav_table}
<p class="small">psi: the stream function of the time-mean flow, integrated up from the tread; its extreme in a
cavity is the discharge that recirculates there (negative: clockwise). Air held: cavity area times its mean air
fraction.</p>{anim}"""


def page(record, bench, runs, fig_dir, variants=()) -> tuple[list[Path], str]:
    """(figures, extra HTML) of the stepped_spillway page; ``variants``: the twin's other models
    (``validation.scoring.compare.load_variants``)."""
    fig_dir = Path(fig_dir)
    start = float(bench.get("statistics", {}).get("start", 0.0))
    figures = []
    for make in (lambda: fig_flux(runs, bench, fig_dir / "flux_balance.png"),
                 lambda: fig_surface(runs, bench, start, fig_dir / "surface.png", variants),
                 lambda: fig_edge_profiles(runs, bench, start, fig_dir / "edge_profiles.png", variants),
                 lambda: fig_air(runs, bench, start, fig_dir / "air_fraction.png", variants)):
        f = make()
        if f is not None:
            figures.append(f)
    anim = None
    sph = [r for r in _ok(runs, "sph") if r.run_dir is not None]
    if sph:
        anim = animation(sph[-1].run_dir, fig_dir / "animation.gif")
    return figures, section(runs, bench, start, f"{fig_dir.name}/{anim.name}" if anim else None, variants)
