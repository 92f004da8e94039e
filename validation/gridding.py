"""SPH run directory -> gridded xarray Datasets (the OpenFOAM reader's layout).

Reads the snapshots a ``sph run`` wrote (``snapshots/snap_NNNNNN.nc``, dim
``particle``) and interpolates them with eq. (18) (``sph.interpolation``)
onto the shared grid of ``sph/grid.py``.  The result has dims
``("time", "x", "y"[, "z"])`` and the variables of the OpenFOAM reader: u v
[w] p rho alpha_water, plus ``kernel_sum`` (sum m_b/rho_b W, a diagnostic
of kernel truncation).  Time statistics (``sph.statistics``) come out as
u_mean ... u_rms ... uv_mean on dims ("x", "y"[, "z"]).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr

from sph.interpolation import interpolate_to_points
from sph.statistics import StreamingStatistics
from sph.output import snapshots as run_snapshots
from sph.grid import AXES, grid_coords, grid_points

VELOCITY = ("u", "v", "w")
UNITS = {
    "u": ("m s-1", "velocity, x component"),
    "v": ("m s-1", "velocity, y component"),
    "w": ("m s-1", "velocity, z component"),
    "p": ("Pa", "pressure"),
    "rho": ("kg m-3", "density"),
    "alpha_water": ("1", "water volume fraction (interpolated phase indicator, unnormalised)"),
    "kernel_sum": ("1", "kernel sum sum_b m_b/rho_b W (1 inside the fluid)"),
}


def snapshot_paths(run_dir) -> list[Path]:
    return run_snapshots(run_dir)


def read_run(run_dir) -> dict:
    """The run's ``run.json`` (scene, particles, steps, wall time, status)."""
    return json.loads((Path(run_dir) / "run.json").read_text())


def _get(d: dict, path: str, default=None):
    for key in path.split("."):
        if not isinstance(d, dict) or key not in d:
            return default
        d = d[key]
    return d


def smoothing_length(scene: dict) -> float:
    """h = particles.h_over_spacing (default 1.3, as in the paper) * particles.spacing."""
    spacing = _get(scene, "particles.spacing")
    if spacing is None:
        raise KeyError("scene lacks particles.spacing; cannot set the interpolation's smoothing length")
    return float(_get(scene, "particles.h_over_spacing", 1.3)) * float(spacing)


def periodic_axes(scene: dict, dim: int) -> dict[int, tuple[float, float]]:
    """Periodic axes of a scene as {axis index: (lo, hi)}.

    Reads ``domain.periodic`` (one boolean per axis, e.g. [true, false]) or a
    list of axis names / a mapping {x: true} under ``domain.periodic`` or
    ``boundaries.periodic``.
    """
    periodic = _get(scene, "domain.periodic") or _get(scene, "boundaries.periodic") or []
    if isinstance(periodic, dict):
        periodic = [a for a, on in periodic.items() if on]
    elif periodic and all(isinstance(p, bool) for p in periodic):
        periodic = [AXES[i] for i, on in enumerate(periodic) if on]
    lo, hi = _get(scene, "domain.lo"), _get(scene, "domain.hi")
    if not periodic or lo is None or hi is None:
        return {}
    return {AXES.index(a): (float(lo[AXES.index(a)]), float(hi[AXES.index(a)])) for a in periodic if AXES.index(a) < dim}


def _particle_arrays(snap: xr.Dataset):
    dim = 3 if "z" in snap else 2
    positions = np.stack([snap[a].values for a in AXES[:dim]], axis=1)
    names = [c for c in VELOCITY[:dim]] + ["p", "rho"]
    values = np.stack([snap[n].values.astype(float) for n in names], axis=1)
    phase = snap["phase"].values if "phase" in snap else np.zeros(len(positions), dtype=int)
    return dim, positions, names, values, snap["mass"].values, snap["rho"].values, (phase == 0).astype(float)


def grid_snapshot(snap: xr.Dataset, spec: dict, h: float, normalisation="shepard", periodic=None,
                  kernel_name="cubic_spline") -> dict:
    """Interpolate one snapshot onto the grid: {name: array on the grid shape}, with the run's kernel."""
    dim, positions, names, values, mass, rho, water = _particle_arrays(snap)
    coords = grid_coords(spec)
    if len(coords) != dim:
        raise ValueError(f"grid has axes {list(coords)} but the snapshot is {dim}D")
    shape = tuple(len(c) for c in coords.values())
    fields, ksum, alpha = interpolate_to_points(
        grid_points(spec), positions, mass, rho, values, h,
        water=water, normalisation=normalisation, periodic=periodic, kernel_name=kernel_name,
    )
    out = {n: fields[:, i].reshape(shape) for i, n in enumerate(names)}
    out["alpha_water"] = alpha.reshape(shape)
    out["kernel_sum"] = ksum.reshape(shape)
    return out


def _annotate(ds: xr.Dataset) -> xr.Dataset:
    for name, var in ds.data_vars.items():
        base = name.split("_")[0] if name not in UNITS else name
        if name in UNITS:
            var.attrs.update(units=UNITS[name][0], long_name=UNITS[name][1])
        elif name.endswith("_mean") and len(base) == 2 and all(c in VELOCITY for c in base):
            var.attrs.update(units="m2 s-2", long_name=f"mean product of fluctuations <{base[0]}'{base[1]}'>")
        elif base in UNITS:
            kind = "time mean" if name.endswith("_mean") else "RMS fluctuation"
            var.attrs.update(units=UNITS[base][0], long_name=f"{kind} of {UNITS[base][1]}")
    for a in ds.coords:
        ds[a].attrs.update(units="s" if a == "time" else "m")
    return ds


def grid_run(run_dir, spec: dict, normalisation="shepard", stats_start=0.0, stats_interval=0.0,
             time_window=None) -> tuple[xr.Dataset, xr.Dataset]:
    """All snapshots of a run on the grid, and their streaming time statistics.

    Returns (fields, statistics): fields has dims (time, x, y[, z]); the
    statistics are taken over snapshots with time >= stats_start, no closer
    than stats_interval apart.  ``time_window`` = (t0, t1) limits the
    snapshots gridded (statistics still see every due snapshot).
    """
    info = read_run(run_dir)
    scene = info.get("scene", {})
    h = smoothing_length(scene)
    coords = grid_coords(spec)
    dims = tuple(coords)
    shape = tuple(len(c) for c in coords.values())
    dim = len(dims)
    periodic = periodic_axes(scene, dim)
    vel = list(VELOCITY[:dim])
    stats = StreamingStatistics(vel + ["p", "rho", "alpha_water"], shape,
                                pairs=[("u", "v")] + ([("u", "w"), ("v", "w")] if dim == 3 else []),
                                start_time=stats_start, interval=stats_interval)
    times, frames = [], []
    for path in snapshot_paths(run_dir):
        with xr.open_dataset(path) as snap:
            snap = snap.load()
        t = float(snap.attrs.get("time", np.nan))
        want_frame = time_window is None or (time_window[0] - 1e-12 <= t <= time_window[1] + 1e-12)
        if not (want_frame or stats.due(t)):
            continue
        g = grid_snapshot(snap, spec, h, normalisation, periodic, _get(scene, "particles.kernel", "cubic_spline"))
        if stats.due(t):
            stats.update(g, t)
        if want_frame:
            times.append(t)
            frames.append(g)
    attrs = {
        "source": "SPH (sph run), interpolated to the grid by eq. (18)",
        "normalisation": normalisation,
        "smoothing_length_m": h,
        "grid": json.dumps(spec),
        "run_dir": str(run_dir),
        "scene": json.dumps(scene),
    }
    names = vel + ["p", "rho", "alpha_water", "kernel_sum"]
    data = {n: (("time",) + dims, np.array([f[n] for f in frames]).reshape((len(frames),) + shape)) for n in names}
    fields = _annotate(xr.Dataset(data, coords={"time": np.array(times), **coords}, attrs=attrs))
    st_attrs = dict(attrs, samples=stats.samples, stats_start_s=stats_start, stats_interval_s=stats_interval,
                    sample_times=json.dumps(stats.times))
    statistics = _annotate(xr.Dataset({k: (dims, v) for k, v in stats.results().items()}, coords=coords, attrs=st_attrs))
    return fields, statistics


def particle_series(run_dir, front_band=None, wall_x=None, water_phase=0) -> xr.Dataset:
    """Per-snapshot series from the particles: water mass, surge front, column height.

    front_x: largest x of water particles (within ``front_band`` m of the
    lowest water particle when given: the toe on the floor, not a droplet
    above it); column_height: largest y of water particles within one
    particle spacing of ``wall_x`` (the upstream wall), when given.
    """
    info = read_run(run_dir)
    spacing = float(_get(info.get("scene", {}), "particles.spacing", np.nan))
    rows = []
    for path in snapshot_paths(run_dir):
        with xr.open_dataset(path) as s:
            t = float(s.attrs.get("time", np.nan))
            phase = s["phase"].values if "phase" in s else np.zeros(s.sizes["particle"], dtype=int)
            water = phase == water_phase
            x, y, m = s["x"].values[water], s["y"].values[water], s["mass"].values[water]
        finite = np.isfinite(x) & np.isfinite(y)
        x, y = x[finite], y[finite]
        band = np.ones_like(x, dtype=bool) if front_band is None or not len(y) else y <= y.min() + front_band
        front = float(x[band].max()) if band.any() else np.nan
        if wall_x is not None and len(x):
            near = x <= wall_x + spacing
            height = float(y[near].max()) if near.any() else np.nan
        else:
            height = np.nan
        rows.append((t, float(m.sum()), int(water.sum()), front, height))
    arr = np.array(rows, dtype=float).reshape(-1, 5)
    ds = xr.Dataset(
        {
            "water_mass": (("time",), arr[:, 1], {"units": "kg m-(3-d)", "long_name": "total water particle mass"}),
            "water_particles": (("time",), arr[:, 2], {"units": "1", "long_name": "number of water particles"}),
            "front_x": (("time",), arr[:, 3], {"units": "m", "long_name": "surge front position (particles)"}),
            "column_height": (("time",), arr[:, 4], {"units": "m", "long_name": "water column height at the upstream wall"}),
        },
        coords={"time": ("time", arr[:, 0], {"units": "s"})},
        attrs={"source": "SPH particles", "run_dir": str(run_dir)},
    )
    return ds
