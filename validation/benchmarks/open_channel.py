"""The open_channel benchmark: its quantities for one run of either solver.

The laminar layer of ``laminar_channel`` (H = 0.02 m, nu = 5e-3 m2/s, 15 degree
slope) between an inflow at x = 0, where the analytic profile and depth are
imposed, and an outflow at x = L.  What is measured (``validation.scoring.compare``
turns each into a metric kind ``open_channel_*``):

===============  ===========================================  ==========================================
quantity         SPH (the snapshots and run.json)             OpenFOAM (fields.nc on the shared grid)
===============  ===========================================  ==========================================
u_profile        fluid particles within r0 of x = L/2, time-  time-mean u on the grid, interpolated to
                 mean residual against u(y) per r0-row        x = L/2, against u(y) (relative L2)
                 (:func:`metrics.particle_profile_error`)
depth            highest fluid particle + r0/2 per 2 r0 bin,  0: the twin's rigid slip lid is at y = H
                 time-mean, max |h(x) - H| / H                by construction
flux in, out     attributes mass_in, mass_out (cumulative):   rho0 times the time-mean sampled u
                 their rise over the window / its length      integrated over y on the first and last
                 ("endpoints"), or their least-squares slope  grid columns (x near 0 and L)
                 over it ("fit")
mass_balance     run.json mass_balance: |initial + inflow -   not applicable (incompressible)
                 outflow - final| / initial
number_density   sum of W at the fluid particles within h of  not applicable
                 the inlet / the same within h of L/2, - 1
===============  ===========================================  ==========================================

The window is the benchmark's ``statistics.start`` to the end of the run.  The
snapshot contract (the lead's ``sph/scenes/open_channel.yaml``): per particle
``x y u v rho p mass phase id kind`` (kind 0 fluid, 1 inflow buffer, 2
outflow buffer), attributes ``time mass_in mass_out`` (kg per metre of span).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from sph.output import snapshots as run_snapshots
from validation import metrics as M

VARIABLES = ("x", "y", "u", "kind")


def snapshot_paths(run_dir) -> list[Path]:
    return run_snapshots(run_dir)


def _time(path) -> float:
    with xr.open_dataset(path) as s:
        return float(s.attrs.get("time", np.nan))


def read_snapshot(path, variables=VARIABLES) -> dict:
    """The named variables (those present) of one snapshot as numpy arrays, plus
    ``attrs`` (time, mass_in, mass_out, ...)."""
    with xr.open_dataset(path) as s:
        out = {v: s[v].values for v in variables if v in s}
        out["attrs"] = dict(s.attrs)
    return out


class _Snap(dict):
    """A dict of arrays whose ``attrs`` the metric functions read."""

    @property
    def attrs(self):
        return self["attrs"]


def window_snapshots(run_dir, start=0.0, end=None):
    """The snapshots with start <= time <= end, one at a time (lists of arrays, not Datasets)."""
    for path in snapshot_paths(run_dir):
        t = _time(path)
        if t >= start - 1e-12 and (end is None or t <= end + 1e-12):
            yield _Snap(read_snapshot(path))


def ledger(run_dir) -> dict:
    """time, mass_in, mass_out of every snapshot (the attributes only)."""
    rows = []
    for path in snapshot_paths(run_dir):
        with xr.open_dataset(path) as s:
            rows.append([float(s.attrs.get(k, np.nan)) for k in ("time", "mass_in", "mass_out")])
    arr = np.array(rows, dtype=float).reshape(-1, 3)
    order = np.argsort(arr[:, 0])
    return {"time": arr[order, 0], "mass_in": arr[order, 1], "mass_out": arr[order, 2]}


def _get(d, path, default=None):
    for key in path.split("."):
        if not isinstance(d, dict) or key not in d:
            return default
        d = d[key]
    return d


def lengths(info: dict, first_snapshot: dict | None, rho0: float) -> tuple[float, float]:
    """(r0, h) of an SPH run: the resolved scene's particles.spacing and
    h_over_spacing (default 1.3), else r0 = sqrt(mass / rho0) from the particles (2D)."""
    scene = info.get("scene", {}) if info else {}
    spacing = _get(scene, "particles.spacing")
    if spacing is None and first_snapshot is not None and "mass" in first_snapshot:
        spacing = float(np.sqrt(np.median(first_snapshot["mass"]) / rho0))
    if spacing is None:
        return float("nan"), float("nan")
    return float(spacing), float(_get(scene, "particles.h_over_spacing", 1.3)) * float(spacing)


def sph_quantities(run_dir, info: dict, par: dict, start: float) -> dict:
    """Every open-channel quantity of an SPH run (see the module's table)."""
    H, nu = par["depth"], par["nu"]
    g, slope, rho0 = par.get("g", 9.81), par.get("slope_deg", 15.0), par.get("rho0", 1000.0)
    L = par.get("L", 0.1)
    paths = snapshot_paths(run_dir)
    first = read_snapshot(paths[0], VARIABLES + ("mass",)) if paths else None
    r0, h = lengths(info, first, rho0)
    snaps = list(window_snapshots(run_dir, start))
    out = {"spacing": r0, "h": h, "snapshots": len(snaps)}
    if not np.isfinite(r0):  # no scene spacing and no particle mass: nothing to bin by
        snaps = []
    out["u_profile"] = M.particle_profile_error(snaps, H, nu, g, slope, x0=0.5 * L, half_width=r0, bin_width=r0)
    out["depth"] = M.depth_error(snaps, H, r0, L)
    book = ledger(run_dir)
    reference = rho0 * M.open_channel_flux(H, nu, g, slope)
    out["flux_reference"] = reference
    for method in ("endpoints", "fit"):
        rates = M.flux_rates(book["time"], book["mass_in"], book["mass_out"], t1=start, method=method)
        out[f"flux_in_{method}"], out[f"flux_out_{method}"] = rates["in"], rates["out"]
        out.update({f"flux_{k}_{method}": v for k, v in M.flux_balance(rates["in"], rates["out"], reference).items()})
    out["mass_balance"] = M.mass_balance_residual((info or {}).get("mass_balance", {}))
    density = M.inlet_number_density_deficit(snaps, h, L)
    out.update(number_density_inlet=density["inlet"], number_density_interior=density["interior"],
               number_density=density["deficit"])
    return out


def foam_quantities(fields: xr.Dataset, statistics: xr.Dataset, par: dict) -> dict:
    """Every open-channel quantity of an OpenFOAM run on the shared grid (see the module's table)."""
    H, nu = par["depth"], par["nu"]
    g, slope, rho0 = par.get("g", 9.81), par.get("slope_deg", 15.0), par.get("rho0", 1000.0)
    L = par.get("L", 0.1)
    out = {"depth": 0.0, "mass_balance": float("nan"), "number_density": float("nan")}
    u = statistics["u_mean"] if "u_mean" in statistics else None
    if u is None:
        nan = float("nan")
        return dict(out, u_profile=nan, flux_in=nan, flux_out=nan, **{
            f"flux_{k}{m}": nan for k in ("in_vs_out", "in_vs_analytic", "out_vs_analytic")
            for m in ("", "_endpoints", "_fit")})
    if "z" in u.dims:
        u = u.mean("z")
    u = u.transpose("x", "y")
    y = u["y"].values
    x = u["x"].values
    mid = np.array([np.interp(0.5 * L, x, column) for column in u.values.T])  # linear in x (numpy: no scipy)
    inside = (y > 0) & (y < H)
    out["u_profile"] = M.relative_l2(mid[inside], M.laminar_open_channel_u(y[inside], H, nu, g, slope))
    flux_in = M.gridded_flux(u.isel(x=0).values, y, rho0)
    flux_out = M.gridded_flux(u.isel(x=-1).values, y, rho0)
    reference = rho0 * M.open_channel_flux(H, nu, g, slope)
    out.update(flux_in=flux_in, flux_out=flux_out, flux_reference=reference,
               **{f"flux_{k}": v for k, v in M.flux_balance(flux_in, flux_out, reference).items()})
    for method in ("endpoints", "fit"):  # one time-mean field: the same either way
        out.update({f"flux_{k}_{method}": out[f"flux_{k}"] for k in ("in_vs_out", "in_vs_analytic", "out_vs_analytic")})
    return out


def quantities(run, par: dict, start: float) -> dict:
    """The quantities of a ``validation.scoring.compare.Run``, computed once and kept on it."""
    if "open_channel" not in run.cache:
        if run.solver == "sph":
            run.cache["open_channel"] = sph_quantities(run.run_dir, run.info, par, start)
        else:
            run.cache["open_channel"] = foam_quantities(run.fields, run.statistics, par)
    return run.cache["open_channel"]


def depth_profile(run_dir, info: dict, par: dict, start: float):
    """(x bin centres, time-mean depth) of an SPH run over the window, for the report."""
    rho0, L = par.get("rho0", 1000.0), par.get("L", 0.1)
    paths = snapshot_paths(run_dir)
    if not paths:
        return None, None
    r0, _ = lengths(info, read_snapshot(paths[0], VARIABLES + ("mass",)), rho0)
    rows, xc = [], None
    for s in window_snapshots(run_dir, start):
        xc, d = M.free_surface_depth(s["x"], s["y"], M._kind(s), r0, L)
        rows.append(d)
    if not rows:
        return None, None
    rows = np.array(rows)
    seen = np.isfinite(rows).any(axis=0)
    mean = np.full(rows.shape[1], np.nan)
    mean[seen] = np.nanmean(rows[:, seen], axis=0)
    return xc, mean
