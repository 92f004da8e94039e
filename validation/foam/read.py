"""Read an OpenFOAM result onto the shared sampling grid, as an xarray Dataset.

The grid is the one the SPH interpolation uses (:mod:`sph.grid`), so
both sides of a comparison are sampled at the same points.  The sampling is
OpenFOAM's own: a ``sets`` function object with a ``cloud`` of the grid
points, run by ``postProcess`` over the written times.  It finds the cell of
every point on any mesh (the cut-out obstacle and steps included), and
interpolates with ``cellPoint`` (linear; the default) or ``cell`` (the
value of the cell).  Points outside the fluid mesh come back as NaN.

Output: dimensions ``("time", "x", "y"[, "z"])`` in seconds and metres, and

=============  ==========================================  ==================
variable       what                                        cases
=============  ==========================================  ==================
u, v, (w)      velocity components                         all
p              pressure in Pa (interFoam: includes rho g h) all
alpha_water    water volume fraction                       interFoam cases
water_volume   sum of alpha.water times cell volume, (time) interFoam cases
u_mean ...     time means of u, v, w (UMean)               turbulent_channel
u_rms ...      sqrt of the diagonal of UPrime2Mean          turbulent_channel
uv_mean        mean of u'v' (UPrime2Mean xy)               turbulent_channel
=============  ==========================================  ==================

For a 2D case (one cell across z) give a grid without ``z``: the points sit
in the middle of the slab and ``w`` is left out.

The derived series :func:`surge_front` and :func:`column_height` work on any
Dataset with ``alpha_water`` on the grid, SPH or OpenFOAM.

:func:`water_volume` is the case's own water volume, not the grid's: OpenFOAM
integrates alpha.water over the cells (a ``volFieldValue`` function object,
``operation volIntegrate``), so it measures the solver's conservation, with
no sampling error from the smeared interface.  ``sample_case`` adds it to the
Dataset of an interFoam case as ``water_volume`` over ``time``.
"""
from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import xarray as xr
from foamlib import FoamCase, FoamFile

from sph.grid import grid_coords, grid_points
from validation.foam.run import (
    RECORD_NAME,
    FoamRunError,
    check_openfoam,
    foam_environment,
    read_parameters,
)

INTERPOLATIONS = ("cellPoint", "cell")
FUNCTION_NAME = "sampleGrid"

# name on the grid: (OpenFOAM field, component or None, units, long_name)
_VARIABLES = {
    "u": ("U", 0, "m s-1", "velocity, x component"),
    "v": ("U", 1, "m s-1", "velocity, y component"),
    "w": ("U", 2, "m s-1", "velocity, z component"),
    "p": ("p", None, "Pa", "pressure"),
    "alpha_water": ("alpha.water", None, "1", "water volume fraction"),
    "u_mean": ("UMean", 0, "m s-1", "time-mean velocity, x component"),
    "v_mean": ("UMean", 1, "m s-1", "time-mean velocity, y component"),
    "w_mean": ("UMean", 2, "m s-1", "time-mean velocity, z component"),
    "u_rms": ("UPrime2Mean", 0, "m s-1", "rms of the resolved velocity fluctuation u'"),
    "v_rms": ("UPrime2Mean", 3, "m s-1", "rms of the resolved velocity fluctuation v'"),
    "w_rms": ("UPrime2Mean", 5, "m s-1", "rms of the resolved velocity fluctuation w'"),
    "uv_mean": ("UPrime2Mean", 1, "m2 s-2", "time mean of u'v' (resolved Reynolds shear stress)"),
}
_RMS = ("u_rms", "v_rms", "w_rms")


def _sample_dict(fields: list[str], points: np.ndarray, interpolation: str) -> str:
    lines = "\n".join(f"                ({x:.10g} {y:.10g} {z:.10g})" for x, y, z in points)
    return f"""FoamFile
{{
    version     2.0;
    format      ascii;
    class       dictionary;
    object      {FUNCTION_NAME};
}}
// Written by validation.foam.read.sample_case: the shared sampling grid.
functions
{{
    {FUNCTION_NAME}
    {{
        type                sets;
        libs                (sampling);
        setFormat           csv;
        interpolationScheme {interpolation};
        fields              ({' '.join(fields)});
        sets
        (
            grid
            {{
                type    cloud;
                axis    xyz;
                points
                (
{lines}
                );
            }}
        );
    }}
}}
"""


def _post_process(case_dir: Path, name: str, text: str, fields: list[str], time_names: list[str]) -> Path:
    """Run the function objects of dictionary ``text`` (written to ``system/<name>``)
    with ``postProcess`` over ``time_names``; return ``postProcessing/<name>``."""
    (case_dir / "system" / name).write_text(text)
    out_dir = case_dir / "postProcessing" / name
    shutil.rmtree(out_dir, ignore_errors=True)
    log = case_dir / f"log.{name}"
    with open(log, "w") as f:
        proc = subprocess.run(
            [
                "postProcess",
                "-case", str(case_dir),
                "-dict", f"system/{name}",
                "-fields", f"({' '.join(fields)})",
                "-time", ",".join(time_names),
            ],
            env=foam_environment(),
            stdout=f,
            stderr=subprocess.STDOUT,
        )
    if proc.returncode != 0 or "FOAM FATAL" in log.read_text(errors="replace"):
        raise FoamRunError("postProcess", log, f"the function object {name} failed")
    return out_dir


def _mesh_z_middle(case_dir: Path) -> float:
    points = np.asarray(FoamFile(case_dir / "constant" / "polyMesh" / "points")[None], dtype=float)
    return 0.5 * (points[:, 2].min() + points[:, 2].max())


def _read_csv_columns(folder: Path) -> dict[str, np.ndarray]:
    """All columns of the csv files of one sampled time, by header name."""
    columns: dict[str, np.ndarray] = {}
    for path in sorted(folder.glob("grid_*.csv")):
        with open(path) as f:
            header = f.readline().strip().split(",")
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        if data.size == 0:
            data = np.empty((0, len(header)))
        columns.update({name: data[:, j] for j, name in enumerate(header)})
    return columns


def _select_times(case: FoamCase, times) -> list[str]:
    names = [t.name for t in case]
    if times == "all":
        return names
    if times == "latest":
        return names[-1:]
    wanted = [float(t) for t in times]
    chosen = [t.name for t in case if any(np.isclose(t.time, w) for w in wanted)]
    if len(chosen) != len(wanted):
        raise ValueError(f"times {list(times)} not all written; the written times are {names}")
    return chosen


def sample_case(
    case_dir: str | Path,
    grid: dict,
    times="all",
    interpolation: str = "cellPoint",
) -> xr.Dataset:
    """Sample a finished OpenFOAM run on ``grid`` and return the Dataset.

    ``times`` is ``"all"`` (every written time, 0 included), ``"latest"`` or a
    list of times in seconds.  A field missing at a time (p at t = 0, the
    means before averaging starts) is NaN there.
    """
    check_openfoam()
    if interpolation not in INTERPOLATIONS:
        raise ValueError(f"interpolation must be one of {', '.join(INTERPOLATIONS)}, got {interpolation!r}")
    case_dir = Path(case_dir).resolve()
    case = FoamCase(case_dir)
    solver = str(case.application)
    time_names = _select_times(case, times)
    if not time_names:
        raise ValueError(f"{case_dir} has no written times")

    coords = grid_coords(grid)
    three_d = "z" in coords
    points = grid_points(grid)
    if not three_d:
        points = np.column_stack([points, np.full(len(points), _mesh_z_middle(case_dir))])

    wanted = ["u", "v"] + (["w"] if three_d else []) + ["p"]
    if solver == "interFoam":
        wanted.append("alpha_water")
    present = set().union(*(_field_names(case_dir / t) for t in time_names))
    if "UMean" in present:
        wanted += ["u_mean", "v_mean"] + (["w_mean"] if three_d else []) + ["u_rms", "v_rms"]
        wanted += (["w_rms"] if three_d else []) + ["uv_mean"]
    fields = sorted({_VARIABLES[name][0] for name in wanted})

    out_dir = _post_process(case_dir, FUNCTION_NAME, _sample_dict(fields, points, interpolation),
                            fields, time_names)

    shape = tuple(len(c) for c in coords.values())
    axes = list(coords)
    spacing = {a: (grid[a][1] - grid[a][0]) / grid[a][2] for a in axes}
    data = {name: np.full((len(time_names),) + shape, np.nan) for name in wanted}
    rho = _density(case_dir, solver)
    for k, name in enumerate(time_names):
        columns = _read_csv_columns(out_dir / name)
        if not columns or len(columns["x"]) == 0:
            continue
        index = tuple(
            np.clip(np.rint((columns[a] - grid[a][0]) / spacing[a] - 0.5).astype(int), 0, n - 1)
            for a, n in zip(axes, shape)
        )
        for var in wanted:
            field, component, _, _ = _VARIABLES[var]
            column = field if component is None else f"{field}_{component}"
            if column not in columns:
                continue
            values = columns[column]
            if var == "p" and rho is not None:
                values = rho * values
            if var in _RMS:
                values = np.sqrt(np.maximum(values, 0.0))
            data[var][(k,) + index] = values

    dims = ("time",) + tuple(axes)
    record = case_dir / RECORD_NAME
    run = json.loads(record.read_text()) if record.is_file() else {}
    ds = xr.Dataset(
        {
            var: (dims, data[var], {"units": _VARIABLES[var][2], "long_name": _VARIABLES[var][3]})
            for var in wanted
        },
        coords={
            "time": ("time", [float(t) for t in time_names], {"units": "s", "long_name": "time"}),
            **{a: (a, coords[a], {"units": "m", "long_name": f"{a} coordinate"}) for a in axes},
        },
        attrs={
            "source": "OpenFOAM",
            "case": run.get("case", case_dir.name),
            "case_dir": str(case_dir),
            "solver": solver,
            "interpolation": interpolation,
            "grid": json.dumps(grid),
            "foam_run": json.dumps(run),
        },
    )
    if solver != "interFoam":
        ds["p"].attrs["long_name"] = "pressure (rho times the solver's kinematic p)"
    else:
        ds["water_volume"] = water_volume(case_dir, times=[float(t) for t in time_names])
    return ds


VOLUME_NAME = "waterVolume"
_VOLUME_DICT = f"""FoamFile
{{
    version     2.0;
    format      ascii;
    class       dictionary;
    object      {VOLUME_NAME};
}}
// Written by validation.foam.read.water_volume: the integral of alpha.water over the cells.
functions
{{
    {VOLUME_NAME}
    {{
        type            volFieldValue;
        libs            (fieldFunctionObjects);
        fields          (alpha.water);
        operation       volIntegrate;
        regionType      all;
        writeFields     false;
        log             false;
        writePrecision  15;
    }}
}}
"""


def surface_samples(case_dir: str | Path, function: str, surface: str, field: str = "U") -> list[tuple[float, np.ndarray]]:
    """A ``surfaces`` function object's samples written during the run, raw format:
    ``postProcessing/<function>/<time>/<field>_<surface>.raw``, one ``x y z`` row per face and the
    field's components after them; (time, array of rows) for each written time, in time order
    (``foam_cases/turbulent_channel/system/midDepth``: the twin's row of cells at mid-depth).
    Empty if the case wrote none."""
    folder = Path(case_dir) / "postProcessing" / function
    out = []
    for time_dir in folder.iterdir() if folder.is_dir() else ():
        path = time_dir / f"{field}_{surface}.raw"
        try:
            t = float(time_dir.name)
        except ValueError:
            continue
        if path.is_file():
            out.append((t, np.loadtxt(path, comments="#", ndmin=2)))
    return sorted(out, key=lambda s: s[0])


def _empty_span(case_dir: Path) -> float | None:
    """The z thickness of a 2D mesh (one with an ``empty`` patch), else None."""
    patches = FoamFile(case_dir / "constant" / "polyMesh" / "boundary")[None]
    if not any(entry.get("type") == "empty" for _, entry in patches):
        return None
    z = np.asarray(FoamFile(case_dir / "constant" / "polyMesh" / "points")[None], dtype=float)[:, 2]
    return float(z.max() - z.min())


def water_volume(case_dir: str | Path, times="all") -> xr.DataArray:
    """The water volume of a finished interFoam run, sum of alpha.water * V over
    the cells, at each written time: a DataArray over ``time`` (seconds).

    OpenFOAM computes it (``postProcess`` with a ``volFieldValue`` function
    object, ``operation volIntegrate``), from the fields as written (8
    significant digits in these cases).  For a 2D case (an ``empty`` patch,
    one cell across z) it is per unit span, in m2, like the SPH side's water
    mass per unit span; a 3D case gives m3.  ``times`` is as in
    :func:`sample_case`.  The drift of this series is the solver's own mass
    conservation (VOF with MULES), free of the grid's sampling error.
    """
    check_openfoam()
    case_dir = Path(case_dir).resolve()
    case = FoamCase(case_dir)
    time_names = _select_times(case, times)
    if not time_names:
        raise ValueError(f"{case_dir} has no written times")
    if not all((case_dir / t / "alpha.water").is_file() for t in time_names):
        raise ValueError(f"{case_dir} has no alpha.water at every time: not an interFoam run")
    out_dir = _post_process(case_dir, VOLUME_NAME, _VOLUME_DICT, ["alpha.water"], time_names)
    table = np.concatenate([np.loadtxt(path, comments="#", ndmin=2)
                            for path in sorted(out_dir.glob("*/volFieldValue*.dat"))] or [np.empty((0, 2))])
    times_s = np.array([float(t) for t in time_names])
    row = [np.flatnonzero(np.isclose(table[:, 0], t, rtol=1e-7, atol=1e-12)) for t in times_s]
    missing = [t for t, r in zip(time_names, row) if len(r) == 0]
    if missing:
        raise FoamRunError("postProcess", case_dir / f"log.{VOLUME_NAME}", f"no water volume at t = {missing}")
    volume = np.array([table[r[-1], 1] for r in row])
    span = _empty_span(case_dir)
    if span is not None:
        volume = volume / span
    return xr.DataArray(
        volume,
        dims=("time",),
        coords={"time": ("time", times_s, {"units": "s", "long_name": "time"})},
        name="water_volume",
        attrs={
            "units": "m3" if span is None else "m2",
            "long_name": "water volume, sum of alpha.water times cell volume"
            + ("" if span is None else " per unit span (2D case)"),
        },
    )


def _field_names(time_dir: Path) -> set[str]:
    return {p.name for p in time_dir.iterdir() if p.is_file()} if time_dir.is_dir() else set()


def _density(case_dir: Path, solver: str) -> float | None:
    """rho that turns an incompressible solver's kinematic p into Pa; None for interFoam."""
    if solver == "interFoam":
        return None
    parameters = read_parameters(case_dir)
    if "rho" not in parameters:
        raise ValueError(f"{case_dir}/system/caseParameters has no rho to turn kinematic p into Pa")
    return float(parameters["rho"])


def write_netcdf(ds: xr.Dataset, path: str | Path) -> Path:
    """Write a sampled Dataset as netCDF (folders made as needed)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    ds.to_netcdf(path)
    return path


def _last_crossing(values: np.ndarray, coord: np.ndarray, threshold: float) -> np.ndarray:
    """Largest coordinate where ``values`` (.., n) falls through ``threshold``, per leading index.

    Linear between the two points around the crossing; the last point when
    the last value is still above; NaN when no value is.  NaN counts as dry.
    """
    wet = np.nan_to_num(values, nan=-np.inf) >= threshold
    result = np.full(values.shape[:-1], np.nan)
    n = values.shape[-1]
    for idx in np.ndindex(values.shape[:-1]):
        w = wet[idx]
        if not w.any():
            continue
        i = n - 1 - int(np.argmax(w[::-1]))  # last wet point
        if i == n - 1:
            result[idx] = coord[i]
            continue
        a0, a1 = values[idx][i], values[idx][i + 1]
        if np.isnan(a1):
            result[idx] = coord[i]
        else:
            result[idx] = coord[i] + (a0 - threshold) / (a0 - a1) * (coord[i + 1] - coord[i])
    return result


def surge_front(ds: xr.Dataset, threshold: float = 0.5) -> xr.DataArray:
    """The dam-break surge front x_front(t): the largest x where alpha_water
    falls through ``threshold`` along the floor (the first grid row, y[0])."""
    alpha = ds["alpha_water"].isel(y=0)
    if "z" in alpha.dims:
        alpha = alpha.mean("z")
    alpha = alpha.transpose("time", "x")
    front = _last_crossing(alpha.values, ds["x"].values, threshold)
    return xr.DataArray(
        front,
        dims=("time",),
        coords={"time": ds["time"]},
        name="x_front",
        attrs={"units": "m", "long_name": f"surge front: largest x with alpha_water >= {threshold} on the floor"},
    )


def column_height(ds: xr.Dataset, threshold: float = 0.5) -> xr.DataArray:
    """The water column height at the left wall H_col(t): the largest y where
    alpha_water falls through ``threshold`` along the first grid column, x[0]."""
    alpha = ds["alpha_water"].isel(x=0)
    if "z" in alpha.dims:
        alpha = alpha.mean("z")
    alpha = alpha.transpose("time", "y")
    height = _last_crossing(alpha.values, ds["y"].values, threshold)
    return xr.DataArray(
        height,
        dims=("time",),
        coords={"time": ds["time"]},
        name="H_col",
        attrs={"units": "m", "long_name": f"water column height at the left wall (alpha_water = {threshold})"},
    )
