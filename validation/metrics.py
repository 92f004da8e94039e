"""Comparison metrics: pure functions on numpy arrays / xarray objects.

Each returns plain floats (or a dict of them) so the workflow can write them
to JSON and test them against the thresholds of ``config/*.yaml``.
"""
from __future__ import annotations

import math

import numpy as np

# ------------------------------------------------------------- references

def laminar_open_channel_u(y, depth, nu, g=9.81, slope_deg=15.0):
    """u(y) = (g sin(theta)/nu)(H y - y^2/2): laminar open channel on a slope.

    Free surface at y = H, no slip at y = 0 (half plane Poiseuille; the paper's
    case 1; e.g. Morris, Fox & Zhu 1997 as its steady limit).
    """
    y = np.asarray(y, dtype=float)
    return g * math.sin(math.radians(slope_deg)) / nu * (depth * y - 0.5 * y**2)


def laminar_open_channel_startup(y, t, depth, nu, g=9.81, slope_deg=15.0, terms=200):
    """u(y, t) from rest: the series of Morris, Fox & Zhu (1997), J. Comput. Phys. 136, 214,
    for body-force Poiseuille flow between walls 0 and L, whose half L = 2H is the open channel:

        u = F/(2 nu) y (L - y) - sum_n 4 F L^2 / (nu pi^3 (2n+1)^3) sin(pi y (2n+1)/L)
                                 exp(-(2n+1)^2 pi^2 nu t / L^2),   F = g sin(theta)

    (reference_data/README.md).  At t -> inf it is ``laminar_open_channel_u``.
    """
    y = np.asarray(y, dtype=float)
    F = g * math.sin(math.radians(slope_deg))
    L = 2.0 * depth
    u = F / (2.0 * nu) * y * (L - y)
    for n in range(terms):
        k = 2 * n + 1
        u = u - 4.0 * F * L**2 / (nu * math.pi**3 * k**3) * np.sin(math.pi * y * k / L) * math.exp(
            -(k**2) * math.pi**2 * nu * t / L**2)
    return u


def hydrostatic_p(y, depth, rho0=1000.0, g=9.81, slope_deg=15.0):
    """p(y) = rho0 g cos(theta) (H - y): hydrostatic pressure across a sloping layer."""
    y = np.asarray(y, dtype=float)
    return rho0 * g * math.cos(math.radians(slope_deg)) * (depth - y)


def log_law(y_plus, kappa=0.41, B=5.2):
    """u+ = ln(y+)/kappa + B (log layer)."""
    return np.log(np.asarray(y_plus, dtype=float)) / kappa + B


def nezu_nakagawa_rms(y_over_h):
    """Open-channel turbulence intensities (Nezu & Nakagawa 1993, after Nezu 1977).

    u'/u* = 2.30 exp(-y/h), v'/u* = 1.27 exp(-y/h), w'/u* = 1.63 exp(-y/h),
    valid in the intermediate region, about 0.1 < y/h < 0.6.
    """
    e = np.exp(-np.asarray(y_over_h, dtype=float))
    return {"u": 2.30 * e, "v": 1.27 * e, "w": 1.63 * e}


def koshizuka_scaling(L=0.146, g=9.81):
    """(time factor, length factor): T = t sqrt(2g/L), Z = x/L."""
    return math.sqrt(2.0 * g / L), 1.0 / L


# ------------------------------------------------------------- errors

def _finite_pair(a, b):
    a = np.asarray(a, dtype=float).ravel()
    b = np.asarray(b, dtype=float).ravel()
    ok = np.isfinite(a) & np.isfinite(b)
    return a[ok], b[ok]


def relative_l2(sim, ref) -> float:
    """||sim - ref||_2 / ||ref||_2 over points where both are finite."""
    a, b = _finite_pair(sim, ref)
    norm = np.sqrt(np.sum(b**2))
    if not len(a) or norm == 0.0:
        return float("nan")
    return float(np.sqrt(np.sum((a - b) ** 2)) / norm)


def max_abs_error(sim, ref) -> float:
    a, b = _finite_pair(sim, ref)
    return float(np.max(np.abs(a - b))) if len(a) else float("nan")


def relative_max_error(sim, ref) -> float:
    """max |sim - ref| / max |ref|."""
    a, b = _finite_pair(sim, ref)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b))) if len(a) and np.any(b) else float("nan")


def rms_error(sim, ref) -> float:
    a, b = _finite_pair(sim, ref)
    return float(np.sqrt(np.mean((a - b) ** 2))) if len(a) else float("nan")


def profile_errors(sim, ref) -> dict:
    """Relative L2, relative max and max-abs error of a profile against a reference."""
    return {"rel_l2": relative_l2(sim, ref), "rel_max": relative_max_error(sim, ref), "max_abs": max_abs_error(sim, ref)}


def u_plus_error(y, u_mean, u_star, nu, y_plus_range=(30.0, 1e9), kappa=0.41, B=5.2) -> float:
    """Relative L2 of u+ = u/u* against the log law over y+ in ``y_plus_range``."""
    y_plus = np.asarray(y, dtype=float) * u_star / nu
    sel = (y_plus >= y_plus_range[0]) & (y_plus <= y_plus_range[1])
    return relative_l2(np.asarray(u_mean, dtype=float)[sel] / u_star, log_law(y_plus[sel], kappa, B))


def series_error(t, x, t_ref, x_ref) -> dict:
    """A time series against a reference series, compared at the reference times.

    The simulation is interpolated linearly to the reference times inside its
    own time span.  Returns rms, max-abs and relative-rms errors.
    """
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    t_ref, x_ref = np.asarray(t_ref, dtype=float), np.asarray(x_ref, dtype=float)
    ok = np.isfinite(t) & np.isfinite(x)
    t, x = t[ok], x[ok]
    if len(t) < 2:
        return {"rms": float("nan"), "max_abs": float("nan"), "rel_rms": float("nan"), "n": 0}
    order = np.argsort(t)
    t, x = t[order], x[order]
    inside = (t_ref >= t[0]) & (t_ref <= t[-1]) & np.isfinite(x_ref)
    if not inside.any():
        return {"rms": float("nan"), "max_abs": float("nan"), "rel_rms": float("nan"), "n": 0}
    xi = np.interp(t_ref[inside], t, x)
    d = xi - x_ref[inside]
    rms = float(np.sqrt(np.mean(d**2)))
    return {"rms": rms, "max_abs": float(np.max(np.abs(d))),
            "rel_rms": rms / float(np.sqrt(np.mean(x_ref[inside] ** 2))), "n": int(inside.sum())}


def band_fraction(t, x, t_ref, x_lo, x_hi) -> float:
    """Fraction of the reference times at which the simulation lies in [x_lo, x_hi]."""
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    t_ref = np.asarray(t_ref, dtype=float)
    inside = (t_ref >= np.nanmin(t)) & (t_ref <= np.nanmax(t))
    if not inside.any():
        return float("nan")
    xi = np.interp(t_ref[inside], t, x)
    return float(np.mean((xi >= np.asarray(x_lo)[inside]) & (xi <= np.asarray(x_hi)[inside])))


def surface_distance(a, b) -> float:
    """Mean symmetric nearest-point distance between two point sets (n, 2) (m).

    0 for identical curves; for two parallel lines a distance d apart, d.
    O(n m) memory-light loop over the smaller set's chunks.
    """
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    if not len(a) or not len(b):
        return float("nan")

    def one_way(p, q):
        out = np.empty(len(p))
        for s in range(0, len(p), 2048):
            d2 = ((p[s:s + 2048, None, :] - q[None, :, :]) ** 2).sum(-1)
            out[s:s + 2048] = np.sqrt(d2.min(axis=1))
        return out

    return float(0.5 * (one_way(a, b).mean() + one_way(b, a).mean()))


def mass_drift(mass) -> float:
    """max |m(t) - m(0)| / m(0) over a series."""
    m = np.asarray(mass, dtype=float)
    m = m[np.isfinite(m)]
    if not len(m) or m[0] == 0.0:
        return float("nan")
    return float(np.max(np.abs(m - m[0])) / abs(m[0]))


def observed_order(dx, err) -> float:
    """Least-squares slope p of log(err) = p log(dx) + c (needs >= 2 finite points)."""
    dx, err = np.asarray(dx, dtype=float), np.asarray(err, dtype=float)
    ok = np.isfinite(dx) & np.isfinite(err) & (dx > 0) & (err > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(dx[ok]), np.log(err[ok]), 1)[0])


def passes(value, threshold, sense="max") -> bool | None:
    """value <= threshold (sense "max") or >= threshold ("min"); None if undecidable."""
    if value is None or threshold is None or not np.isfinite(value):
        return None
    return bool(value <= threshold) if sense == "max" else bool(value >= threshold)
