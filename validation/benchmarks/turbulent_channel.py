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

With ``--stress`` too, the momentum flux across the planes y = k r0 between the first rows
(``stress_budget``): the part the particle pairs' pressure forces carry and the resolved
Reynolds stress -rho <u'v'>, beside the equilibrium rho u*^2 (1 - y/H), and the resolved
stress's share of the three carriers and of the equilibrium (issue 21's target: >= 70 % of it),
and each carrier as a viscosity, its stress over rho dU/dy (``carrier_viscosities``).

With ``--spectrum`` too, the spectrum of u along x at y/H 0.5 over the window
(``window_spectrum``) and the share of u'^2 in waves at least H long beside what particle
noise would put there; with ``--twin CASE_DIR`` the same of a finished OpenFOAM twin (its
mid-depth row of cells as it wrote it while it ran, ``foam_mid_depth_spectrum``, or else its
written times).

    python -m validation.benchmarks.turbulent_channel RUN_DIR [RUN_DIR ...] [--u-star 0.008] [--json OUT]
                                           [--window T0 T1 [--stress [--rows N]] [--spectrum] [--twin CASE_DIR]]
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import xarray as xr

from sph import boundaries, kernel, viscosity, wall_law
from sph.output import snapshots as run_snapshots
from validation import metrics

U_STAR = 0.008    # m/s, the imposed friction velocity of the scenes (issue 12)
NU = 1.0e-6       # m^2/s, water in the scenes
# the three carriers of the momentum flux, in the order they stack (the page's table's columns)
CARRIERS = (("pressure_pairs", "pressure pairs (the arrangement)", "0.62"),
            ("viscous_pairs", "viscous pairs (molecular + Smagorinsky)", "tab:green"),
            ("reynolds", "resolved -rho u'v' (the eddies)", "#1f77b4"))


def log_law(y, u_star=U_STAR, nu=NU, kappa=wall_law.KAPPA, B=wall_law.B_LOG):
    """u = u* (ln(y u*/nu)/kappa + B)."""
    return u_star * (np.log(np.asarray(y) * u_star / nu) / kappa + B)


def snapshot_profile(ds, r0: float, h: float, depth: float, u_star=U_STAR, nu=NU, law_floor=0.0) -> dict:
    """The row means, bulk velocity, wall-model u* and row RMS of one snapshot (see the module);
    the wall law solved at max(y, ``law_floor``), as the run's ``walls.wall_law_height`` says."""
    y = ds["y"].values
    u = ds["u"].values
    v = ds["v"].values
    w = ds["w"].values if "w" in ds else np.zeros_like(u)
    fluid = y <= depth + 0.5 * r0
    rows = np.floor(y[fluid] / r0).astype(int)
    nrow = int(round(depth / r0))
    means, heights, rms, uv = [], [], [], []
    for k in range(nrow):
        m = rows == k
        if not m.any():
            means.append(float("nan")); heights.append(float("nan")); rms.append([float("nan")] * 3)
            uv.append(float("nan"))
            continue
        uk, vk, wk = u[fluid][m], v[fluid][m], w[fluid][m]
        means.append(float(uk.mean()))
        heights.append(float(y[fluid][m].mean()))
        rms.append([float(np.sqrt(np.mean((c - c.mean()) ** 2)) / u_star) for c in (uk, vk, wk)])
        uv.append(float(-np.mean((uk - uk.mean()) * (vk - vk.mean())) / u_star ** 2))
    layer = y < h
    speeds = np.hypot(u[layer], w[layer])
    stars = np.array([wall_law.u_star(float(s), max(float(d), law_floor), nu) for s, d in zip(speeds, y[layer])])
    y1 = heights[0]
    return {"time": float(ds.attrs["time"]), "step": int(ds.attrs["step"]),
            "bulk": float(u[fluid].mean()), "first_row": means[0], "first_row_y": y1,
            "first_row_log_law": float(log_law(y1, u_star, nu)) if np.isfinite(y1) else float("nan"),
            "u_star_wall": float(stars.mean()) if stars.size else float("nan"),
            "layer_particles": int(layer.sum()),
            "rows": means, "row_y": heights, "row_rms": rms, "row_uv": uv,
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
    from sph import scene as scene_mod, simulation, walls

    record = json.loads((Path(run_dir) / "run.json").read_text())
    sim = simulation.Simulation(scene_mod.resolve(record["scene"]))
    with xr.open_dataset(snapshot_path) as ds:
        sim.load_state(ds.load())
    sim.evaluate_rates()
    C, W = sim.constants, sim.walls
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
            force += sim.mass[i] * boundaries.shear_rate(U, sim.rn[i], nu, depth, C.law_floor) * tx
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
    floor = boundaries.law_floor(scene.get("walls", {}).get("wall_law_height", "particle"), r0)
    out = []
    for path in run_snapshots(run_dir):
        with xr.open_dataset(path) as ds:
            out.append(snapshot_profile(ds.load(), r0, h, depth, u_star, nu, floor))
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
    uv = np.nanmean([s["row_uv"] for s in snaps], axis=0) if all("row_uv" in s for s in snaps) else None
    return {"t0": snaps[0]["time"], "t1": snaps[-1]["time"], "snapshots": len(snaps),
            "bulk": float(np.mean([s["bulk"] for s in snaps])),
            "u_star_wall": float(np.mean([s["u_star_wall"] for s in snaps])),
            **_scores(y, u, rms, depth, u_star, nu, uv)}


def _scores(y, u, rms, depth, u_star, nu, uv=None) -> dict:
    """Rows at heights y with mean u and RMS (rows x 3, in u*): u+ against the log law over
    30 < y+ < 0.6 Re_tau and the RMS against Nezu & Nakagawa over 0.1 < y/H < 0.6 (relative L2).
    With ``uv``, the rows' -<u'v'>/u*^2: against 1 - y/H over the same rows (a uniform channel's
    total shear stress, which the Reynolds stress carries where the viscous stress is negligible,
    y+ > ~50), and its correlation coefficient -<u'v'>/(u' v') per row (about 0.4-0.5 in the log
    and outer layers of wall turbulence, e.g. Pope 2000, Turbulent Flows, ch. 7; 0 for noise)."""
    y_plus = y * u_star / nu
    log = (y_plus > 30.0) & (y_plus < 0.6 * depth * u_star / nu)
    outer = (y / depth > 0.1) & (y / depth < 0.6)
    nn = metrics.nezu_nakagawa_rms(y[outer] / depth)
    out = {"row_y": y.tolist(), "u_plus": (u / u_star).tolist(), "rms": rms.tolist(),
           "log_law_rel_l2": float(metrics.relative_l2(u[log], log_law(y[log], u_star, nu))),
           "rms_rel_l2": {c: float(metrics.relative_l2(rms[outer, k], nn[c])) for k, c in enumerate("uvw")}}
    if uv is not None:
        out["uv"] = uv.tolist()
        out["uv_rel_l2"] = float(metrics.relative_l2(uv[outer], 1.0 - y[outer] / depth))
        with np.errstate(invalid="ignore", divide="ignore"):
            out["uv_correlation"] = (uv / (rms[:, 0] * rms[:, 1])).tolist()
    return out


def window_halves(history: list[dict], t0: float, t1: float, depth: float, u_star=U_STAR, nu=NU) -> dict:
    """``window_statistics`` of the whole window and of its two halves."""
    mid = 0.5 * (t0 + t1)
    return {"whole": window_statistics(history, t0, t1, depth, u_star, nu),
            "first_half": window_statistics(history, t0, mid, depth, u_star, nu),
            "second_half": window_statistics(history, mid, t1, depth, u_star, nu, after_t0=True)}


def snapshot_spectrum(ds, r0: float, length: float, height: float, width=None) -> dict:
    """The one-dimensional spectrum of u and co-spectrum of -u'v' along x in the slab
    |y - height| < width/2 (default r0) of one snapshot: u' and v' the velocities less the slab's
    means, and per strip r0 wide in z the Fourier coefficients of the particles' samples,
    u_n = (1/N) sum_p u'_p exp(-i k_n x_p), k_n = 2 pi n / ``length`` (periodic in x),
    n = 0 .. length/(2 r0). ``power`` is the strips' mean of |u_0|^2 and of 2 |u_n|^2 for n > 0
    (one-sided: the mode's part of the variance on a lattice, by Parseval), ``cospectrum`` the
    same of -Re(u_n conj(v_n)), ``variance`` and ``uv`` the slab's mean u'^2 and -u'v', all in
    m^2/s^2.

    A spectrum straight from the particles, no interpolation. Uncorrelated samples (particle
    noise) put var/N into every mode, so their spectrum is flat; eddies put it into the long
    waves (``large_scale_share``)."""
    x, y, z, u, v = (ds[c].values for c in ("x", "y", "z", "u", "v"))
    width = r0 if width is None else width
    slab = np.abs(y - height) < 0.5 * width
    x, z = x[slab], z[slab]
    du, dv = u[slab] - u[slab].mean(), v[slab] - v[slab].mean()
    n = np.arange(int(length / (2.0 * r0)) + 1)
    k = 2.0 * np.pi * n / length
    strips = np.floor(z / r0).astype(int)
    power, co, used = np.zeros(n.size), np.zeros(n.size), 0
    for s in np.unique(strips):
        m = strips == s
        if m.sum() < 2:
            continue
        phase = np.exp(-1j * np.outer(k, x[m])) / m.sum()
        cu, cv = phase @ du[m], phase @ dv[m]
        power += np.abs(cu) ** 2
        co -= (cu * np.conj(cv)).real
        used += 1
    power, co = power / max(used, 1), co / max(used, 1)
    power[1:] *= 2.0
    co[1:] *= 2.0
    empty = not du.size
    return {"time": float(ds.attrs["time"]), "k": k.tolist(), "power": power.tolist(), "cospectrum": co.tolist(),
            "variance": float("nan") if empty else float(np.mean(du ** 2)),
            "uv": float("nan") if empty else float(-np.mean(du * dv)),
            "samples_per_strip": float(du.size / max(used, 1))}


def large_scale_share(spectrum: dict, length: float, longest: float) -> dict:
    """The share of u'^2 and of -u'v' in the waves of length >= ``longest`` (n <= length/longest,
    the mean over z included), beside the share of u'^2 that uncorrelated samples would put there:
    (1 + 2 n_max)/N of N samples per strip (each mode var/N; the n > 0 ones counted twice)."""
    n_max = int(round(length / longest))
    long_waves = slice(0, n_max + 1)
    return {"share": float(np.sum(spectrum["power"][long_waves]) / spectrum["variance"]),
            "uv_share": float(np.sum(spectrum["cospectrum"][long_waves]) / spectrum["uv"]),
            "noise": float((1 + 2 * n_max) / spectrum["samples_per_strip"])}


def window_spectrum(run_dir, t0: float, t1: float, height_over_depth=0.5, longest_over_depth=1.0) -> dict:
    """``snapshot_spectrum`` at y = ``height_over_depth`` H averaged over the snapshots with
    t0 <= t <= t1 (the spectra, variance and -u'v' as means), with its ``large_scale_share`` of
    the waves at least ``longest_over_depth`` H long (issue 21 item 4: the spectrum of u along x
    at y/H 0.5)."""
    run_dir = Path(run_dir)
    scene = json.loads((run_dir / "run.json").read_text())["scene"]
    r0 = scene["particles"]["spacing"]
    depth = scene["fluid"][0]["hi"][1] - scene["fluid"][0]["lo"][1]
    length = scene["domain"]["hi"][0] - scene["domain"]["lo"][0]
    spectra = []
    for path in run_snapshots(run_dir):
        with xr.open_dataset(path) as ds:
            if t0 - 1e-9 <= float(ds.attrs["time"]) <= t1 + 1e-9:
                spectra.append(snapshot_spectrum(ds.load(), r0, length, height_over_depth * depth))
    if not spectra:
        raise ValueError(f"no snapshot of {run_dir} in {t0:g}..{t1:g} s")
    return _spectra_mean(spectra, t0, t1, height_over_depth, depth, length, longest_over_depth)


def _spectra_mean(spectra, t0, t1, height_over_depth, depth, length, longest_over_depth) -> dict:
    """The snapshots' spectra averaged (spectra, variance and -u'v' as means), with their
    ``large_scale_share``."""
    mean = {"k": spectra[0]["k"],
            **{c: np.mean([s[c] for s in spectra], axis=0).tolist() for c in ("power", "cospectrum")},
            **{c: float(np.mean([s[c] for s in spectra])) for c in ("variance", "uv", "samples_per_strip")}}
    return {"t0": t0, "t1": t1, "snapshots": len(spectra), "y_over_depth": height_over_depth,
            "depth": depth, "length": length, **mean,
            "large_scale": large_scale_share(mean, length, longest_over_depth * depth)}


def _pressure_kernel_factor(q, h, kind):
    """F(q) in 3D of the run's kernel, grad_a W_ab = F r_ab (sph/kernel.py), vectorised."""
    return kernel.shape_derivative_over_q_on(q, kind) * kernel.sigma(3, kind) / h ** 5


def plane_stress(ds, planes, h: float, box, r0: float, C_mu=None, mu=None, kind=kernel.CUBIC_SPLINE) -> dict:
    """The streamwise momentum that crosses each plane y = Y downwards per unit area (Pa), in one
    snapshot, in three parts:

    - ``pressure_pairs``: the x-force of the symmetric pressure term (the momentum equation's
      -sum_b m_b (p_a/rho_a^2 + p_b/rho_b^2) grad_a W_ab) on the particles below Y from those
      above, over the bed area: the stress the particle pairs' pressure carries across Y;
    - ``viscous_pairs`` (with ``C_mu`` and the molecular ``mu``): the same for the viscous term
      (7), Kajtar-Monaghan with mu_ab the harmonic mean of mu + rho nu_t (``sph/viscosity.py``);
    - ``reynolds``: the resolved Reynolds stress -rho0 <u'v'> (rho0 = 1000 kg/m3, water) of the
      particles within r0 of Y, the rows either side (about their own mean).

    In a channel at equilibrium the three make up the total stress rho u*^2 (1 - Y/H).  ``box``:
    the domain's x and z lengths (periodic, nearest image); the pressure is the absolute one (the
    snapshot's gauge p plus ``background_pressure``); ``kind`` the run's kernel (``sph.kernel``).
    Where ``ds`` holds the correction matrices ``bxx ... bzz`` (a run with
    ``physics.pressure_gradient: rkgc``, ``_with_correction_matrices``), the pressure pairs are
    that form's, -(m_a m_b / (rho_a rho_b)) F (p_a B_b + p_b B_a) r_ab (``sph.forces.momentum``)."""
    x, y, z = ds["x"].values, ds["y"].values, ds["z"].values
    m, rho, u, v = ds["mass"].values, ds["rho"].values, ds["u"].values, ds["v"].values
    p_abs = ds["p"].values + float(ds.attrs.get("background_pressure", 0.0))
    pr = p_abs / rho ** 2
    corrected = "bxx" in ds
    lx, lz = box
    w = ds["w"].values if "w" in ds else np.zeros_like(u)
    viscous = C_mu is not None and mu is not None
    mu_eff = mu + rho * (ds["nu_t"].values if "nu_t" in ds else 0.0) if viscous else None
    pairs, visc, reynolds = [], [], []
    for Y in planes:
        A = np.flatnonzero((y >= Y) & (y < Y + 2.0 * h))
        B = np.flatnonzero((y < Y) & (y >= Y - 2.0 * h))
        dx = x[A, None] - x[None, B]
        dx -= lx * np.round(dx / lx)
        dz = z[A, None] - z[None, B]
        dz -= lz * np.round(dz / lz)
        q = np.sqrt(dx ** 2 + (y[A, None] - y[None, B]) ** 2 + dz ** 2) / h
        if corrected:
            dy = y[A, None] - y[None, B]
            c = {k: p_abs[A, None] * ds[k].values[None, B] + p_abs[None, B] * ds[k].values[A, None]
                 for k in ("bxx", "bxy", "bxz")}
            on_above = -(m[A, None] * m[None, B]) / (rho[A, None] * rho[None, B]) * _pressure_kernel_factor(
                q, h, kind) * (c["bxx"] * dx + c["bxy"] * dy + c["bxz"] * dz)
        else:
            on_above = -(m[A, None] * m[None, B]) * (pr[A, None] + pr[None, B]) * _pressure_kernel_factor(
                q, h, kind) * dx
        pairs.append(float(-on_above.sum() / (lx * lz)))
        if viscous:
            dy = y[A, None] - y[None, B]
            r2 = dx ** 2 + dy ** 2 + dz ** 2
            mu_ab = 2.0 * mu_eff[A, None] * mu_eff[None, B] / (mu_eff[A, None] + mu_eff[None, B])
            vr = ((u[A, None] - u[None, B]) * dx + (v[A, None] - v[None, B]) * dy + (w[A, None] - w[None, B]) * dz)
            pi = -C_mu * mu_ab / (rho[A, None] * rho[None, B]) * vr / (h * np.sqrt(r2 + viscosity.REGULARISER * h * h))
            on_above_v = -(m[A, None] * m[None, B]) * pi * _pressure_kernel_factor(q, h, kind) * dx
            visc.append(float(-on_above_v.sum() / (lx * lz)))
        near = (y >= Y - r0) & (y < Y + r0)
        reynolds.append(float(-1000.0 * np.mean((u[near] - u[near].mean()) * (v[near] - v[near].mean())))
                        if near.any() else float("nan"))
    out = {"pressure_pairs": pairs, "reynolds": reynolds}
    if viscous:
        out["viscous_pairs"] = visc
    return out


def _solver(scene):
    from sph import scene as scene_mod, simulation

    return simulation.Simulation(scene_mod.resolve(scene))


def _with_correction_matrices(sim, ds) -> xr.Dataset:
    """The snapshot as the solver sees it, with the correction matrices of the RKGC pressure term
    (``sph.forces.correction_matrices``), which snapshots do not hold: loaded into the run's
    solver and its rates evaluated (as ``bed_forces``), in the solver's particle order."""
    sim.load_state(ds)
    sim.evaluate_rates()
    names = [k for k in ("x", "y", "z", "u", "v", "w", "rho", "mass", "nu_t") if sim.state.get(k) is not None]
    data = {k: ("particle", np.array(sim.state[k])) for k in names}
    data["p"] = ("particle", np.array(sim.state["p"]) - sim.p_background)     # gauge, as in snapshots
    for k in ("bxx", "bxy", "bxz", "byy", "byz", "bzz"):
        data[k] = ("particle", np.array(sim.state[k]))
    return xr.Dataset(data, attrs=ds.attrs)


def stress_budget(run_dir, t0: float, t1: float, rows=4, u_star=U_STAR) -> dict:
    """``plane_stress`` averaged over the snapshots with t0 <= t <= t1 at the planes between the
    first ``rows`` + 1 rows (y = k r0), beside the equilibrium stress rho0 u*^2 (1 - y/H)."""
    run_dir = Path(run_dir)
    record = json.loads((run_dir / "run.json").read_text())
    scene = record["scene"]
    r0 = scene["particles"]["spacing"]
    h = r0 * scene["particles"]["h_over_spacing"]
    C_mu, mu = record.get("C_mu"), scene["phases"]["water"].get("mu")
    kind = kernel.code(scene["particles"].get("kernel", "cubic_spline"))
    lo, hi = scene["domain"]["lo"], scene["domain"]["hi"]
    depth = scene["fluid"][0]["hi"][1] - scene["fluid"][0]["lo"][1]
    planes = np.arange(1, rows + 1) * r0
    sim = _solver(scene) if scene.get("physics", {}).get("pressure_gradient") == "rkgc" else None
    sums, n = None, 0
    for path in run_snapshots(run_dir):
        with xr.open_dataset(path) as ds:
            if not (t0 - 1e-9 <= float(ds.attrs["time"]) <= t1 + 1e-9):
                continue
            ds = ds.load() if sim is None else _with_correction_matrices(sim, ds.load())
            one = plane_stress(ds, planes, h, (hi[0] - lo[0], hi[2] - lo[2]), r0, C_mu, mu, kind)
        sums = one if sums is None else {k: [a + b for a, b in zip(sums[k], one[k])] for k in one}
        n += 1
    if not n:
        raise ValueError(f"no snapshot of {run_dir} in {t0:g}..{t1:g} s")
    return {"t0": t0, "t1": t1, "snapshots": n, "y": planes.tolist(),
            "equilibrium": (1000.0 * u_star ** 2 * (1.0 - planes / depth)).tolist(),
            **{k: [a / n for a in vals] for k, vals in sums.items()}}


def carrier_viscosities(budget: dict, window: dict, u_star=U_STAR, rho0=1000.0) -> dict:
    """Each carrier of ``stress_budget`` as a viscosity, its stress over rho0 dU/dy at each plane
    (m^2/s; dU/dy from the ``window_statistics`` rows' means, central differences interpolated
    to the plane), their sum, and the friction Reynolds number u* H / sum that the large scales
    would see if the carriers all acted at the particle scale (``depth`` H from the budget's
    equilibrium, rho0 u*^2 (1 - y/H)). What the discretisation adds beside the explicit
    viscosity, as one number comparable with nu and with an LES's subgrid nu_t."""
    y = np.asarray(window["row_y"], float)
    u = np.asarray(window["u_plus"], float) * u_star
    ok = np.isfinite(y) & np.isfinite(u)
    shear = np.interp(budget["y"], y[ok], np.gradient(u[ok], y[ok]))
    out = {"dudy": shear.tolist()}
    total = np.zeros(len(budget["y"]))
    for key, _, _ in CARRIERS:
        stress = np.nan_to_num(np.asarray(budget.get(key, np.zeros(total.size)), float))
        out[key] = (stress / (rho0 * shear)).tolist()
        total += stress
    out["total"] = (total / (rho0 * shear)).tolist()
    eq = np.asarray(budget["equilibrium"], float)
    depth = np.asarray(budget["y"], float) / (1.0 - eq / (rho0 * u_star ** 2))
    out["re_tau"] = (u_star * depth / np.asarray(out["total"])).tolist()
    return out


def _foam_profiles(mean: dict, second: dict) -> tuple[np.ndarray, np.ndarray]:
    """x,z-mean streamwise velocity and x,z-mean variance of each component (rows x 3) from the
    pointwise time means and time-mean squares (arrays x, y, z)."""
    u = mean["u"].mean(axis=(0, 2))
    var = np.stack([(second[c] - mean[c] ** 2).mean(axis=(0, 2)) for c in "uvw"], axis=1)
    return u, np.sqrt(np.maximum(var, 0.0))


def foam_window_halves(fields, t0: float, t1: float, depth: float, u_star=U_STAR, nu=NU) -> dict:
    """The twin's statistics over its averaging window t0..t1 and the window's two halves.

    ``fields``: the sampled case (``python -m validation.foam sample``) with OpenFOAM's running
    averages u_mean, u_rms, ... at each written time (fieldAverage from ``averageStart`` = t0).
    The first half is the running average at the written time t_m nearest the window's middle;
    the second half follows from the whole and the first as time-weighted moments,
    mean_b = (T m_1 - T_a m_a) / T_b and <u^2>_b likewise with <u^2> = rms^2 + mean^2, pointwise
    before the x,z average (so its RMS is the same quantity as the whole window's).
    Scored as ``window_statistics``: u+ against the log law over 30 < y+ < 0.6 Re_tau and the RMS
    against Nezu & Nakagawa over 0.1 < y/H < 0.6 (relative L2), here on the sampling grid's rows.
    """
    times = fields["time"].values
    tm = float(times[np.argmin(np.abs(times - 0.5 * (t0 + t1)))])
    if not (t0 < tm < t1):
        raise ValueError(f"no written time inside the window {t0:g}..{t1:g} s to split it")

    def moments(t):
        snap = fields.sel(time=t)
        mean = {c: snap[f"{c}_mean"].values for c in "uvw"}
        return mean, {c: snap[f"{c}_rms"].values ** 2 + mean[c] ** 2 for c in "uvw"}

    (m1, s1), (ma, sa) = moments(t1), moments(tm)
    Ta, Tb, T = tm - t0, t1 - tm, t1 - t0
    mb = {c: (T * m1[c] - Ta * ma[c]) / Tb for c in "uvw"}
    sb = {c: (T * s1[c] - Ta * sa[c]) / Tb for c in "uvw"}
    y = fields["y"].values
    out = {}
    for name, (lo, hi, mean, second) in {"whole": (t0, t1, m1, s1), "first_half": (t0, tm, ma, sa),
                                          "second_half": (tm, t1, mb, sb)}.items():
        u, rms = _foam_profiles(mean, second)
        out[name] = {"t0": lo, "t1": hi, "bulk": float(u.mean()), **_scores(y, u, rms / u_star, depth, u_star, nu)}
    return out


def foam_window_spectrum(fields, t0: float, t1: float, length: float, depth: float,
                         height_over_depth=0.5, longest_over_depth=1.0) -> dict:
    """``window_spectrum`` of the twin: ``fields`` sampled on a grid (dims time, x, y, z; its x
    spacing uniform over the periodic ``length``), the row nearest y = ``height_over_depth`` H,
    each written time with t0 <= t <= t1 read as a snapshot of samples at the grid's points
    (strips one x spacing wide in z)."""
    y = fields["y"].values
    row = fields.isel(y=int(np.argmin(np.abs(y - height_over_depth * depth))))
    times = [t for t in row["time"].values if t0 - 1e-9 <= t <= t1 + 1e-9]
    if not times:
        raise ValueError(f"no written time of the twin in {t0:g}..{t1:g} s")
    dx = length / row.sizes["x"]
    gx, gz = np.meshgrid(row["x"].values, row["z"].values, indexing="ij")
    spectra = []
    for t in times:
        snap = row.sel(time=t)
        ds = xr.Dataset({"x": ("particle", gx.ravel()), "y": ("particle", np.full(gx.size, float(row["y"]))),
                         "z": ("particle", gz.ravel()),
                         **{c: ("particle", snap[c].transpose("x", "z").values.ravel()) for c in "uv"}},
                        attrs={"time": float(t), "step": 0})
        spectra.append(snapshot_spectrum(ds, dx, length, float(row["y"])))
    return _spectra_mean(spectra, t0, t1, height_over_depth, depth, length, longest_over_depth)


def foam_u_star(log_path, t0: float, t1: float, depth: float) -> float:
    """The twin's friction velocity over t0 <= t <= t1 from pimpleFoam's log: meanVelocityForce
    holds the bulk velocity with a streamwise pressure gradient G (kinematic, m/s2, printed each
    step), which at equilibrium balances the bed's stress, u*^2 = G H (H the depth, a slip lid);
    the mean of G over the window's steps."""
    t, grads = None, []
    for line in Path(log_path).read_text().splitlines():
        if line.startswith("Time = "):
            t = float(line.split("=")[1])
        elif "pressure gradient =" in line and t is not None and t0 <= t <= t1:
            grads.append(float(line.rsplit("=", 1)[1]))
    if not grads:
        raise ValueError(f"{log_path}: no pressure gradient printed in {t0:g}..{t1:g} s")
    return math.sqrt(abs(float(np.mean(grads))) * depth)


def _print_spectrum(sp: dict, u_star) -> None:
    """The CLI's lines of one ``window_spectrum``."""
    ls = sp["large_scale"]
    print(f"  spectrum of u along x at y/H {sp['y_over_depth']:g}, {sp['snapshots']} snapshots,"
          f" u'^2 = {sp['variance'] / u_star ** 2:.2f} u*^2, {sp['samples_per_strip']:.0f} samples a strip:"
          f" waves >= H hold {ls['share']:.0%} of it (uncorrelated samples: {ls['noise']:.0%})"
          f" and {ls['uv_share']:.0%} of -u'v' = {sp['uv'] / u_star ** 2:.2f} u*^2")
    print("    n  k H   share of u'^2  of -u'v'")
    for n, (kk, pw, cs) in enumerate(zip(sp["k"], sp["power"], sp["cospectrum"])):
        print(f"    {n:2d} {kk * sp['depth']:5.1f}  {pw / sp['variance']:.3f}          {cs / sp['uv']:6.3f}")


def _twin_box(case_dir) -> tuple[dict, float, float]:
    """(the twin's caseParameters, its depth H, its periodic length 4 H: system/blockMeshDict; its
    width is H)."""
    from validation.foam.run import read_parameters

    par = read_parameters(case_dir)
    return par, float(par["H"]), 4.0 * float(par["H"])


def foam_mid_depth_spectrum(case_dir, t0: float, t1: float, longest_over_depth=1.0) -> dict:
    """``window_spectrum`` of the twin from the samples it wrote while it ran: the cell values of
    its row of cells just above y = H/2 every ``spectrumInterval`` (the case's
    ``system/midDepth``), each sample with t0 <= t <= t1 a snapshot (strips one cell wide in z).
    A ``runTime`` function object writes at the step nearest each multiple of its interval, so
    each sample counts at that multiple (its time in ``times``)."""
    from validation.foam.read import surface_samples

    par, depth, length = _twin_box(case_dir)
    dx = length / int(par["nx"])
    interval = float(par.get("spectrumInterval", 0.0))
    spectra, times = [], []
    for t, rows in surface_samples(case_dir, "midDepth", "row"):
        t = round(t / interval) * interval if interval > 0 else t
        if t0 - 1e-9 <= t <= t1 + 1e-9:
            ds = xr.Dataset({c: ("particle", rows[:, k]) for k, c in enumerate(("x", "y", "z", "u", "v"))},
                            attrs={"time": t, "step": 0})
            spectra.append(snapshot_spectrum(ds, dx, length, float(rows[0, 1])))
            times.append(t)
    if not spectra:
        raise ValueError(f"{case_dir}: no mid-depth sample (postProcessing/midDepth) in {t0:g}..{t1:g} s")
    return {**_spectra_mean(spectra, t0, t1, 0.5, depth, length, longest_over_depth), "times": times}


def _twin_spectrum(case_dir, t0: float, t1: float) -> dict:
    """The spectrum of a finished twin (``python -m validation.foam run turbulent_channel``): from
    the mid-depth samples it wrote while it ran (``foam_mid_depth_spectrum``), or else from its
    written times (``foam_window_spectrum``), its cells' own values (``interpolation="cell"``:
    cellPoint would average neighbouring cells and filter the short waves) at the centres of the
    row of cells just above y = H/2 (a uniform mesh)."""
    from validation.foam.read import sample_case

    if (Path(case_dir) / "postProcessing" / "midDepth").is_dir():
        return {"run": str(case_dir), "scene": "twin", "spectrum": foam_mid_depth_spectrum(case_dir, t0, t1)}
    par, depth, length = _twin_box(case_dir)
    ny = int(par["ny"])
    row = (ny // 2 + 0.5) * depth / ny
    grid = {"x": [0.0, length, int(par["nx"])], "y": [row - 1e-6, row + 1e-6, 1], "z": [0.0, depth, int(par["nz"])]}
    fields = sample_case(case_dir, grid, times="all", interpolation="cell")
    return {"run": str(case_dir), "scene": "twin", "spectrum": foam_window_spectrum(fields, t0, t1, length, depth)}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="*")
    p.add_argument("--u-star", type=float, default=U_STAR)
    p.add_argument("--json")
    p.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"))
    p.add_argument("--stress", action="store_true",
                   help="with --window: the momentum flux across the first rows' planes (stress_budget)")
    p.add_argument("--spectrum", action="store_true",
                   help="with --window: the spectrum of u along x at y/H 0.5 (window_spectrum)")
    p.add_argument("--twin", metavar="CASE_DIR",
                   help="with --window: the spectrum of a finished OpenFOAM twin too (foam_window_spectrum)")
    p.add_argument("--rows", type=int, default=4,
                   help="with --stress: the planes y = k r0 for k = 1..ROWS (default 4)")
    a = p.parse_args(argv)
    if not a.runs and not a.twin:
        p.error("give run folders, --twin, or both")
    if a.twin and not a.window:
        p.error("--twin needs --window")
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
                  f"u' v' w' against Nezu & Nakagawa, -u'v' against 1 - y/H (rel. L2)")
            for name, w in res["window"].items():
                r = w["rms_rel_l2"]
                print(f"    {name:12s} {w['t0']:6.2f}..{w['t1']:6.2f}  {w['bulk']:.4f}  {w['u_star_wall']:.5f}"
                      f"  {w['log_law_rel_l2']:.3f}    {r['u']:.2f} {r['v']:.2f} {r['w']:.2f}  {w['uv_rel_l2']:.2f}")
            w = res["window"]["whole"]
            print("    rows:  y/H   u+    u'/u* v'/u* w'/u*  -u'v'/u*^2  -u'v'/(u' v')")
            for k, yk in enumerate(w["row_y"]):
                r = w["rms"][k]
                print(f"         {yk / res['depth']:.2f}  {w['u_plus'][k]:5.2f}   {r[0]:.2f}  {r[1]:.2f}  {r[2]:.2f}"
                      f"     {w['uv'][k]:5.2f}       {w['uv_correlation'][k]:5.2f}")
        if a.window and a.stress:
            b = res["stress"] = stress_budget(res["run"], *a.window, rows=a.rows, u_star=a.u_star)
            print(f"  stress across y = k r0 (Pa), {b['snapshots']} snapshots:   y/H  rho u*^2 (1-y/H)"
                  f"  pressure pairs  viscous pairs  -rho u'v'  (its share of the three, of rho u*^2 (1-y/H))")
            for k, yk in enumerate(b["y"]):
                vp = b.get("viscous_pairs", [float("nan")] * len(b["y"]))[k]
                carried = b["pressure_pairs"][k] + b["reynolds"][k] + (vp if vp == vp else 0.0)
                print(f"    {yk / res['depth']:.3f}  {b['equilibrium'][k]:.4f}  {b['pressure_pairs'][k]:.4f}"
                      f"  {vp:.4f}  {b['reynolds'][k]:.4f}  ({b['reynolds'][k] / carried:.0%},"
                      f" {b['reynolds'][k] / b['equilibrium'][k]:.0%})")
            nu = res["carrier_viscosities"] = carrier_viscosities(b, res["window"]["whole"], a.u_star)
            print(f"  the carriers as viscosities, stress / (rho dU/dy), in nu = {NU:g} m2/s:   y/H  dU/dy (1/s)"
                  f"  pressure pairs  viscous pairs  -rho u'v'  all  (u* H / all)")
            for k, yk in enumerate(b["y"]):
                print(f"    {yk / res['depth']:.3f}  {nu['dudy'][k]:.3f}  {nu['pressure_pairs'][k] / NU:6.1f}"
                      f"  {nu['viscous_pairs'][k] / NU:6.1f}  {nu['reynolds'][k] / NU:6.1f}  {nu['total'][k] / NU:6.1f}"
                      f"  ({nu['re_tau'][k]:.0f})")
        if a.window and a.spectrum:
            res["spectrum"] = window_spectrum(res["run"], *a.window)
            _print_spectrum(res["spectrum"], a.u_star)
    if a.twin:
        results.append(_twin_spectrum(a.twin, *a.window))
        print(f"{a.twin}  (the OpenFOAM twin)")
        _print_spectrum(results[-1]["spectrum"], a.u_star)
    if a.json:
        Path(a.json).write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()


# ---------------------------------------------------------------- the report page's section
def _label(record) -> str:
    return record.get("label") or f"SPH r0 = {record['r0']:g} m ({record['particles']} particles)"


def fig_history(records: list[dict], path, u_star=U_STAR) -> Path | None:
    """Bulk velocity, first-row speed against the log law's, the wall model's u* and the RMS of
    row 5 against time, every resolution (issue 12 item 2: is the spin-up discarded enough?)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    records = [r for r in records if r["history"]]
    if not records:
        return None
    from validation.report import style

    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    # the resolutions in shades of SPH blue (finest darkest), the scene's variants in the palette's others
    plain = [r for r in records if not r.get("label")]
    for k, r in enumerate(records):
        c = (style.shade("sph", plain.index(r), len(plain)) if r in plain
             else style.OTHER[[x for x in records if x.get("label")].index(r) % len(style.OTHER)])
        t = np.array([s["time"] for s in r["history"]])
        axes[0, 0].plot(t, [s["bulk"] for s in r["history"]], color=c, label=_label(r))
        axes[0, 1].plot(t, [s["first_row"] for s in r["history"]], color=c)
        axes[0, 1].plot(t, [s["first_row_log_law"] for s in r["history"]], color=c, ls=":")
        axes[1, 0].plot(t, np.array([s["u_star_wall"] for s in r["history"]]) / u_star, color=c)
        rms = np.array([s["row_rms"][min(4, len(s["row_rms"]) - 1)] for s in r["history"]])
        for j, ls in enumerate(("-", "--", ":")):
            axes[1, 1].plot(t, rms[:, j], color=c, ls=ls)
    axes[0, 0].set_ylabel("bulk velocity U_b (m/s)")
    axes[0, 1].set_ylabel("first row u (m/s)")
    axes[0, 1].set_title("mean solid, the log law at its mean height dotted", fontsize=9)
    axes[1, 0].axhline(1.0, color="k", lw=0.8)
    axes[1, 0].set_ylabel("u* of the wall model / imposed u*")
    axes[1, 1].set_ylabel("row 5 RMS / u*")
    axes[1, 1].set_title("u' solid, v' dashed, w' dotted", fontsize=9)
    for ax in axes[1]:
        ax.set_xlabel(f"t (s); H/u* = {0.1 / u_star:g} s")
    _legend_below(fig, axes[0, 0], len(records))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def _legend_below(fig, ax, entries) -> None:
    """The runs' legend under the axes, two columns (the labels are long), then the layout."""
    rows = -(-entries // 2) if entries > 2 else entries
    fig.legend(*ax.get_legend_handles_labels(), loc="lower center", ncol=2 if entries > 2 else 1,
               fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.035 * rows + 0.01, 1, 1))


def fig_window(records: list[dict], path, depth=0.1, u_star=U_STAR, nu=NU, twins=()) -> Path | None:
    """u+ against y+ and the RMS against y/H from the particle rows over the statistics window,
    its two halves dashed and dotted, beside the log law and Nezu & Nakagawa (1993); ``twins``:
    the twin's runs over the same window ({label, window}: ``foam_window_halves``) in OpenFOAM's
    orange, on its sampling grid's rows."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    records = [r for r in records if r.get("window")]
    if not records:
        return None
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 5.2))
    yp = np.geomspace(20, depth * u_star / nu, 50)
    a.semilogx(yp, np.log(yp) / wall_law.KAPPA + wall_law.B_LOG, "k", lw=1, label="log law (0.41, 5.2)")
    eta = np.linspace(0.02, 1.0, 50)
    nn = metrics.nezu_nakagawa_rms(eta)
    for comp, ls in zip("uvw", ("-", "--", ":")):
        b.plot(nn[comp], eta, "k", ls=ls, lw=1, label=f"Nezu & Nakagawa {comp}'" if comp == "u" else None)
    from validation.report import style

    plain = [r for r in records if not r.get("label")]
    colours = [style.shade("sph", plain.index(r), len(plain)) if r in plain
               else style.OTHER[[x for x in records if x.get("label")].index(r) % len(style.OTHER)] for r in records]
    twins = list(twins)
    colours += [style.shade("foam", k, len(twins)) for k in range(len(twins))]
    for r, c in zip(records + twins, colours):
        for part, ls, mk in (("whole", "-", "o"), ("first_half", "--", ""), ("second_half", ":", "")):
            w = r["window"][part]
            y = np.array(w["row_y"])
            a.semilogx(y * u_star / nu, w["u_plus"], color=c, ls=ls, marker=mk or None, ms=3,
                       label=f"{_label(r)}" if part == "whole" else None)
        w = r["window"]["whole"]
        rms = np.array(w["rms"])
        y = np.array(w["row_y"]) / depth
        for j, ls in enumerate(("-", "--", ":")):
            b.plot(rms[:, j], y, color=c, ls=ls, marker="o", ms=3)
    a.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    a.set_xlabel("y+")
    a.set_ylabel("u+ (particle rows)")
    a.set_title("the window solid, its first and second halves dashed and dotted", fontsize=9)
    b.set_xlabel("RMS / u* over the window")
    b.set_title("u' solid, v' dashed, w' dotted", fontsize=9)
    b.set_ylabel("y/H")
    b.legend(fontsize=8)
    _legend_below(fig, a, len(records) + len(twins) + 1)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def page(run_dirs, start: float, end: float, fig_dir, u_star=U_STAR, nu=NU, labels=None,
         foam=(), windows=None) -> tuple[list[Path], str]:
    """(figures, HTML) of the turbulent_channel page: every SPH run's history and its statistics
    window with its two halves, straight from the particles; ``labels``: one per run (default: r0
    and particles); ``windows``: one (t0, t1) per run (default start..end for each). Runs whose
    window is not start..end (the long window of issue 21) get their own history and window
    figures after the others'.  ``foam``: the twin's runs as dicts (label, fields: the sampled
    case, log: its log.pimpleFoam, start: its averageStart; end and depth, default the SPH window's
    end and 0.1 m), whose window and halves (``foam_window_halves``, u* from ``foam_u_star``) join
    the table."""
    from validation.report.tables import html_table

    windows = list(windows) if windows is not None else [(start, end)] * len(run_dirs)
    records = []
    for k, d in enumerate(run_dirs):
        r = run_history(d, u_star, nu)
        if labels:
            r["label"] = labels[k]
        r["t0"], r["t1"] = (float(x) for x in windows[k])
        try:        # a run that stopped before its window (or its second half) has none
            r["window"] = window_halves(r["history"], r["t0"], r["t1"], r["depth"], u_star, nu)
        except ValueError:
            pass
        records.append(r)
    budgets = _stress_budgets(records, u_star)
    twins, rows = [], []
    for f in foam:
        twin = {"label": f["label"], "t0": float(f["start"]), "t1": float(f.get("end", end))}
        try:
            twin["window"] = foam_window_halves(f["fields"], twin["t0"], twin["t1"], f.get("depth", 0.1), u_star, nu)
        except (ValueError, KeyError) as e:        # no running averages or no time to split at
            twin["error"] = str(e)
        twins.append((f, twin))
    fig_dir = Path(fig_dir)
    own = [r for r in records if not _same_window(r, start, end)]
    profile = [r for r in records if r not in own]
    drawn = [t for _, t in twins if "window" in t]
    made = [fig_history(profile, fig_dir / "history.png", u_star),
            fig_window(profile, fig_dir / "particle_window.png", u_star=u_star, nu=nu,
                       twins=[t for t in drawn if _same_window(t, start, end)])]
    if own:     # the long window's runs (issue 21), on an axis of their own length, with the twin's over it
        made += [fig_history(own, fig_dir / "history_long.png", u_star),
                 fig_window(own, fig_dir / "particle_window_long.png", u_star=u_star, nu=nu,
                            twins=[t for t in drawn if any(_same_window(t, r["t0"], r["t1"]) for r in own)])]
    made.append(fig_stress(budgets, fig_dir / "stress_budget.png"))
    spectra = _spectra(own or profile)
    twin_spectra = _twin_spectra(twins, own or profile)
    made.append(fig_spectrum(spectra, fig_dir / "spectrum.png", twins=twin_spectra))
    figures = [f for f in made if f is not None]
    for r in records:
        for part, w in (r.get("window") or {}).items():
            q = w["rms_rel_l2"]
            rows.append([_label(r), part.replace("_", " "), f"{w['t0']:.2f}-{w['t1']:.2f}", w["snapshots"],
                         f"{w['bulk']:.4f}", f"{w['u_star_wall'] / u_star:.3f}", f"{w['log_law_rel_l2']:.3f}",
                         f"{q['u']:.2f} / {q['v']:.2f} / {q['w']:.2f}"])
    spans = {(r["t0"], r["t1"]) for r in records} | {(t["t0"], t["t1"]) for _, t in twins}
    for f, twin in twins:
        if "error" in twin:
            rows.append([f["label"], "whole", f"{twin['t0']:g}-{twin['t1']:g}", "-", "-", "-", "-",
                         f"not split: {twin['error']}"])
            continue
        for part, w in twin["window"].items():
            try:
                star = f"{foam_u_star(f['log'], w['t0'], w['t1'], f.get('depth', 0.1)) / u_star:.3f}"
            except (OSError, ValueError):
                star = "-"
            q = w["rms_rel_l2"]
            rows.append([f["label"], part.replace("_", " "), f"{w['t0']:.2f}-{w['t1']:.2f}", "running average",
                         f"{w['bulk']:.4f}", star, f"{w['log_law_rel_l2']:.3f}",
                         f"{q['u']:.2f} / {q['v']:.2f} / {q['w']:.2f}"])
    head = ["run", "part", "t (s)", "snapshots", "U_b (m/s)", "u*_wall / u*", "u+ vs log law, rel. L2",
            "u' / v' / w' vs Nezu & Nakagawa, rel. L2"]
    table = html_table(head, rows)
    text = (f"<h2>Straight from the particles: history and the window's two halves</h2>"
            f"<p>validation/benchmarks/turbulent_channel.py: rows of particles binned by r0 in y, no kernel interpolation "
            f"(the grid's RMS above is the interpolated field's, which the kernel smooths). The windows: "
            f"{'; '.join(_window_text(t0, t1, u_star) for t0, t1 in sorted(spans, key=lambda s: s[1] - s[0]))} "
            f"(H/u* = {0.1 / u_star:g} s; issue 12 asks for at least 10 H/u*, issue 21 for 10 after 5 of "
            f"spin-up); the same numbers over each window's two halves show whether the average has "
            f"converged. u* of the wall model: the wall law solved at each wall-layer particle (at max(r_n, "
            f"r0/2) in runs with walls.wall_law_height: first_row)."
            + (" The twin (OpenFOAM, its averaging window on the sampling grid's rows): its running averages "
               "at the written time nearest the middle give the first half, the whole and the first the "
               "second; its u* from the pressure gradient that holds its bulk velocity, u*^2 = G H."
               if foam else "") + f"</p>{table}" + _stress_section(budgets) + _spectrum_section(spectra + twin_spectra))
    return figures, text


def _same_window(record, start, end) -> bool:
    return abs(record["t0"] - start) < 1e-9 and abs(record["t1"] - end) < 1e-9


def _window_text(t0, t1, u_star) -> str:
    """A window as the page names it: its span and its length in H/u*."""
    return f"{t0:g}-{t1:g} s ({(t1 - t0) * u_star / 0.1:.2f} H/u*)"


def _over_windows(records, measure) -> list[tuple[dict, dict]]:
    """(record, measure(run folder, t0, t1)) for each SPH run with a window whose snapshots allow it."""
    out = []
    for r in records:
        if "window" not in r:
            continue
        try:
            out.append((r, measure(r["run"], r["t0"], r["t1"])))
        except (ValueError, KeyError, OSError):
            continue
    return out


def _stress_budgets(records, u_star) -> list[tuple[dict, dict]]:
    """(record, ``stress_budget`` over its window t0..t1) for each SPH run whose snapshots allow one."""
    return _over_windows(records, lambda run, t0, t1: stress_budget(run, t0, t1, u_star=u_star))



def fig_stress(budgets, path) -> Path | None:
    """Who carries the shear, per plane: for each SPH run the three carriers stacked as bars at
    each plane y/H between the first rows, the equilibrium rho u*^2 (1 - y/H) as a black tick, and
    the resolved share -rho u'v' / (sum of the three) written beside each bar (issue 21 item 5)."""
    import textwrap

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not budgets:
        return None
    ncol = min(3, len(budgets))
    nrow = -(-len(budgets) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(11, 2.6 * nrow + 0.7), squeeze=False, sharex=True)
    for ax, (r, b) in zip(axes.flat, budgets):
        y = np.asarray(b["y"]) / r["depth"]
        height = 0.6 * (np.min(np.diff(y)) if y.size > 1 else 0.1)
        right, left, total = np.zeros(y.size), np.zeros(y.size), np.zeros(y.size)
        for key, _, colour in CARRIERS:
            v = np.nan_to_num(np.asarray(b.get(key, np.zeros(y.size)), float))
            base = np.where(v >= 0, right, left)
            ax.barh(y, v, height=height, left=base, color=colour)
            right, left, total = right + np.maximum(v, 0), left + np.minimum(v, 0), total + v
        ax.plot(b["equilibrium"], y, "k|", ms=14, mew=2)
        for yk, rk, tk, end in zip(y, np.asarray(b["reynolds"], float), total,
                                   np.maximum(right, np.asarray(b["equilibrium"], float))):
            if tk > 0:      # beyond the bar and the tick, so neither hides it
                ax.text(end, yk, f"  {100 * rk / tk:.0f} %", va="center", fontsize=7)
        ax.set_title(textwrap.fill(_label(r), 40), fontsize=8.5)
        ax.set_ylabel("plane y / H", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.margins(x=0.18)
    for ax in axes[-1]:
        ax.set_xlabel("momentum flux across the plane, per bed area (Pa)", fontsize=8)
    for ax in axes.flat[len(budgets):]:
        ax.remove()
    handles = [plt.Rectangle((0, 0), 1, 1, color=c, label=t) for _, t, c in CARRIERS]
    handles.append(plt.Line2D([], [], color="k", marker="|", ls="", ms=10, mew=2,
                              label="equilibrium rho u*^2 (1 - y/H)"))
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=7.5, frameon=False)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def _stress_section(budgets) -> str:
    """The page's table of ``stress_budget`` for each SPH run over the window."""
    from validation.report.tables import html_table

    rows = []
    for r, b in budgets:
        nu = carrier_viscosities(b, r["window"]["whole"])
        for k, yk in enumerate(b["y"]):
            rows.append([_label(r), f"{yk / r['depth']:.3f}", f"{b['equilibrium'][k]:.4f}",
                         f"{b['pressure_pairs'][k]:.4f}", f"{b.get('viscous_pairs', [float('nan')] * 9)[k]:.4f}",
                         f"{b['reynolds'][k]:.4f}", f"{nu['total'][k] / NU:.0f}"])
    if not rows:
        return ""
    head = ["run", "y/H", "rho u*^2 (1 - y/H) (Pa)", "pressure pairs (Pa)", "viscous pairs (Pa)",
            "-rho u'v' (Pa)", "the three over rho dU/dy (nu)"]
    return ("<h3>Who carries the shear stress near the bed</h3><p>The streamwise momentum that crosses "
            "the planes y = k r0 between the first rows, per bed area, averaged over the window "
            "(<code>python -m validation.benchmarks.turbulent_channel RUN --window T0 T1 --stress</code>): the part the "
            "particle pairs' pressure term carries, the viscous pairs' (molecular + Smagorinsky), and the "
            "resolved Reynolds stress of the particles' velocities (the figure \"Who carries the shear\" "
            "above). At equilibrium they sum to "
            "rho u*^2 (1 - y/H); a bulk velocity that still rises or falls shifts that. In a resolved LES the "
            "Reynolds stress would carry nearly all of it above the first rows, in eddies (the spectrum below). "
            "The last column is the three together as a viscosity, their stress over rho dU/dy (dU/dy from the "
            "window's rows), in units of nu: where they act at the particle scale, the large scales see a "
            "friction Reynolds number u* H over it (<code>carrier_viscosities</code>).</p>" + html_table(head, rows))


# ---------------------------------------------------------------- eddies or particle noise: the spectrum
def _spectra(records) -> list[tuple[dict, dict]]:
    """(record, ``window_spectrum`` over its window t0..t1 at y/H 0.5) for each SPH run with a window."""
    return _over_windows(records, window_spectrum)


def _twin_spectra(twins, records) -> list[tuple[dict, dict]]:
    """({label}, ``foam_mid_depth_spectrum``) of each twin (``page``'s (dict, window) pairs) whose
    window is one of ``records``' and whose case wrote its mid-depth samples."""
    out = []
    for f, twin in twins:
        if not any(_same_window(twin, r["t0"], r["t1"]) for r in records):
            continue
        try:
            out.append(({"label": f["label"]}, foam_mid_depth_spectrum(Path(f["log"]).parent, twin["t0"], twin["t1"])))
        except (ValueError, KeyError, OSError):
            continue
    return out


def fig_spectrum(spectra, path, twins=()) -> Path | None:
    """What fluctuates at y/H 0.5: each run's share of u'^2 (left) and of -u'v' (right) in each
    mode k_n of x, against k H, with the level 2/N a mode of uncorrelated samples holds (dashed;
    particle noise is flat there, eddies hold the long waves); ``twins``: the twin's the same way
    (``_twin_spectra``), in OpenFOAM's colours. Issue 21 item 4."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    from validation.report import style

    twins = list(twins)
    if not spectra and not twins:
        return None
    colours = [style.SOLVER_COLOUR["sph"] if k == 0 else style.OTHER[(k - 1) % len(style.OTHER)]
               for k in range(len(spectra))] + [style.shade("foam", k, len(twins)) for k in range(len(twins))]
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 3.6))
    entries = []
    for (r, sp), colour in zip(list(spectra) + twins, colours):
        kh = np.asarray(sp["k"][1:]) * sp["depth"]
        line, = left.semilogx(kh, np.asarray(sp["power"][1:]) / sp["variance"], "o-", ms=3, color=colour)
        left.axhline(2.0 / sp["samples_per_strip"], color=colour, ls="--", lw=0.8)
        right.semilogx(kh, np.asarray(sp["cospectrum"][1:]) / sp["uv"], "o-", ms=3, color=colour)
        right.axhline(2.0 / sp["samples_per_strip"], color=colour, ls="--", lw=0.8)
        entries.append((line, _label(r)))
    for ax, what in ((left, "u'^2"), (right, "-u'v'")):
        ax.axvline(2 * np.pi, color="0.5", lw=0.8)
        ax.set_xticks([2, 5, 10, 20, 50])
        ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlim(0.8 * (2 * np.pi / 4), None)
        ax.set_xlabel("k H (waves longer than H left of the grey line)", fontsize=8)
        ax.set_ylabel(f"share of {what} in the mode", fontsize=8)
        ax.tick_params(labelsize=7)
    left.set_title("u along x at y/H 0.5 (dashed: uncorrelated samples)", fontsize=9)
    right.set_title("-u'v' along x at y/H 0.5", fontsize=9)
    fig.legend([e[0] for e in entries], [e[1] for e in entries], loc="lower center", ncol=2, fontsize=7.5,
               frameon=False)
    fig.tight_layout(rect=(0, 0.06 + 0.05 * ((len(entries) - 1) // 2), 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def _spectrum_section(spectra) -> str:
    """The page's table of ``window_spectrum``'s large-scale shares for each SPH run."""
    from validation.report.tables import html_table

    if not spectra:
        return ""
    rows = [[_label(r), f"{sp['t0']:g}-{sp['t1']:g}", sp["snapshots"], f"{sp['variance'] / U_STAR ** 2:.2f}",
             f"{sp['large_scale']['share']:.0%}", f"{sp['large_scale']['uv_share']:.0%}",
             f"{sp['large_scale']['noise']:.0%}"] for r, sp in spectra]
    head = ["run", "t (s)", "snapshots", "u'^2 / u*^2 at y/H 0.5", "share of u'^2 in waves >= H",
            "share of -u'v' in waves >= H", "uncorrelated samples' share"]
    return ("<h3>Eddies or particle noise: the spectrum along x at y/H 0.5</h3><p>The Fourier modes "
            "of u' and v' along x (periodic, 4 H long) straight from the particles of the slab "
            "|y - H/2| < r0/2, per strip r0 wide in z, averaged over the window (<code>python -m "
            "validation.benchmarks.turbulent_channel RUN --window T0 T1 --spectrum</code>; the figure "
            "\"spectrum\"). Uncorrelated samples put the same share, 2/N of N samples a strip, into "
            "every mode, so particle noise is flat and its share of the waves at least H long is the "
            "last column; eddies put u'^2 and -u'v' into those long waves. The twin's: the same modes "
            "of its row of cells just above H/2, each cell's own value, sampled every 0.5 s while it "
            "ran (<code>foam_cases/turbulent_channel/system/midDepth</code>), its cells the samples."
            "</p>" + html_table(head, rows))
