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


def open_channel_flux(depth, nu, g=9.81, slope_deg=15.0):
    """q = g sin(theta) H^3 / (3 nu): the flux per unit width of ``laminar_open_channel_u``
    (m2/s; times rho0 the mass flux per unit width, kg/(m s)).  1.354e-3 m2/s for the
    benchmarks' fluid (H = 0.02 m, nu = 5e-3 m2/s, 15 degrees)."""
    return g * math.sin(math.radians(slope_deg)) * depth**3 / (3.0 * nu)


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
    """Least-squares slope p of log(err) = p log(dx) + c (needs >= 2 finite points).

    Only meaningful for an error against the solution the model converges to (its
    own converged solution, or an exact solution of the same equations): against a
    reference the model does not converge to, the slope measures nothing."""
    dx, err = np.asarray(dx, dtype=float), np.asarray(err, dtype=float)
    ok = np.isfinite(dx) & np.isfinite(err) & (dx > 0) & (err > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(dx[ok]), np.log(err[ok]), 1)[0])


# Orders accepted from the differences.  Below 0.5 the extrapolated error of the finest run,
# d / ((dx/dx_f)^p - 1), grows without bound as p -> 0 (an order of 0.17 from distances of
# 0.09 and 0.04 L "extrapolates" to an error of 0.73 L): such an order says the resolutions are
# not in the asymptotic range, not that the error is large.
RICHARDSON_MIN_ORDER = 0.5
RICHARDSON_MAX_ORDER = 10.0


def richardson(dx, difference, dx_finest, min_order=RICHARDSON_MIN_ORDER, max_order=RICHARDSON_MAX_ORDER) -> dict:
    """Observed order and discretisation errors from differences to the finest run.

    The model (generalised Richardson extrapolation, any refinement ratios): a run
    at spacing dx_i differs from the converged solution q* by c dx_i^p times one
    error shape, so its distance to the finest run is

        d_i = ||q_i - q_f|| = C (dx_i^p - dx_f^p),     C = ||c e|| > 0, p > 0,

    and its own discretisation error is e_i = C dx_i^p (the finest's, C dx_f^p).
    ``dx``, ``difference``: the coarser runs (d_i, finite, dx_i > dx_f).  Two
    coarser runs (three resolutions) fix p and C exactly: (dx_0^p - dx_f^p) /
    (dx_1^p - dx_f^p) = d_0 / d_1, a ratio that grows monotonically with p, solved
    by bisection; more runs fit p and C by least squares in log d.

    Returns {"order", "constant", "error" (e_i of the coarser runs, in order),
    "error_finest", "note"}; order NaN (and no errors) when fewer than two coarser
    runs, when the differences do not shrink towards the finest run, or when no
    p in [min_order, max_order] fits (``note`` says which, with the order found).
    """
    dx = np.asarray(dx, dtype=float)
    d = np.asarray(difference, dtype=float)
    nan = float("nan")
    out = {"order": nan, "constant": nan, "error": [nan] * len(dx), "error_finest": nan, "note": ""}
    ok = np.isfinite(dx) & np.isfinite(d) & (d > 0) & (dx > dx_finest)
    if ok.sum() < 2:
        out["note"] = "needs three resolutions (two runs coarser than the finest) with a finite difference"
        return out
    x, y = dx[ok] / dx_finest, d[ok]  # refinement ratios > 1

    def shape(p):
        return x**p - 1.0

    if ok.sum() == 2:
        i0, i1 = np.argsort(-x)  # coarsest first
        target = y[i0] / y[i1]
        ratio = lambda p: shape(p)[i0] / shape(p)[i1]  # noqa: E731
        if not target > math.log(x[i0]) / math.log(x[i1]):  # the ratio at p -> 0
            out["note"] = "the differences to the finest run do not shrink with dx (no positive order)"
            return out
        if target > ratio(max_order):
            out["note"] = f"the differences imply an order above {max_order:g}: not in the asymptotic range"
            return out
        lo, hi = 1e-9, max_order
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if ratio(mid) < target else (lo, mid)
        p = 0.5 * (lo + hi)
    else:
        grid = np.linspace(0.02, max_order, 2000)
        sse = []
        for p in grid:
            r = np.log(y) - np.log(shape(p))
            sse.append(np.sum((r - r.mean()) ** 2))
        p = float(grid[int(np.argmin(sse))])
        if p <= grid[0] or p >= grid[-1]:
            out["note"] = f"no order in (0, {max_order:g}] fits the differences to the finest run"
            return out
    if p < min_order:
        out["note"] = (f"order {p:.2f} below {min_order:g}: the resolutions are not in the asymptotic range "
                       "(the extrapolation would be unbounded)")
        return out
    C = float(np.exp(np.mean(np.log(y) - np.log(shape(p)))))  # dimensionless ratios: C in units of dx_f^p
    err = np.full(len(dx), nan)
    err[ok] = C * x**p
    out.update(order=float(p), constant=C / dx_finest**p, error=err.tolist(), error_finest=C)
    return out


def passes(value, threshold, sense="max") -> bool | None:
    """value <= threshold (sense "max") or >= threshold ("min"); None if undecidable."""
    if value is None or threshold is None or not np.isfinite(value):
        return None
    return bool(value <= threshold) if sense == "max" else bool(value >= threshold)


# A metric may carry its own noise: one standard deviation of its value over runs that differ only
# at round-off (a cold Numba cache against a cached one, another machine), measured from the run's
# own statistics (e.g. validation.benchmarks.stepped_spillway.steady_window).  A value within NOISE_BAND of
# them of its threshold is "within noise": its pass or fail is decided by round-off, and the report
# says so instead of either (issue 25 item 6).  2: a rerun's value lands on the other side of the
# threshold with a chance of 2.3 % or more inside the band (one-sided Gaussian), less outside it.
NOISE_BAND = 2.0


def within_noise(value, threshold, noise) -> bool:
    """|value - threshold| <= NOISE_BAND noise (False where any of them is not a finite number)."""
    vals = (value, threshold, noise)
    if any(v is None or isinstance(v, bool) or not np.isfinite(v) for v in vals):
        return False
    return bool(abs(value - threshold) <= NOISE_BAND * noise)


def state(value, threshold, sense="max", noise=None) -> str | None:
    """pass, fail, noise (within its own noise of the threshold, ``within_noise``) or None
    (undecidable: no value or no threshold)."""
    p = passes(value, threshold, sense)
    if p is None:
        return None
    if within_noise(value, threshold, noise):
        return "noise"
    return "pass" if p else "fail"


# ------------------------------------------------------------- open channel (particles)
#
# Functions of particle arrays, the snapshot contract of the open_channel scene:
# per particle x, y, u, kind (0 fluid, 1 inflow buffer, 2 outflow buffer); per snapshot
# the attributes time, mass_in, mass_out (cumulative, kg per metre of span); in run.json
# mass_balance = {initial, inflow, outflow, final, created, removed}.  A "snapshot" here
# is anything indexable by those names (an xarray Dataset or a dict of arrays), with
# ``attrs`` (or the keys "time", "mass_in", "mass_out") for the attributes.

FLUID, INFLOW_BUFFER, OUTFLOW_BUFFER = 0, 1, 2


def _kind(snap):
    """The per-particle kind, all fluid when the snapshot has none."""
    try:
        return np.asarray(snap["kind"]).astype(int)
    except KeyError:
        return np.zeros(len(np.asarray(snap["x"])), dtype=int)


def _attr(snap, name):
    attrs = getattr(snap, "attrs", None)
    if attrs is not None and name in attrs:
        return float(attrs[name])
    if isinstance(snap, dict) and name in snap:
        return float(np.asarray(snap[name]))
    return float("nan")


def cubic_spline_2d(r, h):
    """The 2D cubic spline of eq. (12) (support 2h), on numpy arrays (``sph.kernel.shape_on``)."""
    from sph import kernel

    cubic = kernel.CUBIC_SPLINE
    return kernel.sigma(2, cubic) / h**2 * kernel.shape_on(np.asarray(r, dtype=float) / h, cubic)


def particle_profile_error(snapshots, depth, nu, g=9.81, slope_deg=15.0, x0=0.05, half_width=0.002,
                           bin_width=0.001) -> float:
    """Relative L2 error of the time-mean u(y) of the fluid particles near x = x0.

    Fluid particles (kind 0) with |x - x0| <= ``half_width`` are put in bins of
    ``bin_width`` in y over [0, depth] (those above depth in the last bin); in each
    bin the residual u - u_ref(y) of every particle (u_ref the analytic
    ``laminar_open_channel_u`` at the particle's own y) is averaged over all
    particles of all snapshots.  The result is ||mean residual|| / ||mean u_ref||
    over the bins that hold particles: 0 for particles moving with the analytic
    profile wherever they sit, whatever their arrangement.
    """
    nbins = max(1, int(round(depth / bin_width)))
    res, ref, count = np.zeros(nbins), np.zeros(nbins), np.zeros(nbins)
    for snap in snapshots:
        x, y, u = (np.asarray(snap[k], dtype=float) for k in ("x", "y", "u"))
        sel = (_kind(snap) == FLUID) & (np.abs(x - x0) <= half_width) & np.isfinite(u)
        if not sel.any():
            continue
        b = np.clip((y[sel] / depth * nbins).astype(int), 0, nbins - 1)
        u_ref = laminar_open_channel_u(y[sel], depth, nu, g, slope_deg)
        res += np.bincount(b, u[sel] - u_ref, nbins)
        ref += np.bincount(b, u_ref, nbins)
        count += np.bincount(b, None, nbins)
    have = count > 0
    if not have.any():
        return float("nan")
    r, e = res[have] / count[have], ref[have] / count[have]
    return float(np.sqrt(np.sum(r**2)) / np.sqrt(np.sum(e**2)))


def free_surface_depth(x, y, kind, spacing, length, bin_width=None):
    """Depth along the channel from the particles: per x bin over [0, length], the
    highest fluid particle plus spacing/2 (a lattice row at H - r0/2 gives H).

    Returns (bin centres, depth); NaN in a bin without fluid particles.  The bins
    are ``bin_width`` wide (default 2 spacings, so that every bin holds a column
    however the particles are arranged).
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    bin_width = 2.0 * spacing if bin_width is None else bin_width
    if not (np.isfinite(bin_width) and bin_width > 0):
        raise ValueError(f"free_surface_depth needs a positive spacing or bin width, got {bin_width}")
    nbins = max(1, int(round(length / bin_width)))
    edges = np.linspace(0.0, length, nbins + 1)
    sel = (np.asarray(kind) == FLUID) & (x >= 0.0) & (x <= length) & np.isfinite(y)
    b = np.clip(np.searchsorted(edges, x[sel], side="right") - 1, 0, nbins - 1)
    top = np.full(nbins, -np.inf)
    np.maximum.at(top, b, y[sel])
    depth = np.where(np.isfinite(top), top + 0.5 * spacing, np.nan)
    return 0.5 * (edges[1:] + edges[:-1]), depth


def depth_error(snapshots, depth, spacing, length, bin_width=None) -> float:
    """max over x of |time-mean depth(x) - H| / H, from :func:`free_surface_depth`
    of every snapshot (NaN when no bin ever held a fluid particle)."""
    rows = np.array([free_surface_depth(s["x"], s["y"], _kind(s), spacing, length, bin_width)[1]
                     for s in snapshots])
    seen = np.isfinite(rows).any(axis=0) if rows.size else np.zeros(0, dtype=bool)
    if not seen.any():
        return float("nan")
    mean = np.nanmean(rows[:, seen], axis=0)
    return float(np.max(np.abs(mean - depth)) / depth)


def flux_rates(times, mass_in, mass_out, t1=None, t2=None, method="endpoints") -> dict:
    """Mean mass fluxes in and out over [t1, t2] from the cumulative ledgers
    (default window: all samples), kg/(m s) for 2D ledgers in kg/m.

    ``method`` "endpoints": (m(t_b) - m(t_a)) / (t_b - t_a) for the first and last
    sample t_a, t_b inside the window; "fit": the least-squares slope of m(t) over
    every sample inside it.  A particle ledger rises in steps of one particle's
    mass, so the endpoints carry the phase of the last crossings (a few particles
    at each end); the fit averages that over the window.
    """
    if method not in ("endpoints", "fit"):
        raise ValueError(f"method must be endpoints or fit, got {method!r}")
    t = np.asarray(times, dtype=float)
    m_in, m_out = np.asarray(mass_in, dtype=float), np.asarray(mass_out, dtype=float)
    lo = -np.inf if t1 is None else t1 - 1e-12
    hi = np.inf if t2 is None else t2 + 1e-12
    sel = np.flatnonzero((t >= lo) & (t <= hi) & np.isfinite(m_in) & np.isfinite(m_out))
    if len(sel) < 2:
        return {"in": float("nan"), "out": float("nan"), "t1": float("nan"), "t2": float("nan")}
    sel = sel[np.argsort(t[sel])]
    a, b = sel[0], sel[-1]
    dt = t[b] - t[a]
    if dt <= 0.0:
        return {"in": float("nan"), "out": float("nan"), "t1": float(t[a]), "t2": float(t[b])}
    if method == "fit":
        rate_in, rate_out = (float(np.polyfit(t[sel], m[sel], 1)[0]) for m in (m_in, m_out))
    else:
        rate_in, rate_out = float((m_in[b] - m_in[a]) / dt), float((m_out[b] - m_out[a]) / dt)
    return {"in": rate_in, "out": rate_out, "t1": float(t[a]), "t2": float(t[b])}


def flux_balance(rate_in, rate_out, reference) -> dict:
    """Relative flux errors: in against out (|in - out| / reference), and each of
    them against the reference (the analytic rho0 q)."""
    if not reference or not np.isfinite(reference):
        return {"in_vs_out": float("nan"), "in_vs_analytic": float("nan"), "out_vs_analytic": float("nan")}
    ref = abs(float(reference))
    return {"in_vs_out": abs(rate_in - rate_out) / ref,
            "in_vs_analytic": abs(rate_in - reference) / ref,
            "out_vs_analytic": abs(rate_out - reference) / ref}


def mass_balance_residual(ledger: dict) -> float:
    """|initial + inflow - outflow - final| / initial from run.json's ``mass_balance``
    (the fluid region's ledger; 0 to round-off when no mass is lost or made)."""
    try:
        initial = float(ledger["initial"])
        r = initial + float(ledger["inflow"]) - float(ledger["outflow"]) - float(ledger["final"])
    except (KeyError, TypeError, ValueError):
        return float("nan")
    return float(abs(r) / abs(initial)) if initial else float("nan")


def number_density_at_particles(x, y, targets, h) -> np.ndarray:
    """Particle number density sum_b W(r_ab, h) at the particles ``targets`` (an
    index or boolean mask), the sum over every particle given (buffers included:
    they are the neighbours of the fluid next to the inlet).  Brute force over the
    particles within 2h of the targets' bounding box."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    idx = np.flatnonzero(targets) if np.asarray(targets).dtype == bool else np.asarray(targets, dtype=int)
    if not len(idx):
        return np.zeros(0)
    tx, ty = x[idx], y[idx]
    near = ((x >= tx.min() - 2 * h) & (x <= tx.max() + 2 * h) & (y >= ty.min() - 2 * h) & (y <= ty.max() + 2 * h))
    sx, sy = x[near], y[near]
    out = np.empty(len(idx))
    for s in range(0, len(idx), 512):
        r = np.hypot(tx[s:s + 512, None] - sx[None, :], ty[s:s + 512, None] - sy[None, :])
        out[s:s + 512] = cubic_spline_2d(r, h).sum(axis=1)
    return out


def inlet_number_density_deficit(snapshots, h, length, band=None, x_inlet=0.0) -> dict:
    """Voids behind the inlet: the mean particle number density of the fluid particles
    within ``band`` (default h) downstream of the inlet against that of those within
    ``band`` of mid-length, time-averaged over the snapshots.

    Returns {"inlet", "interior", "deficit"} with deficit = |inlet / interior - 1|;
    a snapshot with no fluid particle in the inlet band counts as a void (number
    density 0 there).  Both bands span the whole depth, so bed and surface truncate
    both alike.
    """
    band = h if band is None else band
    inlet, interior = [], []
    for snap in snapshots:
        x, y = np.asarray(snap["x"], dtype=float), np.asarray(snap["y"], dtype=float)
        fluid = _kind(snap) == FLUID
        at_inlet = fluid & (x >= x_inlet) & (x < x_inlet + band)
        mid = fluid & (np.abs(x - 0.5 * length) < band)
        if not mid.any():
            continue
        interior.append(number_density_at_particles(x, y, mid, h).mean())
        inlet.append(number_density_at_particles(x, y, at_inlet, h).mean() if at_inlet.any() else 0.0)
    if not interior:
        return {"inlet": float("nan"), "interior": float("nan"), "deficit": float("nan")}
    n_in, n_mid = float(np.mean(inlet)), float(np.mean(interior))
    return {"inlet": n_in, "interior": n_mid, "deficit": abs(n_in / n_mid - 1.0)}


def gridded_flux(u, y, rho0=1.0) -> float:
    """rho0 times the integral of u over y of one sampled column on the cell-centred
    grid (midpoint rule: for the parabola 1/(8 n^2) above the exact flux)."""
    u, y = np.asarray(u, dtype=float), np.asarray(y, dtype=float)
    if len(y) < 2 or not np.isfinite(u).all():
        return float("nan")
    return float(rho0 * np.sum(u) * (y[1] - y[0]))
