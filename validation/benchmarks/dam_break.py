"""Dam-break study: wall treatments, free-surface outlines, trapped air (issue 5).

The generic workflow stages (sph_run ... report_page) compare each scene at
its profile's resolutions with the experiment and the interFoam twin.  This
module adds what is specific to the paper's claims, from in-process runs at
one resolution:

- the three wall treatments (``wall_layer``, the paper's; ``free_slip`` with
  large artificial viscosity; ``repulsive``) on one front figure against the
  Koshizuka et al. (1995) band, with the front errors up to T = 2.7 (Z = 3);
- the water-column height at the left wall over time;
- free-surface outlines at t = 0.1 ... 0.8 s beside the VOF alpha = 0.5 contour;
- the obstacle case water-only and with air: air particles against the VOF
  region alpha < 0.5 that lies below water (trapped air), over time.

Command (the workflow's rule ``dam_break_study`` runs it):

    python -m validation.benchmarks.dam_break study --out DIR --spacing 0.00365 \
        [--foam-dam-break fields.nc] [--foam-obstacle fields.nc]

writes DIR/study.json, DIR/figures/*.png and DIR/dam_break_study.html.

The runs and their fronts are ``validation.benchmarks.dam_break_front``'s; the
study page also shows the stability table (``dam_break_stability``), the gate
study (``dam_break_gate``) and the real-air rows (``air_robustness``).
"""
from __future__ import annotations

import argparse
import html
import json
import math
from pathlib import Path

import numpy as np

from validation.benchmarks import air_robustness as A
from validation.benchmarks import dam_break_stability as DS
from validation.benchmarks.dam_break_front import (
    L,
    REFERENCE,
    T_MAX,
    experiment_band,
    front_errors,
    read_table,
    run_case,
    scaling,
)
from validation.report.tables import stylesheet

OUTLINE_TIMES = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8)
# published numerical fronts of the same geometry (reference_data README), drawn beside the runs
PEERS = {
    "MPS (Koshizuka & Oka 1996)": "koshizuka_oka_1996_MPS_numerical_surge_front.csv",
    "SOLA-VOF (Hirt & Nichols 1981)": "hirt_nichols_1981_SOLAVOF_numerical_surge_front.csv",
}
TREATMENTS = {
    "wall_layer": [],
    # the paper's foil: slip walls with large artificial viscosity; alpha = 0.1 is
    # ten times the 0.01 usual for dam breaks (Crespo et al. 2015, DualSPHysics)
    "free_slip": ["walls.treatment=free_slip", "physics.artificial_viscosity={alpha: 0.1}"],
    "repulsive": ["walls.treatment=repulsive"],
}


# --------------------------------------------------------------------- figures
def _foam(path):
    if not path or not Path(path).exists():
        return None
    import xarray as xr

    return xr.open_dataset(path)


def _alpha(foam, t):
    if foam is None or "alpha_water" not in foam or float(foam["time"].max()) < t - 1e-6:
        return None
    a = foam["alpha_water"].sel(time=t, method="nearest")
    return a.mean("z") if "z" in a.dims else a


def treatment_colour(label: str, i: int = 0):
    """One colour per wall treatment in every study figure: wall_layer (the scene's default) SPH blue, the
    others SPH variants in the palette's others after the published methods' two (never OpenFOAM orange)."""
    from validation.report import style

    order = ("wall_layer", "free_slip", "repulsive")
    k = next((i for i, name in enumerate(order) if label.startswith(name)), None)
    if k == 0:
        return style.SOLVER_COLOUR["sph"]
    others = style.OTHER[2:]
    if k is not None:
        return others[(k - 1) % len(others)]
    return style.SOLVER_COLOUR["sph"] if i == 0 else others[(i - 1) % len(others)]  # other runs: the i-th of its figure


def fig_fronts(runs: dict, foam, path, reference=REFERENCE):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from validation import surface

    tf, lf = scaling()
    Te, lo, hi = experiment_band(reference)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.5))
    ax.fill_between(Te, lo, hi, color="0.75", label="Koshizuka et al. (1995), two digitisations")
    ax.plot(Te, 0.5 * (lo + hi), "ks", ms=4)
    from validation.report import style

    for (label, name), colour in zip(PEERS.items(), style.OTHER[:2]):  # published numerical fronts
        curve = Path(reference) / name
        if curve.exists():
            data = read_table(curve)
            ax.plot(data[:, 0], data[:, 1], "-.", color=colour, lw=1.2, label=label)
    for i, (label, r) in enumerate(runs.items()):
        c = treatment_colour(label, i)
        ax.plot(r["t"] * tf, r["front_x"] * lf, color=c,
                label=f"SPH {label}" + ("" if r["status"] == "stable" else " (blew up)"))
        bx.plot(r["t"] * tf, r["column_height"] / L, color=c, label=f"SPH {label}")
    if foam is not None:
        a = foam["alpha_water"]
        fx = surface.front_position(a)
        ax.plot(foam["time"].values * tf, fx.values * lf, "--", color=style.SOLVER_COLOUR["foam"], label="OpenFOAM interFoam")
        bx.plot(foam["time"].values * tf, surface.column_height(a).values / L, "--", color=style.SOLVER_COLOUR["foam"],
                label="OpenFOAM interFoam")
    ax.axvline(T_MAX, color="0.5", lw=0.8, ls=":")
    ax.set(xlabel="T = t sqrt(2g/L)", ylabel="Z = x_front / L", xlim=(0, 3.5), ylim=(0.9, 4.1),
           title="surge front: three wall treatments")
    bx.set(xlabel="T = t sqrt(2g/L)", ylabel="column height at the left wall / L", title="water column height")
    for a_ in (ax, bx):
        a_.grid(True, alpha=0.3)
        a_.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def fig_outlines(runs: dict, foam, path, times=OUTLINE_TIMES, obstacle=False):
    """Particles of each run at the outline times, with the VOF alpha = 0.5 contour; a time that no
    run reached is left out (no empty axes), and with none there is no figure."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from validation import surface

    times = [t for t in times if _alpha(foam, t) is not None
             or any(r["snapshots"].get(round(t, 10)) is not None for r in runs.values())]
    if not times:
        return None
    cols = min(4, len(times))
    rows = math.ceil(len(times) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 3.3 * rows), squeeze=False)
    from validation.report import style

    # the wall treatments are SPH variants, each its colour of fig_fronts (wall_layer SPH blue, never orange)
    for k, t in enumerate(times):
        ax = axes[k // cols][k % cols]
        for i, (label, r) in enumerate(runs.items()):
            c = treatment_colour(label, i)
            s = r["snapshots"].get(round(t, 10))
            if s is None:
                continue
            water = s["phase"] == 0
            ax.scatter(s["x"][water], s["y"][water], s=0.6, color=c, label=f"SPH {label}")
            if (~water).any():
                ax.scatter(s["x"][~water], s["y"][~water], s=0.6, color=style.PHASE_COLOUR["air"], label=f"SPH air ({label})")
        a = _alpha(foam, t)
        if a is not None:
            cc = surface.contour(a)
            if len(cc):
                ax.plot(cc[:, 0], cc[:, 1], ".", color=style.SOLVER_COLOUR["foam"], ms=0.8, label="OpenFOAM VOF alpha = 0.5")
        if obstacle:
            ax.add_patch(plt.Rectangle((0.292, 0.0), 0.024, 0.048, color="k"))
        ax.set(xlim=(0, 0.584), ylim=(0, 0.584 if obstacle else 0.4), aspect="equal", title=f"t = {t:g} s")
        if k == 0:
            ax.legend(fontsize=6, markerscale=6, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def trapped_air(run: dict, foam, times=(0.3, 0.4, 0.5, 0.6, 0.7, 0.8)) -> list[dict]:
    """Per time: area of SPH air particles below water, and of VOF alpha < 0.5 below alpha > 0.5.

    "Below water": a point whose column (same x) has water above it.  SPH
    air area = number of such air particles x r0^2; VOF = cells with
    alpha < 0.5 under a cell with alpha >= 0.5 in the same column.
    """
    out = []
    r0 = run["spacing"]
    for t in times:
        row = {"t": t, "sph_trapped_air_area_m2": float("nan"), "vof_trapped_air_area_m2": float("nan")}
        s = run["snapshots"].get(round(t, 10))
        if s is not None:
            water = s["phase"] == 0
            xb = np.floor(s["x"] / r0).astype(int)
            top = {}
            for xi, yi in zip(xb[water], s["y"][water]):
                top[xi] = max(top.get(xi, -1.0), yi)
            air = ~water
            under = [yi < top.get(xi, -1.0) for xi, yi in zip(xb[air], s["y"][air])]
            row["sph_trapped_air_area_m2"] = float(np.sum(under) * r0 * r0)
        a = _alpha(foam, t)
        if a is not None:
            A = np.nan_to_num(a.transpose("x", "y").values, nan=1.0)  # the obstacle is solid, not air
            wet = A >= 0.5
            above_wet = np.flip(np.maximum.accumulate(np.flip(wet, axis=1), axis=1), axis=1)
            trapped = (~wet) & np.roll(above_wet, -1, axis=1)
            trapped[:, -1] = False
            dx = float(a["x"][1] - a["x"][0])
            dy = float(a["y"][1] - a["y"][0])
            row["vof_trapped_air_area_m2"] = float(trapped.sum() * dx * dy)
        if s is not None or a is not None:   # a time neither solver reached is no row
            out.append(row)
    return out


# the study tables' headings in words (never the record's keys)
HEADINGS = {
    "treatment": "wall treatment", "max_excess_over_L": "largest distance outside the band / L",
    "rms_excess_over_L": "RMS distance outside the band / L", "max_rel_error": "largest relative error",
    "rms_rel_error": "RMS relative error", "T_at_Z3": "T at Z = 3", "T_at_Z3_experiment": "T at Z = 3, experiment",
    "inside_band": "inside the band", "run": "run", "status": "status", "message": "message",
    "particles": "particles", "steps": "steps", "wall_time_s": "wall time (s)",
    "cost_us_per_particle_step": "cost (µs per particle step)", "mass_exact": "mass exact",
    "t": "t (s)", "sph_trapped_air_area_m2": "SPH trapped air (m² per m)",
    "vof_trapped_air_area_m2": "OpenFOAM VOF trapped air (m² per m)", "release": "release",
    "clear_time_s": "gate clear of the water at (s)", "rms_error_explained": "share of the RMS error explained",
}
FIGURE_TITLES = {
    "fronts_wall_treatments": "Surge fronts of the three wall treatments against the experiment",
    "outlines_dam_break": "Outlines of the wall-layer run beside the OpenFOAM VOF contour",
    "outlines_other_walls": "Outlines with free-slip and repulsive walls beside the OpenFOAM VOF contour",
    "outlines_obstacle": "The obstacle case: outlines and trapped air beside the OpenFOAM VOF contour",
    "gate_fronts": "Release by a lifted gate against the instant release",
    "jet_outlines": "The obstacle's jet: SPH outlines against the finest OpenFOAM VOF",
    "jet_surface_distance": "The obstacle's jet: surface distance against time",
    "jet_tip": "The obstacle's jet: tip height and angles against time",
}


def _table(rows, keys):
    from validation.report.tables import html_table

    return html_table([HEADINGS.get(k, k.replace("_", " ")) for k in keys],
                      [[_fmt(r.get(k)) for k in keys] for r in rows])


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


# the report's one stylesheet, as every other page
CSS = stylesheet()


def write_page(record: dict, figures: list[str], path, stability: dict | None = None, air: dict | None = None):
    """The study page; ``air``: validation.benchmarks.air_robustness's rows (the workflow's air_robustness rule),
    or None where the profile does not run them (the page says how to)."""
    rows = [{"treatment": k, **{q: v for q, v in r.items() if not isinstance(v, list)}}
            for k, r in record["front_errors"].items()]
    runs = [{"run": k, **{q: r[q] for q in ("status", "message", "particles", "steps", "wall_time_s",
                                             "cost_us_per_particle_step", "mass_exact")}}
            for k, r in record["runs"].items()]
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>dam-break study</title><style>{CSS}</style></head><body>",
             "<p class='nav'><a href='index.html'>&larr; index</a></p><h1>Dam breaks: wall treatments, outlines, trapped air</h1>",
             f"<p>In-process runs at r0 = {record['spacing']:g} m, the obstacle cases at "
             f"{record.get('obstacle_spacing', record['spacing']):g} m (validation/benchmarks/dam_break.py). Front errors against the band "
             f"of the two digitisations of Koshizuka et al. (1995), 0 &lt; T &le; {T_MAX}; excess = distance outside the band "
             "in units of L; rel = (Z - band middle)/band middle.</p>",
             "<h2>Front errors</h2>", _table(rows, ["treatment", "max_excess_over_L", "rms_excess_over_L", "max_rel_error",
                                                    "rms_rel_error", "T_at_Z3", "T_at_Z3_experiment", "inside_band"]),
             "<h2>Runs</h2>", _table(runs, ["run", "status", "message", "particles", "steps", "wall_time_s",
                                            "cost_us_per_particle_step", "mass_exact"]),
             "<h2>Trapped air (obstacle with air)</h2>",
             _table(record["trapped_air"], ["t", "sph_trapped_air_area_m2", "vof_trapped_air_area_m2"])]
    if record.get("gate"):
        g = record["gate"]
        parts += [f"<h2>Release by a lifted gate</h2><p>The instant release beside the column released by lifting a "
                  f"0.02 m plate at each speed (scene dam_break_gate, r0 = {g['spacing']:g} m, "
                  "validation/benchmarks/dam_break_gate.py); explained = 1 - rms error / the instant release's. The Koshizuka "
                  "gate speed is not reported; laboratory gates move at 0.2-2.5 m/s (Ye et al. 2021).</p>",
                  _table(g["rows"], ["release", "clear_time_s", "rms_rel_error", "max_excess_over_L", "T_at_Z3",
                                     "rms_error_explained", "status", "wall_time_s"])]
    if stability:
        # rendered again from the rows (the stored "html" may predate the report's table macro)
        parts.append("<h2>Stability at the extremes</h2>"
                     + (DS.table_html(stability) if stability.get("rows") else stability.get("html", "")))
    if air:
        parts.append("<h2>Real air (1/1000): two resolutions, two perturbed starts</h2>")
        parts += [f"<p>validation/benchmarks/air_robustness.py, every row to {air['t_end']:g} s: air at 1/1000 as an ideal gas "
                  "(gamma 1.4), with and without particle shifting (physics.shifting); the obstacle case also with "
                  "its air filling the tank; the spillway with its outflow's density: zero_gradient. "
                  + "; ".join(f"{html.escape(k)}: {html.escape(v)}" for k, v in air["headline"].items()) + ".</p>",
                  A.html_table(air["rows"])]
    else:
        parts.append("<p class='small'>Real air (1/1000) at two resolutions and two perturbed starts: not run in this "
                     "profile (hours on one thread): <code>dam_break_study.air_robustness: true</code> "
                     "(the paper profile) or <code>python -m validation.benchmarks.air_robustness run --out DIR</code>.</p>")
    if figures:
        parts.append("<h2>Figures</h2>")
    parts += [f"<figure><img src='{html.escape(f)}' alt='{html.escape(Path(f).stem)}'><figcaption><b>Figure {i}. "
              f"{html.escape(FIGURE_TITLES.get(Path(f).stem, Path(f).stem.replace('_', ' ').capitalize()))}.</b> SPH blue "
              "(other SPH variants in brown, pink, ...; published methods green and purple), OpenFOAM orange, the "
              "experiment black.</figcaption></figure>"
              for i, f in enumerate(figures, 1)]
    parts.append("</body></html>")
    Path(path).write_text("\n".join(parts))


def report_entry(record: dict, stability: dict | None, page: str) -> dict:
    """The study as the report index lists it (``validation.report.pages.index_page``: "studies"); the PDF typesets
    the study's page itself."""
    summary = []
    for k, fe in record["front_errors"].items():
        summary.append(f"front, {k} walls: max excess {_fmt(fe['max_excess_over_L'])} L outside the band, "
                       f"rms rel. error {_fmt(fe['rms_rel_error'])}, T at Z = 3: {_fmt(fe['T_at_Z3'])} (experiment 2.70)")
    for k, r in record["runs"].items():
        if r["status"] != "stable":
            summary.append(f"{k}: {r['message']}")
    for g in (record.get("gate") or {}).get("rows", []):
        summary.append(f"front, {g['release']} release (r0 = {_fmt(record['gate']['spacing'])} m): rms rel. error "
                       f"{_fmt(g['rms_rel_error'])}, T at Z = 3: {_fmt(g['T_at_Z3'])}")
    if stability:
        summary += [f"stability: {k}: {v}" for k, v in stability.get("summary", {}).items()]
    summary += [f"real air (1/1000), {k}: {v}" for k, v in (record.get("air_robustness") or {}).items()]
    return {"title": "Dam-break study: wall treatments, outlines, trapped air, stability", "page": page,
            "summary": summary}


def study(out, spacing, foam_dam_break=None, foam_obstacle=None, t_end=1.0, log=print, obstacle_spacing=None) -> dict:
    """``obstacle_spacing``: r0 of the two obstacle runs (default ``spacing``); the air case costs
    about 4x a water-only run (twice the particles, c0_air = 2 c0_water), so the default profile
    runs it coarser."""
    obstacle_spacing = obstacle_spacing or spacing
    out = Path(out)
    fig_dir = out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    s = [f"particles.spacing={spacing}", f"time.end={t_end}"]
    keep = OUTLINE_TIMES
    runs = {k: run_case("dam_break", s + o, t_end, keep=keep, log=log) for k, o in TREATMENTS.items()}
    so = [f"particles.spacing={obstacle_spacing}", f"time.end={t_end}"]
    obstacle = {"water only": run_case("dam_break_obstacle", so, t_end, keep=keep, log=log),
                "water + air": run_case("dam_break_obstacle_air", so, t_end, keep=keep, log=log)}
    foam_db, foam_ob = _foam(foam_dam_break), _foam(foam_obstacle)
    figures = [f for f in (
        fig_fronts(runs, foam_db, fig_dir / "fronts_wall_treatments.png"),
        fig_outlines({"wall_layer": runs["wall_layer"]}, foam_db, fig_dir / "outlines_dam_break.png"),
        fig_outlines({k: runs[k] for k in ("free_slip", "repulsive")}, foam_db, fig_dir / "outlines_other_walls.png"),
        fig_outlines(obstacle, foam_ob, fig_dir / "outlines_obstacle.png", obstacle=True),
    ) if f is not None]
    record = {
        "spacing": spacing, "obstacle_spacing": obstacle_spacing,
        "front_errors": {k: front_errors(r["t"], r["front_x"]) for k, r in runs.items()},
        "trapped_air": trapped_air(obstacle["water + air"], foam_ob),
        "runs": {**{f"dam_break {k}": r for k, r in runs.items()},
                 **{f"dam_break_obstacle {k}": r for k, r in obstacle.items()}},
    }
    slim = {**record, "runs": {k: {q: v for q, v in r.items() if q != "snapshots"} for k, r in record["runs"].items()}}
    (out / "study.json").write_text(json.dumps(slim, indent=1, default=lambda a: np.asarray(a).tolist()))
    return {"record": slim, "figures": [str(Path("figures") / f.name) for f in figures]}


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m validation.benchmarks.dam_break", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    st = sub.add_parser("study", help="wall treatments, outlines and trapped air at one resolution")
    st.add_argument("--out", required=True)
    st.add_argument("--spacing", type=float, default=0.00365)
    st.add_argument("--obstacle-spacing", type=float, help="r0 of the obstacle runs (default: --spacing)")
    st.add_argument("--t-end", type=float, default=1.0)
    st.add_argument("--foam-dam-break")
    st.add_argument("--foam-obstacle")
    st.add_argument("--stability", help="stability.json of validation.benchmarks.dam_break_stability, shown on the page")
    a = p.parse_args(argv)
    res = study(a.out, a.spacing, a.foam_dam_break, a.foam_obstacle, a.t_end, obstacle_spacing=a.obstacle_spacing)
    stab = json.loads(Path(a.stability).read_text()) if a.stability and Path(a.stability).exists() else None
    write_page(res["record"], res["figures"], Path(a.out) / "dam_break_study.html", stab)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
