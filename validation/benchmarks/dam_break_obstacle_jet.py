"""The dam-break obstacle's jet: SPH against VOF at three resolutions each (issue 10, item 4).

The surge of ``dam_break_obstacle`` reaches the obstacle's upstream face
(x = 0.292 m, top corner at y = 0.048 m) at t ~ 0.15 s and turns into a jet.
This module measures that jet the same way for both solvers, from runs
already made (``sph run`` folders, interFoam cases of ``validation.foam``),
or runs them first:

- the tip: the highest water point downstream of x = ``X_JET``; for SPH the
  highest water particle with at least ``TIP_NEIGHBOURS`` water neighbours
  within 1.5 r0 (not a lone droplet), for both solvers also the highest
  point of the alpha = 0.5 contour on the grid; its angle seen from the
  corner, atan2(y - 0.048, x - 0.292) (90 degrees: straight up);
- the surface distance to the reference (the finest VOF run) against time,
  ``validation.metrics.surface_distance`` of the alpha = 0.5 contours on the
  workflow's grid, over L, for the whole tank and for the jet region
  x >= ``X_JET`` alone;
- figures: the outlines of every run at ``OUTLINE_TIMES`` (one column per
  solver or variant, the resolutions overlaid, the reference in black), the
  surface distance against time, and the tip's height and angle against time.

Command::

    python -m validation.benchmarks.dam_break_obstacle_jet measure --out DIR \\
        --sph 'water L/20=/tmp/jet/sph/w20' ... --foam 'VOF 92x100=/tmp/jet/foam/n92' ... \\
        [--reference 'VOF 92x100'] [--group 'label prefix=panel title' ...]
    python -m validation.benchmarks.dam_break_obstacle_jet run --out DIR [--spacings 0.0146,0.0073,0.00365]
        [--meshes 46x50,69x75,92x100] [--t-end 0.5] [--set key=value ...]

``measure`` writes DIR/jet.json and DIR/figures/jet_{outlines,surface_distance,tip}.png;
``run`` first runs the SPH scenes (water only and with air) at each spacing
and the VOF twin at each mesh into DIR/runs/, then measures.  The workflow's
rule dam_break_study calls ``from_workflow`` on the benchmark's own runs
(water only, its three spacings and three meshes) and shows the figures on
the study's page.

What it found (issue 10 item 4: the angles and surface distances of every
run, the convex corner's defect and ``walls.corners: exact``, the
resolution, the air density, stability, the VOF side's convergence):
docs/findings/dam_break_obstacle.md.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

L = 0.146                       # column width (m): the study's length scale
CORNER = (0.292, 0.048)         # the obstacle's upstream top corner (m)
OBSTACLE = (0.292, 0.316, 0.048)
X_JET = 0.25                    # m: the jet region starts here (0.042 m upstream of the face)
JET_Y_MIN = 0.1                 # m: the jet's water is what lies above this (twice the obstacle)
TIP_NEIGHBOURS = 2
OUTLINE_TIMES = (0.1, 0.2, 0.3, 0.4)
GRID = {"x": [0.0, 0.584, 146], "y": [0.0, 0.584, 146]}   # the workflow's dam_break_obstacle grid
SCENES = {"water only": "dam_break_obstacle", "water + air": "dam_break_obstacle_air"}


# ----------------------------------------------------------------- measures
def angle_from_corner(x, y, corner=CORNER) -> float:
    """Degrees above the horizontal of the line from the obstacle's top corner to (x, y)."""
    if not (np.isfinite(x) and np.isfinite(y)):
        return float("nan")
    return float(math.degrees(math.atan2(y - corner[1], x - corner[0])))


def particle_tip(x, y, r0, x_min=X_JET, neighbours=TIP_NEIGHBOURS):
    """(x, y) of the highest water particle at x >= x_min that has at least ``neighbours``
    other water particles within 1.5 r0 (a lone droplet is not the jet); NaNs if none."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    near = x >= x_min - 2.0 * r0
    xs, ys = x[near], y[near]
    order = np.argsort(-ys)
    for k in order:
        if xs[k] < x_min:
            continue
        d2 = (xs - xs[k]) ** 2 + (ys - ys[k]) ** 2
        if np.count_nonzero(d2 < (1.5 * r0) ** 2) - 1 >= neighbours:
            return float(xs[k]), float(ys[k])
    return float("nan"), float("nan")


def contour_tip(points, x_min=X_JET):
    """(x, y) of the highest point of a contour (n, 2) at x >= x_min; NaNs if none."""
    p = np.asarray(points, float).reshape(-1, 2)
    p = p[p[:, 0] >= x_min]
    if not len(p):
        return float("nan"), float("nan")
    k = int(np.argmax(p[:, 1]))
    return float(p[k, 0]), float(p[k, 1])


def underside_angle(points, r_lo=0.02, r_hi=0.04, corner=CORNER) -> float:
    """Degrees above the horizontal of the jet's underside as it leaves the corner: the smallest
    angle, seen from the corner, of the points (water surface points, or water particles) at
    r_lo <= distance <= r_hi from it above the obstacle's top (y > 0.048 m); NaN if none.
    0: the water runs along the top; 90: the jet leaves straight up."""
    p = np.asarray(points, float).reshape(-1, 2)
    dx, dy = p[:, 0] - corner[0], p[:, 1] - corner[1]
    r = np.hypot(dx, dy)
    ring = (r >= r_lo) & (r <= r_hi) & (dy > 0.0)
    if not ring.any():
        return float("nan")
    return float(np.degrees(np.arctan2(dy[ring], dx[ring])).min())


def jet_centroid(alpha, x_min=X_JET, y_min=JET_Y_MIN):
    """(x, y, volume per metre) of the water (alpha, a 2D field on (x, y)) above y_min at x >= x_min:
    where the jet has carried its water, with no threshold on alpha."""
    a = alpha.transpose("x", "y")
    X, Y = np.meshgrid(a["x"].values, a["y"].values, indexing="ij")
    w = np.nan_to_num(a.values, nan=0.0) * ((X >= x_min) & (Y >= y_min))
    total = w.sum()
    if total <= 0.0:
        return float("nan"), float("nan"), 0.0
    cell = float(a["x"][1] - a["x"][0]) * float(a["y"][1] - a["y"][0])
    return float((w * X).sum() / total), float((w * Y).sum() / total), float(total * cell)


def _region(points, x_min):
    p = np.asarray(points, float).reshape(-1, 2)
    return p[p[:, 0] >= x_min]


# ----------------------------------------------------------------- reading runs
def _contours(alpha) -> tuple[dict, dict]:
    """({time: alpha = 0.5 contour points}, {time: its longest line}) of a gridded alpha_water
    (time, x, y); the longest line is the main body's outline, without droplets."""
    import contourpy

    every, main = {}, {}
    for t in alpha["time"].values:
        a = alpha.sel(time=t).transpose("x", "y")
        gen = contourpy.contour_generator(a["x"].values, a["y"].values, np.nan_to_num(a.values.T, nan=0.0))
        lines = [np.asarray(q) for q in gen.lines(0.5)]
        key = round(float(t), 6)
        every[key] = np.concatenate(lines, axis=0) if lines else np.zeros((0, 2))
        main[key] = max(lines, key=len) if lines else np.zeros((0, 2))
    return every, main


def load_sph(run_dir, grid=GRID, cache=None) -> dict:
    """An SPH run: gridded alpha contours, particles (water) and r0, per snapshot time."""
    import xarray as xr
    from validation import gridding

    run_dir = Path(run_dir)
    info = gridding.read_run(run_dir)
    r0 = float(info["scene"]["particles"]["spacing"])
    fields = None
    if cache is not None and Path(cache).exists():
        fields = xr.open_dataset(cache).load()
    if fields is None:
        fields, _ = gridding.grid_run(run_dir, grid, normalisation="none")
        if cache is not None:
            Path(cache).parent.mkdir(parents=True, exist_ok=True)
            fields[["alpha_water"]].to_netcdf(cache)
    particles = {}
    for path in gridding.snapshot_paths(run_dir):
        with xr.open_dataset(path) as s:
            t = round(float(s.attrs["time"]), 6)
            water = (s["phase"].values == 0) if "phase" in s else np.ones(s.sizes["particle"], bool)
            particles[t] = {"x": s["x"].values[water], "y": s["y"].values[water],
                            "air_x": s["x"].values[~water], "air_y": s["y"].values[~water]}
    contours, main = _contours(fields["alpha_water"])
    return {"solver": "sph", "r0": r0, "contours": contours, "main": main, "particles": particles,
            "alpha": fields["alpha_water"],
            "status": info.get("status"), "wall_time_s": info.get("wall_time_s"),
            "particles_count": info.get("particles"), "path": str(run_dir),
            "scene": info["scene"]["name"], "overrides": {k: v for k, v in _flat(info["scene"]).items()
                                                          if k in ("walls.corners", "phases.air.rho0")}}


def _flat(d, prefix=""):
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flat(v, key + "."))
        else:
            out[key] = v
    return out


def load_foam(case_dir, grid=GRID, cache=None) -> dict:
    """An interFoam run of the twin: alpha = 0.5 contours per written time on the grid."""
    import xarray as xr
    from validation.foam.read import sample_case

    case_dir = Path(case_dir)
    fields = None
    if cache is not None and Path(cache).exists():
        fields = xr.open_dataset(cache).load()
    if fields is None:
        fields = sample_case(case_dir, grid)
        if cache is not None:
            Path(cache).parent.mkdir(parents=True, exist_ok=True)
            fields[["alpha_water"]].to_netcdf(cache)
    record = json.loads((case_dir / "foam_run.json").read_text()) if (case_dir / "foam_run.json").exists() else {}
    par = record.get("parameters", {})
    dx = 0.584 / float(par["nx"]) if "nx" in par else float("nan")
    contours, main = _contours(fields["alpha_water"])
    return {"solver": "foam", "r0": dx, "contours": contours, "main": main, "particles": {},
            "alpha": fields["alpha_water"],
            "status": "finished" if record else "unknown", "wall_time_s": record.get("wall_time_s"),
            "cells": record.get("cells"), "path": str(case_dir)}


# ----------------------------------------------------------------- the measures of every run
def measure(runs: dict, reference: str, times=None) -> dict:
    """Per run and time: tips, angles, surface distances (whole tank, jet region) to ``reference``."""
    from validation import metrics as M

    ref = runs[reference]["contours"]
    out = {}
    for label, r in runs.items():
        rows = []
        for t in sorted(r["contours"]):
            if times is not None and not any(abs(t - s) < 1e-6 for s in times):
                continue
            c = r["contours"][t]
            row = {"t": t}
            row["tip_contour_x"], row["tip_contour_y"] = contour_tip(r["main"][t])
            row["angle_contour_deg"] = angle_from_corner(row["tip_contour_x"], row["tip_contour_y"])
            row["underside_contour_deg"] = underside_angle(r["main"][t])
            a = r["alpha"].sel(time=t, method="nearest")
            row["centroid_x"], row["centroid_y"], row["jet_volume_m2"] = jet_centroid(a)
            row["centroid_angle_deg"] = angle_from_corner(row["centroid_x"], row["centroid_y"])
            p = r["particles"].get(t)
            if p is not None:
                row["tip_particle_x"], row["tip_particle_y"] = particle_tip(p["x"], p["y"], r["r0"])
                row["angle_particle_deg"] = angle_from_corner(row["tip_particle_x"], row["tip_particle_y"])
                row["underside_particle_deg"] = underside_angle(np.c_[p["x"], p["y"]])
            rc = ref.get(t)
            if rc is not None and label != reference:
                row["surface_distance_over_L"] = M.surface_distance(c, rc) / L
                cj, rj = _region(c, X_JET), _region(rc, X_JET)
                row["jet_surface_distance_over_L"] = M.surface_distance(cj, rj) / L
            rows.append(row)
        meta = {k: v for k, v in r.items() if k not in ("contours", "main", "particles", "alpha")}
        out[label] = {**meta, "rows": rows}
    return out


def summary(record: dict, at=(0.2, 0.3)) -> list[str]:
    """One line per run: the tip and its angle at the ``at`` times, the mean surface distance."""
    lines = []
    for label, r in record.items():
        parts = []
        for t in at:
            row = next((q for q in r["rows"] if abs(q["t"] - t) < 1e-6), None)
            if row is None:
                continue
            parts.append(f"t={t:g}: tip ({row['tip_contour_x']:.3f}, {row['tip_contour_y']:.3f}) m "
                         f"{row['angle_contour_deg']:.0f} deg, underside {row['underside_contour_deg']:.0f} deg, "
                         f"centroid ({row['centroid_x']:.3f}, {row['centroid_y']:.3f}) m {row['centroid_angle_deg']:.0f} deg")
        d = [q["surface_distance_over_L"] for q in r["rows"] if "surface_distance_over_L" in q
             and any(abs(q["t"] - s) < 1e-6 for s in at)]
        if d:
            parts.append(f"surface distance at {'/'.join(f'{s:g}' for s in at)} s: "
                         + "/".join(f"{v:.3f}" for v in d) + " L")
        lines.append(f"{label}: " + "; ".join(parts))
    return lines


# ----------------------------------------------------------------- figures
def _groups(labels, groups):
    """{panel title: [labels]} from {label prefix: title} (in order; unmatched labels alone)."""
    out = {}
    for label in labels:
        title = next((t for p, t in groups.items() if label.startswith(p)), label)
        out.setdefault(title, []).append(label)
    return out


def fig_outlines(runs, reference, path, groups, times=OUTLINE_TIMES, particles_of=()):
    """Rows: times; columns: groups of runs, each run's alpha = 0.5 contour, the reference in black.

    ``particles_of``: labels whose water particles are drawn as grey dots under the contours.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = _groups([k for k in runs if k != reference], groups)
    # a time no run reached (the smoke profile ends at 0.3 s) is left out, not drawn as an empty row
    times = [t for t in times if any(len(r["contours"].get(round(t, 6), ())) for r in runs.values())]
    if not times or not cols:
        return None
    fig, axes = plt.subplots(len(times), len(cols), figsize=(3.6 * len(cols), 2.9 * len(times)), squeeze=False)
    from validation.report import style

    sph_groups = [t for t in cols if not t.startswith("VOF")]
    for i, t in enumerate(times):
        key = round(t, 6)
        for j, (title, labels) in enumerate(cols.items()):
            ax = axes[i][j]
            for label in labels:
                if label in particles_of and key in runs[label]["particles"]:
                    p = runs[label]["particles"][key]
                    ax.scatter(p["x"], p["y"], s=0.3, color="0.7", zorder=1)
            for n_label, label in enumerate(labels):
                c = style.label_colour(label, n_label, len(labels), sph_groups.index(title) if title in sph_groups else 0)
                pts = runs[label]["contours"].get(key)
                if pts is not None and len(pts):
                    ax.plot(pts[:, 0], pts[:, 1], ".", ms=0.9, color=c, label=label, zorder=2)
            ref = runs[reference]["contours"].get(key)
            if ref is not None and len(ref):
                ax.plot(ref[:, 0], ref[:, 1], ".", ms=0.6, color="k", label=reference, zorder=3)
            ax.add_patch(plt.Rectangle((OBSTACLE[0], 0.0), OBSTACLE[1] - OBSTACLE[0], OBSTACLE[2], color="k"))
            ax.set(xlim=(0.1, 0.584), ylim=(0.0, 0.42), aspect="equal")
            ax.set_title(f"{title}, t = {t:g} s", fontsize=8)
            ax.tick_params(labelsize=6)
            if i == 0:
                ax.legend(fontsize=5, markerscale=5, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def fig_surface_distance(record, reference, path, groups):
    """Surface distance to the reference over L against time: whole tank and jet region."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.2))
    styles = ["-", "--", ":", "-."]
    cols = _groups([k for k in record if k != reference], groups)
    from validation.report import style

    sph_groups = [t for t in cols if not t.startswith("VOF")]
    for title, labels in cols.items():
        c = style.label_colour(title, 1, 1, sph_groups.index(title) if title in sph_groups else 0)
        for label, ls in zip(labels, styles):
            rows = [q for q in record[label]["rows"] if "surface_distance_over_L" in q]
            t = [q["t"] for q in rows]
            ax.plot(t, [q["surface_distance_over_L"] for q in rows], ls, color=c, label=label)
            bx.plot(t, [q["jet_surface_distance_over_L"] for q in rows], ls, color=c, label=label)
    ax.set(xlabel="t (s)", ylabel="surface distance / L", title=f"whole tank, against {reference}")
    bx.set(xlabel="t (s)", ylabel="surface distance / L", title=f"jet region x >= {X_JET} m, against {reference}")
    for a in (ax, bx):
        a.grid(True, alpha=0.3)
        a.set_xlim(0.0, None)
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


def fig_tip(record, path, groups):
    """The jet against time: its tip's height, the centroid of its water (height, angle from the
    corner) and the underside's angle as it leaves the corner; the same measures for both solvers."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [("tip_contour_y", "m", f"tip: highest point of the main outline at x >= {X_JET} m"),
              ("centroid_y", "m", f"centroid of the water above y = {JET_Y_MIN} m, x >= {X_JET} m: height"),
              ("centroid_angle_deg", "degrees", "centroid seen from the top corner (90 = straight up)"),
              ("underside_contour_deg", "degrees", "underside 0.02-0.04 m from the corner")]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.4 * len(panels), 4.0))
    styles = ["-", "--", ":", "-."]
    cols = _groups(list(record), groups)
    from validation.report import style

    sph_groups = [t for t in cols if not t.startswith("VOF")]
    for title, labels in cols.items():
        c = style.label_colour(title, 1, 1, sph_groups.index(title) if title in sph_groups else 0)
        for label, ls in zip(labels, styles):
            rows = [q for q in record[label]["rows"] if 0.14 <= q["t"] <= 0.42]
            t = [q["t"] for q in rows]
            for ax, (key, _, _) in zip(axes, panels):
                ax.plot(t, [q[key] for q in rows], ls, color=c, label=label)
    for ax, (key, unit, title) in zip(axes, panels):
        ax.set(xlabel="t (s)", ylabel=unit)
        ax.set_title(title, fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=5, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)


# ----------------------------------------------------------------- running
def run_sph(scene, spacing, out, t_end=0.5, sets=(), threads=1):
    """``sph run`` into ``out`` (skipped when a finished run is there); returns ``out``."""
    out = Path(out)
    info = out / "run.json"
    if info.exists() and json.loads(info.read_text()).get("status") == "finished":
        return out
    # --overwrite: a run that did not finish (interrupted, blown up) is started again
    cmd = [sys.executable, "-m", "sph.cli", "run", scene, "--out", str(out), "--overwrite",
           "--set", f"particles.spacing={spacing}", "--set", f"time.end={t_end}",
           "--set", "time.output_interval=0.02"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, env={**os.environ, "NUMBA_NUM_THREADS": str(threads)})
    return out


def run_foam(nx, ny, out, t_end=0.5):
    """The interFoam twin at nx x ny (skipped when a finished run is there); returns ``out``."""
    from validation.foam.run import run_case

    out = Path(out)
    if not (out / "foam_run.json").exists():
        run_case("dam_break_obstacle", out, {"nx": nx, "ny": ny, "endTime": t_end, "writeInterval": 0.02})
    return out


def write(out, runs, reference, groups, particles_of=()) -> dict:
    """jet.json and the three figures under ``out``."""
    out = Path(out)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    record = measure(runs, reference)
    figures = [fig_outlines(runs, reference, out / "figures" / "jet_outlines.png", groups, particles_of=particles_of),
               fig_surface_distance(record, reference, out / "figures" / "jet_surface_distance.png", groups),
               fig_tip(record, out / "figures" / "jet_tip.png", groups)]
    figures = [f for f in figures if f is not None]
    result = {"reference": reference, "x_jet": X_JET, "corner": CORNER, "L": L, "runs": record,
              "summary": summary(record), "figures": [str(Path("figures") / f.name) for f in figures]}
    (out / "jet.json").write_text(json.dumps(result, indent=1, default=float))
    return result


def from_workflow(out, sph_runs, sph_fields, foam_cases, foam_fields) -> dict:
    """The measures and figures from the workflow's own runs of ``dam_break_obstacle`` (the rule
    dam_break_study's hook): SPH run folders with their gridded ``fields.nc``, interFoam cases with
    theirs, each list coarsest first; the finest VOF run is the reference.  Nothing is rerun or
    regridded: the cost is reading the snapshots and the contours (about a minute)."""
    runs = {}
    for run, fields in zip(sph_runs, sph_fields):
        r = load_sph(run, cache=fields)
        runs[f"SPH r0 = L/{L / r['r0']:.0f}"] = r
    for case, fields in zip(foam_cases, foam_fields):
        r = load_foam(case, cache=fields)
        par = json.loads((Path(case) / "foam_run.json").read_text())["parameters"]
        runs[f"VOF {par['nx']}x{par['ny']}"] = r
    reference = [k for k in runs if k.startswith("VOF")][-1]
    return write(out, runs, reference, {"SPH": "SPH water only", "VOF": "VOF"})


def _pairs(items):
    out = {}
    for item in items or []:
        label, sep, path = item.rpartition("=")
        if not sep:
            raise SystemExit(f"expected LABEL=PATH, got {item!r}")
        out[label] = path
    return out


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m validation.benchmarks.dam_break_obstacle_jet", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    m = sub.add_parser("measure", help="measure runs already made")
    m.add_argument("--out", required=True)
    m.add_argument("--sph", action="append", help="LABEL=RUN_DIR (an `sph run` folder)")
    m.add_argument("--foam", action="append", help="LABEL=CASE_DIR (a validation.foam run)")
    m.add_argument("--reference", help="label of the reference run (default: the last --foam)")
    m.add_argument("--group", action="append", help="'label prefix=panel title': runs drawn in one panel")
    m.add_argument("--particles", action="append", default=[], help="label whose particles are drawn")
    r = sub.add_parser("run", help="run SPH (water only, water + air) and VOF at three resolutions, then measure")
    r.add_argument("--out", required=True)
    r.add_argument("--spacings", default="0.0146,0.0073,0.00365")
    r.add_argument("--meshes", default="46x50,69x75,92x100")
    r.add_argument("--t-end", type=float, default=0.5)
    r.add_argument("--set", action="append", default=[], help="scene override for every SPH run")
    a = p.parse_args(argv)
    out = Path(a.out)
    cache = out / "fields"
    runs, groups = {}, {}
    if a.command == "run":
        for name, scene in SCENES.items():
            for s in (float(v) for v in a.spacings.split(",")):
                label = f"SPH {name} L/{L / s:.0f}"
                d = run_sph(scene, s, out / "runs" / f"{scene}_{s:g}", a.t_end, a.set)
                runs[label] = load_sph(d, cache=cache / f"{scene}_{s:g}.nc")
            groups[f"SPH {name}"] = f"SPH {name}"
        for mesh in a.meshes.split(","):
            nx, ny = (int(v) for v in mesh.split("x"))
            d = run_foam(nx, ny, out / "runs" / f"foam_{mesh}", a.t_end)
            runs[f"VOF {mesh}"] = load_foam(d, cache=cache / f"foam_{mesh}.nc")
        groups["VOF"] = "VOF"
        reference = f"VOF {a.meshes.split(',')[-1]}"
    else:
        for label, path in _pairs(a.sph).items():
            runs[label] = load_sph(path, cache=cache / f"{label.replace(' ', '_').replace('/', '_')}.nc")
        foams = _pairs(a.foam)
        for label, path in foams.items():
            runs[label] = load_foam(path, cache=cache / f"{label.replace(' ', '_').replace('/', '_')}.nc")
        reference = a.reference or list(foams)[-1]
        groups = {k: v for k, v in (g.rpartition("=")[::2] for g in (a.group or []))}
    res = write(out, runs, reference, groups, getattr(a, "particles", ()))
    print("\n".join(res["summary"]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
