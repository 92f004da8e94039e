"""The stepped_spillway benchmark: its flow regime, stated from the numbers.

The inflow of the interFoam twin (``foam_cases/stepped_spillway``) and of the
SPH scene (``sph/scenes/stepped_spillway.yaml``): the smooth-wall law of the
wall of friction velocity u* over the uniform-flow depth d = u*^2 /
(g sin theta), on a chute of slope theta with steps of height h and tread
l = h / tan(theta).  ``regime(params)`` returns the numbers below; the
defaults are the twin's ``system/caseParameters`` (``TWIN``).

====================  ===============================================  =====================================
quantity              formula                                          source, checked?
====================  ===============================================  =====================================
q                     d-mean of the law of the wall times d,           the twin's inflow (its
                      u+ = ln(E y+)/kappa (E = 9.8, kappa = 0.41),     setExprBoundaryFieldsDict); the
                      u+ = y+ below y+ = 11                            integral is exact, not a fit
d_c                   (q^2/g)^(1/3), critical depth                    textbook (rectangular channel)
skimming, Chanson     d_c/h > 1.2 - 0.325 h/l                          Chanson (2001), The Hydraulics of
                                                                       Stepped Chutes and Spillways,
                                                                       Balkema (onset of skimming);
                                                                       NOT checked: the text was not at
                                                                       hand (the issue's memory)
skimming, Rajaratnam  d_c/h > 0.8                                      Rajaratnam (1990), J. Hydraul.
                                                                       Eng. 116(4), 587-591: checked
                                                                       against its abstract ("skimming
                                                                       flow sets in when the critical
                                                                       depth is greater than about 0.8
                                                                       times the height of the steps")
F*                    q / sqrt(g sin(theta) k^3), k = h cos(theta)     Chanson (1994), the roughness
                                                                       Froude number (definition as in
                                                                       the issue; NOT checked)
L_i, Chanson          L_i/k = 9.719 (sin theta)^0.0796 F*^0.713        Chanson (1994), J. Hydraul. Res.
                                                                       32(3), 445-460: the paper was
                                                                       found, the formula's page was not
                                                                       readable: NOT checked
L_i, Hunt & Kadavy    L_i/k = 5.19 F*^0.89                             Hunt & Kadavy (2010), Trans.
                                                                       ASABE 53(1), 103-109 (4H:1V, 14
                                                                       deg, 38 mm steps): NOT checked; its
                                                                       abstract (checked) says Chanson's
                                                                       relation holds at 4H:1V "when F*
                                                                       ranges between 10 and 100"
====================  ===============================================  =====================================

What the numbers say (defaults): q = 0.0718 m2/s, d_c/h = 1.61, well above
both skimming limits (1.11 and 0.8): skimming flow, as the paper and the
twin's README state.  F* = 4.24, below the 10-100 over which Hunt & Kadavy
found Chanson's relation to hold, so both L_i are extrapolations: 1.18 m
(Chanson) and 0.91 m (Hunt & Kadavy) along the pseudo-bottom from the crest,
longer than the chute's 0.773 m.  The correlations measure the growth of the
boundary layer from an upstream crest to the surface; this inflow carries a
log law over its whole depth, so its boundary layer reaches the surface at
the inlet already, and the correlations do not place the inception point
here (they say a crest-fed chute of this size would not self-aerate).  Air
in the runs then comes from the air layer above the water being stirred in
at the surface, from the step cavities' exchange with the main stream
(the cavities start full of water) and from drops thrown up, not from
classical inception; the paper's pictures (air pockets in step corners,
droplets) fit that.
"""
from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np

from sph.output import snapshots as run_snapshots

# The twin's system/caseParameters and its inflow law (setExprBoundaryFieldsDict)
TWIN = {"theta_deg": 15.0, "step_height": 0.05, "u_star": 0.2, "nu": 1.0e-6, "g": 9.81,
        "steps": 4, "tail": 0.3, "kappa": 0.41, "E": 9.8, "y_plus_sublayer": 11.0}


def uniform_flow_depth(u_star: float, theta_deg: float, g: float = 9.81) -> float:
    """d = u*^2 / (g sin theta): the depth whose bed shear rho g d sin(theta) is rho u*^2 (m)."""
    return u_star**2 / (g * math.sin(math.radians(theta_deg)))


def log_law_discharge(u_star: float, depth: float, nu: float, kappa: float = 0.41, E: float = 9.8,
                      y_plus_sublayer: float = 11.0) -> float:
    """q = integral over 0..d of u: u+ = y+ below y+_s, ln(E y+)/kappa above (m2/s); exact."""
    Y = depth * u_star / nu
    ys = min(y_plus_sublayer, Y)
    inner = 0.5 * ys**2
    outer = 0.0
    if Y > ys:  # integral of ln(E y)/kappa dy = (y ln(E y) - y)/kappa
        outer = ((Y * math.log(E * Y) - Y) - (ys * math.log(E * ys) - ys)) / kappa
    return (inner + outer) * nu


def critical_depth(q: float, g: float = 9.81) -> float:
    """d_c = (q^2/g)^(1/3) (m), rectangular channel."""
    return (q**2 / g) ** (1.0 / 3.0)


def skimming_onset_chanson(step_height: float, tread: float) -> float:
    """d_c/h above which the flow skims, Chanson (2001): 1.2 - 0.325 h/l (not checked, see above)."""
    return 1.2 - 0.325 * step_height / tread


SKIMMING_ONSET_RAJARATNAM = 0.8   # d_c/h, Rajaratnam (1990) (checked against the abstract)


def roughness_froude(q: float, theta_deg: float, step_height: float, g: float = 9.81) -> float:
    """F* = q / sqrt(g sin(theta) k^3), k = h cos(theta) the step roughness normal to the slope."""
    th = math.radians(theta_deg)
    k = step_height * math.cos(th)
    return q / math.sqrt(g * math.sin(th) * k**3)


def inception_length_chanson(F_star: float, theta_deg: float, k: float) -> float:
    """L_i = k 9.719 (sin theta)^0.0796 F*^0.713 (m along the slope), Chanson (1994) (not checked)."""
    return k * 9.719 * math.sin(math.radians(theta_deg)) ** 0.0796 * F_star**0.713


def inception_length_hunt_kadavy(F_star: float, k: float) -> float:
    """L_i = k 5.19 F*^0.89 (m along the slope), Hunt & Kadavy (2010), ~14 degrees (not checked)."""
    return k * 5.19 * F_star**0.89


def regime(params: dict | None = None) -> dict:
    """The regime numbers of the inflow and chute ``params`` (keys of ``TWIN``; missing ones from it)."""
    p = {**TWIN, **(params or {})}
    th = math.radians(p["theta_deg"])
    h, g = p["step_height"], p["g"]
    tread = h / math.tan(th)
    d = uniform_flow_depth(p["u_star"], p["theta_deg"], g)
    q = log_law_discharge(p["u_star"], d, p["nu"], p["kappa"], p["E"], p["y_plus_sublayer"])
    U = q / d
    Y = d * p["u_star"] / p["nu"]
    u_surface = p["u_star"] * (math.log(p["E"] * Y) / p["kappa"] if Y > p["y_plus_sublayer"] else Y)
    d_c = critical_depth(q, g)
    k = h * math.cos(th)
    F_star = roughness_froude(q, p["theta_deg"], h, g)
    chute = p["steps"] * tread / math.cos(th)            # along the pseudo-bottom, crest to toe
    onset = skimming_onset_chanson(h, tread)
    L_c = inception_length_chanson(F_star, p["theta_deg"], k)
    L_hk = inception_length_hunt_kadavy(F_star, k)
    path = chute + p["tail"]
    return {
        "depth": d, "q": q, "mean_velocity": U, "surface_velocity": u_surface,
        "froude": U / math.sqrt(g * d), "reynolds": q / p["nu"],
        "critical_depth": d_c, "dc_over_h": d_c / h,
        "skimming_onset_chanson": onset, "skimming_chanson": d_c / h > onset,
        "skimming_onset_rajaratnam": SKIMMING_ONSET_RAJARATNAM,
        "skimming_rajaratnam": d_c / h > SKIMMING_ONSET_RAJARATNAM,
        "roughness_height": k, "F_star": F_star,
        "inception_length_chanson": L_c, "inception_length_hunt_kadavy": L_hk,
        "chute_length": chute, "inception_on_chute": min(L_c, L_hk) < chute,
        # one pass over the chute and the tail at the inflow's mean speed (s)
        "pass_time": path / U,
    }


# ------------------------------------------------------------------ the run's mass ledgers
def ledger(run_dir, phases=("water", "air")) -> dict:
    """time and, per phase, the cumulative mass_in / mass_out (kg/m) of every snapshot
    (attributes ``mass_in_<phase>``, ``mass_out_<phase>``; sph/simulation.py)."""
    import xarray as xr

    rows = []
    for path in run_snapshots(run_dir):
        with xr.open_dataset(path) as snap:
            a = snap.attrs
            rows.append([float(a["time"])] + [float(a.get(f"{k}_{p}", np.nan)) for p in phases
                                              for k in ("mass_in", "mass_out")])
    arr = np.array(rows, float).reshape(-1, 1 + 2 * len(phases))
    arr = arr[np.argsort(arr[:, 0])]
    book = {"time": arr[:, 0]}
    for j, p in enumerate(phases):
        book[p] = {"mass_in": arr[:, 1 + 2 * j], "mass_out": arr[:, 2 + 2 * j]}
    return book


def window_fluxes(time, mass_in, mass_out, window: float) -> dict:
    """Mean fluxes in and out (kg/(m s)) over the window ending at each sample t: the rise of each
    ledger from the last sample at or before t - window to t, over that time; and |in - out| / in.
    ``start`` holds the index of each window's first sample (-1 where none fits).
    (A ledger rises by one particle's mass at a time: 4e-3 kg/m of water at r0 = 2 mm against
    ~85 kg/m over five passes.)"""
    t = np.asarray(time, float)
    m_in, m_out = np.asarray(mass_in, float), np.asarray(mass_out, float)
    f_in, f_out = np.full(t.size, np.nan), np.full(t.size, np.nan)
    start = np.full(t.size, -1)
    for i in range(t.size):
        before = np.flatnonzero(t <= t[i] - window * (1 - 1e-9))
        if before.size:
            a = start[i] = before[-1]
            f_in[i] = (m_in[i] - m_in[a]) / (t[i] - t[a])
            f_out[i] = (m_out[i] - m_out[a]) / (t[i] - t[a])
    with np.errstate(invalid="ignore", divide="ignore"):
        imbalance = np.abs(f_in - f_out) / np.abs(f_in)
    return {"time": t, "in": f_in, "out": f_out, "imbalance": imbalance, "start": start}


# issue 9 item 3: flux in = flux out within 1 % over every window of 5 passes over the chute
STEADY_TOLERANCE = 0.01
STEADY_WINDOW_PASSES = 5.0
# issue 25 item 6: a window is out of balance only when its imbalance exceeds the tolerance by more
# than NOISE_K of its own standard deviations (``held_change_noise``).  3: a window whose fluxes
# truly balance to the tolerance is called out with probability 0.13 % (one-sided, Gaussian), so
# over the 20-30 windows of a run to 2.5 s written every 0.05 s the steady window moves on noise
# with a chance of a few % at most; at NOISE_K = 0 the rule is issue 9's hard 1 %, which round-off
# decides (docs/findings/stepped_spillway.md).
NOISE_K = 3.0
# the standard deviation of a normal distribution over its median absolute deviation
MAD_TO_SIGMA = 1.4826
# windows farther than this many MAD_TO_SIGMA x MAD from the median are left out of the noise: a
# filling transient (3: a normal sample loses 0.27 % of its windows, a swing of the water held none)
CLIP_SIGMAS = 3.0


def residual_std(t, y) -> float:
    """The standard deviation of y(t) about its least-squares line (NaN under 4 finite samples)."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    ok = np.isfinite(t) & np.isfinite(y)
    if ok.sum() < 4:
        return float("nan")
    fit = np.polyfit(t[ok], y[ok], 1)
    return float(np.std(y[ok] - np.polyval(fit, t[ok]), ddof=2))


def held_change_noise(time, mass_in, mass_out, window: float) -> float:
    """The noise (kg/m) of the change over one ``window`` of the water the run holds,
    M(t) = mass_in - mass_out: the standard deviation of M(t) - M(t - window) over every window of
    the run (``window_fluxes``) that lies within CLIP_SIGMAS robust standard deviations
    (MAD_TO_SIGMA x the median absolute deviation) of their median.  Its scatter is the outflow's
    clumps and the water's slow swings on the chute, which one window cannot average out; the
    clipping keeps a filling transient in a minority of the windows out of it (a transient in most
    of them widens it, and the steady window's band says so).  NaN under 4 windows."""
    t = np.asarray(time, float)
    f = window_fluxes(t, mass_in, mass_out, window)
    ok = f["start"] >= 0
    if ok.sum() < 4:
        return float("nan")
    held = np.asarray(mass_in, float) - np.asarray(mass_out, float)
    change = held[ok] - held[f["start"][ok]]
    centre = np.median(change)
    robust = MAD_TO_SIGMA * np.median(np.abs(change - centre))
    kept = change[np.abs(change - centre) <= CLIP_SIGMAS * robust]
    return float(np.std(kept, ddof=1)) if kept.size > 1 else 0.0


def imbalance_noise(mass_in, a: int, b: int, sigma_change: float) -> float:
    """The standard deviation of |in - out| / in over samples a..b: in - out there is the change of
    the water held, of noise ``sigma_change`` (``held_change_noise``: a window's; the same over any
    span long against the outflow's clumps), over the water let in."""
    m_in = np.asarray(mass_in, float)
    rise = float(m_in[b] - m_in[a])
    return sigma_change / abs(rise) if rise else float("nan")


def _steady_from(t, f, noise, tolerance, k) -> float:
    """The start of the first window after the last one out of balance (imbalance > tolerance +
    k noise), NaN if the last window is out of balance or none fits."""
    ends = np.flatnonzero(np.isfinite(f["imbalance"]))
    if ends.size == 0:
        return float("nan")
    bad = np.flatnonzero(f["imbalance"][ends] > tolerance + k * np.nan_to_num(noise[ends]))
    first = 0 if bad.size == 0 else bad[-1] + 1        # the windows after the last failing one
    return float(t[f["start"][ends[first]]]) if first < ends.size else float("nan")


def steady_window(time, mass_in, mass_out, window: float, tolerance: float = STEADY_TOLERANCE,
                  k: float = NOISE_K, sigma_change: float | None = None) -> dict:
    """The steady window of a run from its ledgers, with its own noise (issue 25 item 6).

    ``start``: the earliest t0 from which no window of length ``window`` (starting at t0 or later,
    ending within the run) is out of balance: |in - out| / in above ``tolerance`` by more than
    ``k`` standard deviations of that window's own noise (``imbalance_noise`` of
    ``held_change_noise``, or of ``sigma_change`` given); NaN if none is.  Every later window, not
    the first that passes: a filling transient whose deficit and surplus cancel over one window
    would pass it (docs/findings/stepped_spillway.md).
    ``band``: the starts with the limit one standard deviation higher and lower (k + 1, k - 1):
    how far the windows' own noise moves the start.  Noise-free ledgers give issue 9's rule."""
    t = np.asarray(time, float)
    f = window_fluxes(t, mass_in, mass_out, window)
    if sigma_change is None:
        sigma_change = held_change_noise(t, mass_in, mass_out, window)
    noise = np.array([imbalance_noise(mass_in, a, i, sigma_change) if a >= 0 else np.nan
                      for i, a in enumerate(f["start"])])
    start = _steady_from(t, f, noise, tolerance, k)
    band = [_steady_from(t, f, noise, tolerance, k + 1.0), _steady_from(t, f, noise, tolerance, max(k - 1.0, 0.0))]
    return {"start": start, "band": band, "sigma_change": sigma_change, "noise": noise, "fluxes": f,
            "tolerance": tolerance, "k": k}


def steady_start(time, mass_in, mass_out, window: float, tolerance: float = STEADY_TOLERANCE,
                 k: float = NOISE_K) -> float:
    """The start of ``steady_window`` (NaN if none); k = 0 is issue 9's hard rule: every later
    window within ``tolerance``."""
    return steady_window(time, mass_in, mass_out, window, tolerance, k)["start"]



# ------------------------------------------------------------------ the time-mean flow
#
# Both solvers on the benchmark's grid (config grid: cell centres every 4 mm), averaged over
# the steady window, then read along lines normal to the bed: the pseudo-bottom through the
# step edges on the chute, the floor on the tail.  The surface is where the time-mean water
# fraction falls through 0.5 going out from the bed (the density midpoint, as the paper: the
# SPH water fraction is the kernel-weighted share of water particles, so its 0.5 level is the
# midpoint of the kernel-smoothed density between rho_air and rho_water).

def geometry(params: dict | None = None) -> dict:
    """The chute of ``params`` (keys of ``TWIN``): step edges, the pseudo-bottom's frame."""
    p = {**TWIN, **(params or {})}
    th = math.radians(p["theta_deg"])
    h, n_steps = p["step_height"], int(p["steps"])
    tread = h / math.tan(th)
    edges = np.array([[k * tread, (n_steps - k) * h] for k in range(n_steps + 1)])
    return {
        "theta": th, "step_height": h, "tread": tread, "steps": n_steps, "edges": edges,
        "tangent": np.array([math.cos(th), -math.sin(th)]),     # down the slope
        "normal": np.array([math.sin(th), math.cos(th)]),       # out of the pseudo-bottom
        "chute_length": n_steps * tread / math.cos(th),
        "toe_x": n_steps * tread, "outlet_x": n_steps * tread + p["tail"],
    }


def stations(geom: dict, spacing: float, tail_end: float | None = None) -> dict:
    """Lines normal to the bed every ``spacing`` (m) along the path: the pseudo-bottom from the
    top edge to the toe, then the floor to ``tail_end`` (default 0.04 m before the outlet,
    clear of the outflow buffer). ``distance`` is measured along the path from the top edge."""
    top = geom["edges"][0]
    s_chute = np.arange(0.0, geom["chute_length"] + 1e-12, spacing)
    end = geom["outlet_x"] - 0.04 if tail_end is None else tail_end
    x_tail = np.arange(geom["toe_x"] + spacing, end + 1e-12, spacing)
    origin = np.vstack([top + s_chute[:, None] * geom["tangent"], np.column_stack([x_tail, 0 * x_tail])])
    normal = np.vstack([np.repeat(geom["normal"][None], s_chute.size, 0), np.tile([0.0, 1.0], (x_tail.size, 1))])
    tangent = np.vstack([np.repeat(geom["tangent"][None], s_chute.size, 0), np.tile([1.0, 0.0], (x_tail.size, 1))])
    distance = np.concatenate([s_chute, geom["chute_length"] + (x_tail - geom["toe_x"])])
    return {"distance": distance, "origin": origin, "normal": normal, "tangent": tangent,
            "on_chute": np.arange(distance.size) < s_chute.size}


def bilinear(values, x, y, px, py) -> np.ndarray:
    """``values`` (x, y) on cell centres ``x``, ``y`` at the points (px, py), bilinear over the
    finite corners only (a corner inside a step, NaN, gives its weight to the others); NaN
    outside the grid or where no corner is finite."""
    values = np.asarray(values, float)
    x, y = np.asarray(x, float), np.asarray(y, float)
    px, py = np.asarray(px, float), np.asarray(py, float)
    fx = (px - x[0]) / (x[1] - x[0])
    fy = (py - y[0]) / (y[1] - y[0])
    i0 = np.clip(np.floor(fx).astype(int), 0, x.size - 2)
    j0 = np.clip(np.floor(fy).astype(int), 0, y.size - 2)
    tx, ty = fx - i0, fy - j0
    out_of = (fx < -0.5) | (fx > x.size - 0.5) | (fy < -0.5) | (fy > y.size - 0.5)
    tx, ty = np.clip(tx, 0.0, 1.0), np.clip(ty, 0.0, 1.0)
    num = np.zeros(px.shape)
    den = np.zeros(px.shape)
    for di, wx in ((0, 1 - tx), (1, tx)):
        for dj, wy in ((0, 1 - ty), (1, ty)):
            v = values[i0 + di, j0 + dj]
            w = wx * wy * np.isfinite(v)
            num += w * np.nan_to_num(v)
            den += w
    with np.errstate(invalid="ignore", divide="ignore"):
        out = num / den
    out[(den < 1e-9) | out_of] = np.nan
    return out


def mean_fields(fields, start: float, end: float | None = None) -> dict:
    """Time means of u, v and the water fraction of a run's gridded fields (Dataset with time, x,
    y) over start <= t <= end; water fraction NaN (no particles / no cell) counts as air above
    the water, so it is kept NaN here and read as 0 along the bed normals."""
    t = fields["time"].values
    sel = (t >= start - 1e-9) & (t <= (np.inf if end is None else end) + 1e-9)
    out = {"x": fields["x"].values, "y": fields["y"].values, "samples": int(sel.sum()),
           "window": [float(t[sel].min()), float(t[sel].max())] if sel.any() else [np.nan, np.nan]}
    for name in ("u", "v", "alpha_water"):
        data = fields[name].transpose("time", "x", "y").values[sel]
        with warnings.catch_warnings():   # a column of cells inside a step is NaN at every time
            warnings.simplefilter("ignore", RuntimeWarning)
            out[name] = np.nanmean(data, axis=0) if sel.any() else np.full(data.shape[1:], np.nan)
    return out


def normal_profiles(mean: dict, st: dict, n_max: float = 0.1, dn: float = 0.001) -> dict:
    """The mean flow along each station's bed normal, n = 0 .. n_max every dn: velocity along
    the bed (u_t) and the water fraction (NaN read as 0, no water there)."""
    n = np.arange(0.0, n_max + 1e-12, dn)
    px = st["origin"][:, 0, None] + n[None] * st["normal"][:, 0, None]
    py = st["origin"][:, 1, None] + n[None] * st["normal"][:, 1, None]
    u = bilinear(mean["u"], mean["x"], mean["y"], px, py)
    v = bilinear(mean["v"], mean["x"], mean["y"], px, py)
    alpha = np.nan_to_num(bilinear(mean["alpha_water"], mean["x"], mean["y"], px, py), nan=0.0)
    ut = u * st["tangent"][:, 0, None] + v * st["tangent"][:, 1, None]
    return {"n": n, "u_t": ut, "alpha": alpha}


def surface_height(n, alpha, level: float = 0.5) -> np.ndarray:
    """Per station: the distance from the bed where the water fraction last falls through
    ``level`` (linear between samples); NaN where it never reaches it."""
    out = np.full(alpha.shape[0], np.nan)
    for i, a in enumerate(alpha):
        wet = np.flatnonzero(a >= level)
        if wet.size == 0:
            continue
        j = wet[-1]
        if j + 1 >= a.size:
            out[i] = n[-1]
            continue
        out[i] = n[j] + (a[j] - level) / (a[j] - a[j + 1]) * (n[j + 1] - n[j])
    return out


def boundary_layer(n, u_t, surface, share: float = 0.99) -> np.ndarray:
    """Per station: the first distance from the bed at which u_t reaches ``share`` of its
    largest value below the surface (issue 9: the boundary layer's outer edge); NaN where the
    profile has no water."""
    out = np.full(u_t.shape[0], np.nan)
    for i, (u, top) in enumerate(zip(u_t, surface)):
        inside = np.isfinite(u) & (n <= top) if np.isfinite(top) else np.zeros(n.size, bool)
        if not inside.any():
            continue
        peak = np.nanmax(np.where(inside, u, -np.inf))
        if not np.isfinite(peak) or peak <= 0:
            continue
        out[i] = n[np.flatnonzero(inside & (u >= share * peak))[0]]
    return out


def cavities(mean: dict, geom: dict) -> list[dict]:
    """Per step cavity (the triangle under the pseudo-bottom between two edges): the
    recirculation from the stream function of the mean flow, psi(x, y) = integral of u dy up
    from the tread (psi = 0 on the tread; the mean flow is divergence-free, so psi is 0 on the
    riser too), its vortex centre (where psi is extreme) and strength (psi there, the
    recirculating discharge, m2/s), and the air it holds (the cavity's area times its mean air
    fraction, m2 per m of width)."""
    x, y = mean["x"], mean["y"]
    dx, dy = x[1] - x[0], y[1] - y[0]
    out = []
    for k in range(1, geom["steps"] + 1):
        (x0, y_top), (x1, y_bed) = geom["edges"][k - 1], geom["edges"][k]
        cols = np.flatnonzero((x > x0) & (x < x1))
        rows = np.flatnonzero(y > y_bed)
        pb = y_top - (x[cols] - x0) * math.tan(geom["theta"])          # pseudo-bottom over each column
        inside = (y[None, rows] < pb[:, None])
        u = np.nan_to_num(mean["u"][np.ix_(cols, rows)])
        psi = np.cumsum(u * dy, axis=1) - 0.5 * u * dy                   # at the cell centres
        psi = np.where(inside, psi, np.nan)
        air = np.where(inside, 1.0 - np.clip(np.nan_to_num(mean["alpha_water"][np.ix_(cols, rows)], nan=0.0), 0, 1),
                       np.nan)
        area = 0.5 * (x1 - x0) * (y_top - y_bed)
        if not np.isfinite(psi).any():
            out.append({"step": k, "centre": [np.nan, np.nan], "psi": np.nan, "air_area": np.nan,
                        "air_fraction": np.nan, "area": area})
            continue
        i, j = np.unravel_index(np.nanargmin(psi), psi.shape)     # clockwise: psi < 0 under a stream going right
        frac = float(np.nanmean(air))
        out.append({"step": k, "centre": [float(x[cols[i]]), float(y[rows[j]])], "psi": float(psi[i, j]),
                    "air_fraction": frac, "air_area": frac * area, "area": area,
                    "cells": int(inside.sum()), "cell_area": dx * dy})
    return out


def flow_summary(fields, start: float, end: float | None = None, params: dict | None = None,
                 spacing: float = 0.01) -> dict:
    """Everything the report compares, from one run's gridded fields: stations along the path
    (distance, surface height, boundary-layer edge), the velocity profiles normal to the
    pseudo-bottom at each step edge, the cavities, and the mean fields themselves."""
    geom = geometry(params)
    mean = mean_fields(fields, start, end)
    st = stations(geom, spacing)
    prof = normal_profiles(mean, st)
    surface = surface_height(prof["n"], prof["alpha"])
    edge_st = {"origin": geom["edges"], "normal": np.repeat(geom["normal"][None], len(geom["edges"]), 0),
               "tangent": np.repeat(geom["tangent"][None], len(geom["edges"]), 0)}
    edge = normal_profiles(mean, edge_st)
    return {
        "geometry": geom, "mean": mean, "stations": st, "surface": surface,
        "boundary_layer": boundary_layer(prof["n"], prof["u_t"], surface),
        "edge_n": edge["n"], "edge_u_t": edge["u_t"], "edge_alpha": edge["alpha"],
        "edge_surface": surface_height(edge["n"], edge["alpha"]),
        "cavities": cavities(mean, geom),
    }


# issue 25 item 6: the noise of a time-mean metric, from the statistics window cut into this many
# batches of consecutive samples (3: about ten samples of 0.05 s each over the default profile's
# 1.0-2.5 s; two batches give a single difference, more batches fewer samples each)
NOISE_BATCHES = 3


def batch_summaries(fields, start: float, params: dict | None = None, batches: int = NOISE_BATCHES) -> list[dict]:
    """``flow_summary`` over each of ``batches`` runs of consecutive samples from ``start`` to the end
    (fewer where there are fewer samples; none under two)."""
    t = fields["time"].values
    times = t[t >= start - 1e-9]
    if times.size < 2 * batches:
        batches = times.size // 2
    if batches < 2:
        return []
    return [flow_summary(fields, float(part[0]), float(part[-1]), params=params)
            for part in np.array_split(np.sort(times), batches)]


def batch_noise(values) -> float:
    """One standard deviation of a time-mean metric from its values over the batches: their scatter
    over the square root of their number (the metric over the whole window is, to first order, their
    mean); NaN under two finite values."""
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], float)
    return float(np.std(v, ddof=1) / math.sqrt(v.size)) if v.size >= 2 else float("nan")


def surface_difference(a: dict, b: dict, over: float) -> float:
    """Mean |surface height a - b| over the stations both have (over ``over``, e.g. the step height)."""
    d = np.abs(a["surface"] - b["surface"])
    return float(np.nanmean(d) / over) if np.isfinite(d).any() else float("nan")


def edge_profile_difference(a: dict, b: dict, edges=(1, 2, 3, 4)) -> float:
    """Relative L2 of u_t at the step edges ``edges``, over the water of ``b`` (below its
    surface at each edge): sqrt(sum (a - b)^2 / sum b^2)."""
    num = den = 0.0
    for k in edges:
        top = b["edge_surface"][k]
        if not np.isfinite(top):
            continue
        sel = (b["edge_n"] <= top) & np.isfinite(a["edge_u_t"][k]) & np.isfinite(b["edge_u_t"][k])
        num += float(np.sum((a["edge_u_t"][k][sel] - b["edge_u_t"][k][sel]) ** 2))
        den += float(np.sum(b["edge_u_t"][k][sel] ** 2))
    return math.sqrt(num / den) if den > 0 else float("nan")


# ------------------------------------------------------------------ the workflow's metrics
def pass_time(params: dict | None = None) -> float:
    """One pass over the chute and the tail at the inflow's mean speed (s)."""
    return regime(params)["pass_time"]


def run_quantities(run, par: dict, start: float) -> dict:
    """What the metrics of one ``validation.scoring.compare.Run`` need, computed once and kept on it:
    the flow summary over t >= start, and the flux balance over the same window (SPH: the
    water ledgers; OpenFOAM: in - out = rho dV/dt from the case's water volume, against rho q),
    each with its own noise (``<name>_noise``, one standard deviation; issue 25 item 6)."""
    if "stepped_spillway" in run.cache:
        return run.cache["stepped_spillway"]
    params = {k: par[k] for k in TWIN if k in par}
    out = {"summary": flow_summary(run.fields, start, params=params)}
    # the same over batches of the window: the noise of the metrics on the time-mean flow
    out["batches"] = batch_summaries(run.fields, start, params=params)
    passes = pass_time(params)
    t_end = float(run.fields["time"].values.max())
    out["window"] = [start, t_end]
    out["window_passes"] = (t_end - start) / passes
    if run.solver == "sph" and run.run_dir is not None:
        book = ledger(run.run_dir)
        t, w = book["time"], book["water"]
        steady = steady_window(t, w["mass_in"], w["mass_out"], STEADY_WINDOW_PASSES * passes)
        sel = t >= start - 1e-9
        if sel.sum() >= 2:
            a, b = np.flatnonzero(sel)[[0, -1]]
            f_in = (w["mass_in"][b] - w["mass_in"][a]) / (t[b] - t[a])
            f_out = (w["mass_out"][b] - w["mass_out"][a]) / (t[b] - t[a])
            out["flux_in"], out["flux_out"] = float(f_in), float(f_out)
            out["flux_imbalance"] = abs(f_in - f_out) / abs(f_in)
            out["flux_imbalance_noise"] = imbalance_noise(w["mass_in"], a, b, steady["sigma_change"])
        t0 = steady["start"]
        to_passes = lambda t0: (t[-1] - t0) / passes if math.isfinite(t0) else 0.0  # noqa: E731
        out["steady_start"] = t0
        out["steady_start_band"] = steady["band"]
        out["held_change_noise"] = steady["sigma_change"]
        out["steady_passes"] = to_passes(t0)
        # how far one standard deviation of every window's noise moves it, up or down
        out["steady_passes_noise"] = (0.5 * abs(to_passes(steady["band"][0]) - to_passes(steady["band"][1]))
                                      if math.isfinite(steady["sigma_change"]) else float("nan"))
        phases = run.info.get("mass_balance", {}).get("phases", {})
        res = [abs(b["residual"]) / max(abs(b["initial"]) + abs(b["inflow"]), 1e-300) for b in phases.values()]
        out["mass_residual"] = max(res) if res else float("nan")
    elif "water_volume" in run.fields:
        vol = run.fields["water_volume"]
        t = vol["time"].values
        sel = t >= start - 1e-9
        if sel.sum() >= 2:
            a, b = np.flatnonzero(sel)[[0, -1]]
            rate = (float(vol.values[b]) - float(vol.values[a])) / (t[b] - t[a])     # m2/s = (in - out) / rho
            q = regime(params)["q"]
            out["flux_imbalance"] = abs(rate) / q
            # the case's water volume (VOF: no clumps) scatters about its line over the window; the
            # endpoints' difference twice that, against the water let in
            sigma_v = residual_std(t[a:b + 1], np.asarray(vol.values, float)[a:b + 1])
            out["flux_imbalance_noise"] = math.sqrt(2.0) * sigma_v / (q * (t[b] - t[a]))
    run.cache["stepped_spillway"] = out
    return out

def steadiness(run_dir, start: float, params: dict | None = None, thresholds: dict | None = None) -> dict:
    """One SPH run folder's steady window and flux balance by issue 9's hard rule (k = 0) and by
    ``steady_window`` (k = NOISE_K), each metric with its noise and its verdict state
    (``validation.metrics.state``) against ``thresholds`` {flux, passes} (config
    ``stepped_spillway.metrics``): what ``python -m validation.benchmarks.stepped_spillway steady`` prints."""
    from validation import metrics as M

    thresholds = thresholds or {}
    passes = pass_time(params)
    book = ledger(run_dir)
    t, w = book["time"], book["water"]
    window = STEADY_WINDOW_PASSES * passes
    new = steady_window(t, w["mass_in"], w["mass_out"], window)
    old = steady_window(t, w["mass_in"], w["mass_out"], window, k=0.0)
    to_passes = lambda t0: (t[-1] - t0) / passes if math.isfinite(t0) else 0.0  # noqa: E731
    out = {"run": str(run_dir), "samples": int(t.size), "end": float(t[-1]) if t.size else float("nan"),
           "held_change_noise": new["sigma_change"]}
    f = new["fluxes"]
    ok = np.isfinite(f["imbalance"])
    signed = (f["in"][ok] - f["out"][ok]) / f["in"][ok]
    out["windows"] = int(ok.sum())
    # the windows' own scatter beside the noise steady_window reads from it
    out["window_imbalance_std"] = float(np.std(signed, ddof=1)) if ok.sum() > 1 else float("nan")
    out["window_noise"] = float(np.nanmedian(new["noise"])) if np.isfinite(new["noise"]).any() else float("nan")
    out["windows_over_tolerance"] = int(np.sum(f["imbalance"][ok] > STEADY_TOLERANCE))
    for name, r in (("old", old), ("new", new)):
        p = to_passes(r["start"])
        noise = 0.5 * abs(to_passes(r["band"][0]) - to_passes(r["band"][1])) if name == "new" else None
        out[name] = {"steady_start": r["start"], "steady_start_band": r["band"] if name == "new" else None,
                     "steady_passes": p, "steady_passes_noise": noise,
                     "state": M.state(p, thresholds.get("passes"), "min", noise)}
    sel = np.flatnonzero(t >= start - 1e-9)
    if sel.size >= 2:
        a, b = sel[[0, -1]]
        f_in, f_out = (w["mass_in"][b] - w["mass_in"][a]), (w["mass_out"][b] - w["mass_out"][a])
        value = abs(f_in - f_out) / abs(f_in)
        noise = imbalance_noise(w["mass_in"], a, b, new["sigma_change"])
        out["flux_imbalance"], out["flux_imbalance_noise"] = float(value), noise
        out["old"]["flux_state"] = M.state(value, thresholds.get("flux"), "max")
        out["new"]["flux_state"] = M.state(value, thresholds.get("flux"), "max", noise)
    return out


def _main(argv=None) -> int:
    import argparse
    import json

    import yaml

    p = argparse.ArgumentParser(prog="python -m validation.benchmarks.stepped_spillway",
                                description="The regime numbers (no arguments), or `steady RUN_DIR...`: each SPH "
                                            "run's steady window and flux balance, issue 9's hard rule and "
                                            "steady_window's, with their noise and verdicts (JSON lines).")
    p.add_argument("command", nargs="?", choices=("regime", "steady"), default="regime")
    p.add_argument("runs", nargs="*")
    p.add_argument("--config", default=str(Path(__file__).resolve().parents[2] / "config" / "config.yaml"),
                   help="the profile whose statistics.start and thresholds are used (default config/config.yaml)")
    a = p.parse_args(argv)
    if a.command == "regime":
        for key, value in regime().items():
            print(f"{key:32s} {value:.6g}" if isinstance(value, float) else f"{key:32s} {value}")
        return 0
    bench = yaml.safe_load(Path(a.config).read_text())["benchmarks"]["stepped_spillway"]
    kinds = {m["kind"]: m.get("threshold") for m in bench["metrics"]}
    thresholds = {"flux": kinds.get("spillway_flux_balance"), "passes": kinds.get("spillway_steady_passes")}
    start = float(bench.get("statistics", {}).get("start", 0.0))
    params = {k: v for k, v in bench.get("parameters", {}).items() if k in TWIN}
    for run_dir in a.runs:
        print(json.dumps(steadiness(run_dir, start, params, thresholds)))
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
