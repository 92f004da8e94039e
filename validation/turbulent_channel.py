"""The turbulent channel's mean profile from particle snapshots, against time (issue 12).

Reads ``DIR/snapshots/snap_*.nc`` of a run of ``turbulent_channel`` (lid) or
``turbulent_channel_free_surface`` and measures, per snapshot:

- the mean streamwise velocity of each particle row, binned in y by the
  spacing r0 (row k holds k r0 <= y < (k+1) r0, so on the initial lattice the
  first row is the particles at r0/2);
- the bulk velocity U_b (the mean u of every particle: equal masses and
  volumes to within the density's swing);
- u* of the wall model: the three-layer law (``sph.wall_law.u_star``)
  solved for each wall-layer particle (y < h) from its tangential speed at its
  own distance, averaged; and the first row's mean speed beside the log law's
  u*(ln(y+)/kappa + B) at the row's mean height with the imposed u*;
- the RMS of u, v, w over each row, in units of the imposed u*.

Straight from the particles, no kernel interpolation (issue 12 item 4 asks
for both; this is the particle-binned one).

With ``--window T0 T1``, the statistics of the snapshots with T0 <= t <= T1
and of the window's two halves (issue 12 item 4: the same numbers over both
halves show the average converged): row means, u+ against the log law over
30 < y+ < 0.6 Re_tau (relative L2), the RMS u', v', w' against Nezu &
Nakagawa (1993) over 0.1 < y/H < 0.6 (relative L2, the RMS of each snapshot's
row about its own mean, averaged in time as the mean square), u* of the
wall model, the bulk velocity.

    python -m validation.turbulent_channel RUN_DIR [RUN_DIR ...] [--u-star 0.008] [--json OUT]
                                           [--window T0 T1]
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import xarray as xr

from sph import wall_law
from validation import metrics

U_STAR = 0.008    # m/s, the imposed friction velocity of the scenes (issue 12)
NU = 1.0e-6       # m^2/s, water in the scenes


def log_law(y, u_star=U_STAR, nu=NU, kappa=wall_law.KAPPA, B=wall_law.B_LOG):
    """u = u* (ln(y u*/nu)/kappa + B)."""
    return u_star * (np.log(np.asarray(y) * u_star / nu) / kappa + B)


def snapshot_profile(ds, r0: float, h: float, depth: float, u_star=U_STAR, nu=NU) -> dict:
    """The row means, bulk velocity, wall-model u* and row RMS of one snapshot (see the module)."""
    y = ds["y"].values
    u = ds["u"].values
    v = ds["v"].values
    w = ds["w"].values if "w" in ds else np.zeros_like(u)
    fluid = y <= depth + 0.5 * r0
    rows = np.floor(y[fluid] / r0).astype(int)
    nrow = int(round(depth / r0))
    means, heights, rms = [], [], []
    for k in range(nrow):
        m = rows == k
        if not m.any():
            means.append(float("nan")); heights.append(float("nan")); rms.append([float("nan")] * 3)
            continue
        uk, vk, wk = u[fluid][m], v[fluid][m], w[fluid][m]
        means.append(float(uk.mean()))
        heights.append(float(y[fluid][m].mean()))
        rms.append([float(np.sqrt(np.mean((c - c.mean()) ** 2)) / u_star) for c in (uk, vk, wk)])
    layer = y < h
    speeds = np.hypot(u[layer], w[layer])
    stars = np.array([wall_law.u_star(float(s), float(d), nu) for s, d in zip(speeds, y[layer])])
    y1 = heights[0]
    return {"time": float(ds.attrs["time"]), "step": int(ds.attrs["step"]),
            "bulk": float(u[fluid].mean()), "first_row": means[0], "first_row_y": y1,
            "first_row_log_law": float(log_law(y1, u_star, nu)) if np.isfinite(y1) else float("nan"),
            "u_star_wall": float(stars.mean()) if stars.size else float("nan"),
            "layer_particles": int(layer.sum()),
            "rows": means, "row_y": heights, "row_rms": rms,
            "rho_range": [float(ds["rho"].values.min()), float(ds["rho"].values.max())]}


def bed_forces(run_dir, snapshot_path) -> dict:
    """The streamwise forces per unit bed area (Pa) at one snapshot, as the solver applies them.

    The snapshot is loaded into the run's scene and both passes of the solver are evaluated:

    - ``wall_law``: the bed's wall-law force, sum_layer m_a u*(|v_t|, r_n)^2 / depth_a
      (x-component along v_t), depth_a = L_a with ``walls.wall_stress: layer``, else r0;
      free-slip planes left out as the solver does;
    - ``net``: sum_a m_a a_x, everything together (drive, wall law, walls' corrections);
      pair forces cancel, so net = drive - wall_law + whatever is not conservative;
    - ``drive``: sum_a m_a times the body force;
    - ``pressure_correction``: sum_a m_a (c_t - 1) a_p,x over the particles within 2h of a
      wall, the part of the tangential pressure-gradient correction (``boundaries``,
      1/(1 - psi_t)) that no other particle feels back.

    All over the bed area (x and z extent of the domain).
    """
    from sph import boundaries, integrators, scene as scene_mod, simulation, walls

    record = json.loads((Path(run_dir) / "run.json").read_text())
    sim = simulation.Simulation(scene_mod.resolve(record["scene"]))
    with xr.open_dataset(snapshot_path) as ds:
        sim.load_state(ds.load())
    P, C, W = sim.state.arrays(), sim.constants, sim.walls
    NL = sim._neighbour_list()
    cell, first, rlo, rhi, shift, _ = integrators.rates_density(P, C, W, sim.grid.group(), NL)
    nu = float(sim.phase_nu[0])
    force = 0.0
    for i in range(sim.n):
        if sim.rn[i] >= sim.h:
            continue
        if W.slip is not None and boundaries.on_slip_plane(sim.x[i], sim.y[i], sim.z[i], sim.rn[i], sim.nxw[i],
                                                           sim.nyw[i], sim.nzw[i], W.slip):
            continue
        vn = sim.u[i] * sim.nxw[i] + sim.v[i] * sim.nyw[i] + sim.w[i] * sim.nzw[i]
        tx = sim.u[i] - vn * sim.nxw[i]
        tz = sim.w[i] - vn * sim.nzw[i]
        U = math.hypot(tx, tz)
        if U > 0:
            depth = sim.layer_depth[i] if sim.layer_depth is not None else sim.r0
            force += sim.mass[i] * boundaries.shear_rate(U, sim.rn[i], nu, depth) * tx
    integrators.rates_velocity(P, C, W, NL, cell, first, rlo, rhi, shift, 0.0)
    lo, hi = sim.scene["domain"]["lo"], sim.scene["domain"]["hi"]
    area = (hi[0] - lo[0]) * (hi[2] - lo[2])
    q = np.minimum(sim.rn / sim.h, 2.0)
    ct = np.array([1.0 / (1.0 - walls.lookup(float(a), W.psi_t)) - 1.0 for a in q]) * C.wall_tangential
    correction = float((sim.mass * ct * sim.apx).sum()) if sim.apx is not None else 0.0
    return {"time": sim.t, "wall_law": force / area, "net": float((sim.mass * sim.ax).sum()) / area,
            "drive": float(sim.mass.sum() * C.gravity[0]) / area, "pressure_correction": correction / area}


def run_history(run_dir, u_star=U_STAR, nu=NU) -> dict:
    """Every snapshot's ``snapshot_profile`` of one run, with its scene's r0, h and depth."""
    run_dir = Path(run_dir)
    record = json.loads((run_dir / "run.json").read_text())
    scene = record["scene"]
    r0 = scene["particles"]["spacing"]
    h = r0 * scene["particles"]["h_over_spacing"]
    depth = scene["fluid"][0]["hi"][1] - scene["fluid"][0]["lo"][1]
    out = []
    for path in sorted((run_dir / "snapshots").glob("snap_*.nc")):
        with xr.open_dataset(path) as ds:
            out.append(snapshot_profile(ds.load(), r0, h, depth, u_star, nu))
    return {"run": str(run_dir), "scene": scene["name"], "r0": r0, "depth": depth, "particles": record.get("particles"),
            "steps": record.get("steps"), "wall_time_s": record.get("wall_time_s"), "history": out}


def window_statistics(history: list[dict], t0: float, t1: float, depth: float,
                      u_star=U_STAR, nu=NU, after_t0=False) -> dict:
    """The averages of the snapshots with t0 <= t <= t1 (t0 < t with ``after_t0``; see the
    module), scored."""
    tol = 1e-9 * max(1.0, abs(t1))
    snaps = [s for s in history if (s["time"] > t0 + tol if after_t0 else s["time"] >= t0 - tol)
             and s["time"] <= t1 + tol]
    if not snaps:
        raise ValueError(f"no snapshot in the window {t0:g}..{t1:g} s")
    y = np.nanmean([s["row_y"] for s in snaps], axis=0)
    u = np.nanmean([s["rows"] for s in snaps], axis=0)
    rms = np.sqrt(np.nanmean(np.square([s["row_rms"] for s in snaps]), axis=0))       # rows x 3, in u*
    y_plus = y * u_star / nu
    log = (y_plus > 30.0) & (y_plus < 0.6 * depth * u_star / nu)
    outer = (y / depth > 0.1) & (y / depth < 0.6)
    nn = metrics.nezu_nakagawa_rms(y[outer] / depth)
    return {"t0": snaps[0]["time"], "t1": snaps[-1]["time"], "snapshots": len(snaps),
            "bulk": float(np.mean([s["bulk"] for s in snaps])),
            "u_star_wall": float(np.mean([s["u_star_wall"] for s in snaps])),
            "row_y": y.tolist(), "u_plus": (u / u_star).tolist(), "rms": rms.tolist(),
            "log_law_rel_l2": float(metrics.relative_l2(u[log], log_law(y[log], u_star, nu))),
            "rms_rel_l2": {c: float(metrics.relative_l2(rms[outer, k], nn[c])) for k, c in enumerate("uvw")}}


def window_halves(history: list[dict], t0: float, t1: float, depth: float, u_star=U_STAR, nu=NU) -> dict:
    """``window_statistics`` of the whole window and of its two halves."""
    mid = 0.5 * (t0 + t1)
    return {"whole": window_statistics(history, t0, t1, depth, u_star, nu),
            "first_half": window_statistics(history, t0, mid, depth, u_star, nu),
            "second_half": window_statistics(history, mid, t1, depth, u_star, nu, after_t0=True)}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+")
    p.add_argument("--u-star", type=float, default=U_STAR)
    p.add_argument("--json")
    p.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"))
    a = p.parse_args(argv)
    results = [run_history(r, a.u_star) for r in a.runs]
    for res in results:
        print(f"{res['run']}  ({res['scene']}, r0 = {res['r0']}, {res['particles']} particles)")
        print("     t      U_b    row1   loglaw1  u*_wall  u'/u* v'/u* w'/u* (row 5)   rho min..max")
        for s in res["history"]:
            k = min(4, len(s["row_rms"]) - 1)
            r = s["row_rms"][k]
            print(f"  {s['time']:6.2f}  {s['bulk']:.4f}  {s['first_row']:.4f}  {s['first_row_log_law']:.4f}"
                  f"  {s['u_star_wall']:.5f}   {r[0]:.2f}  {r[1]:.2f}  {r[2]:.2f}"
                  f"   {s['rho_range'][0]:.1f}..{s['rho_range'][1]:.1f}")
        if a.window:
            res["window"] = window_halves(res["history"], *a.window, res["depth"], a.u_star)
            print(f"  window {a.window[0]:g}..{a.window[1]:g} s:        U_b     u*_wall  log law   "
                  f"u' v' w' against Nezu & Nakagawa (rel. L2)")
            for name, w in res["window"].items():
                r = w["rms_rel_l2"]
                print(f"    {name:12s} {w['t0']:6.2f}..{w['t1']:6.2f}  {w['bulk']:.4f}  {w['u_star_wall']:.5f}"
                      f"  {w['log_law_rel_l2']:.3f}    {r['u']:.2f} {r['v']:.2f} {r['w']:.2f}")
    if a.json:
        Path(a.json).write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
