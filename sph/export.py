"""VTK export of a run folder for ParaView: ``sph export RUN_DIR --vtk``.

Each particle snapshot ``snapshots/snap_NNNNNN.nc`` becomes
``vtk/snap_NNNNNN.vtu`` (one vertex cell per particle, every per-particle
variable as point data, velocity also as the vector ``velocity``), written by
meshio; ``vtk/particles.pvd`` lists them with their times so ParaView opens
the run as one time series.  Gridded fields (a netCDF on the shared grid with
dims (time, x, y[, z]), e.g. the workflow's ``fields.nc``) can be exported
too, as quad / hexahedron meshes whose vertices are the grid points
(``grid_NNNNNN.vtu`` + ``grid.pvd``).

The .pvd collection is a few lines of XML (ParaView's format; meshio writes
the data files but not collections).
"""
from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import netCDF4
import numpy as np

from . import output

AXES = ("x", "y", "z")
VELOCITY = ("u", "v", "w")


def _write_pvd(path: Path, entries: list[tuple[float, str]]) -> Path:
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">', "  <Collection>"]
    lines += [f'    <DataSet timestep="{t!r}" group="" part="0" file={quoteattr(f)}/>' for t, f in entries]
    lines += ["  </Collection>", "</VTKFile>", ""]
    path.write_text("\n".join(lines))
    return path


def _snapshot_mesh(path: Path) -> tuple[float, meshio.Mesh]:
    with netCDF4.Dataset(path) as nc:
        time = float(getattr(nc, "time", np.nan))
        n = len(nc.dimensions["particle"])
        dims = [a for a in AXES if a in nc.variables]
        points = np.zeros((n, 3))
        for k, a in enumerate(dims):
            points[:, k] = np.asarray(nc.variables[a][:], dtype=float)
        point_data = {}
        for name, var in nc.variables.items():
            if var.dimensions == ("particle",) and name not in AXES:
                data = np.asarray(var[:])
                point_data[name] = data.astype(np.float64 if data.dtype.kind == "f" else np.int32)
        vel = np.zeros((n, 3))
        for k, c in enumerate(VELOCITY[: len(dims)]):
            if c in point_data:
                vel[:, k] = point_data[c]
        point_data["velocity"] = vel
    cells = [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))]
    return time, meshio.Mesh(points, cells, point_data=point_data)


def export_particles(run_dir, out_dir=None, warn=None) -> list[Path]:
    """Particle snapshots of a run as .vtu files plus ``particles.pvd``.

    A snapshot that cannot be read (truncated by a crash) is left out and reported through
    ``warn`` (one line each); without ``warn`` it raises ``output.DamagedSnapshot``.
    """
    run_dir = Path(run_dir)
    out_dir = Path(out_dir) if out_dir else run_dir / "vtk"
    out_dir.mkdir(parents=True, exist_ok=True)
    written, entries = [], []
    for snap in output.snapshots(run_dir):
        try:
            time, mesh = _snapshot_mesh(snap)
        except Exception as e:     # netCDF4 raises OSError (errno < 0: its own codes), KeyError... on a bad file
            if isinstance(e, OSError) and (e.errno or 0) > 0:
                raise              # the system's error (permission, I/O), not the file's
            damaged = output.DamagedSnapshot(f"{snap}: damaged snapshot ({' '.join(str(e).split())[:200]}), "
                                             f"left out of the export")
            if warn is None:
                raise damaged from e
            warn(str(damaged))
            continue
        target = out_dir / f"{snap.stem}.vtu"
        meshio.write(target, mesh, binary=True)
        written.append(target)
        entries.append((time, target.name))
    if written:
        written.append(_write_pvd(out_dir / "particles.pvd", entries))
    return written


def _grid_cells(shape) -> tuple[str, np.ndarray]:
    idx = np.arange(int(np.prod(shape))).reshape(shape)
    if len(shape) == 2:
        a = idx[:-1, :-1].ravel()
        b, c, d = idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
        return "quad", np.stack([a, b, c, d], axis=1)
    i = idx
    corners = [i[:-1, :-1, :-1], i[1:, :-1, :-1], i[1:, 1:, :-1], i[:-1, 1:, :-1],
               i[:-1, :-1, 1:], i[1:, :-1, 1:], i[1:, 1:, 1:], i[:-1, 1:, 1:]]
    return "hexahedron", np.stack([c.ravel() for c in corners], axis=1)


def export_grid(fields_nc, out_dir) -> list[Path]:
    """Gridded fields (dims time, x, y[, z]) as .vtu meshes plus ``grid.pvd``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written, entries = [], []
    with netCDF4.Dataset(fields_nc) as nc:
        dims = [a for a in AXES if a in nc.dimensions]
        coords = [np.asarray(nc.variables[a][:], dtype=float) for a in dims]
        shape = tuple(len(c) for c in coords)
        mesh = np.meshgrid(*coords, indexing="ij")
        points = np.zeros((int(np.prod(shape)), 3))
        for k, m in enumerate(mesh):
            points[:, k] = m.ravel()
        cell_type, cells = _grid_cells(shape) if min(shape) > 1 else ("vertex", np.arange(len(points)).reshape(-1, 1))
        times = np.asarray(nc.variables["time"][:], dtype=float) if "time" in nc.variables else np.array([0.0])
        names = [n for n, v in nc.variables.items() if v.dimensions[-len(dims):] == tuple(dims) and n not in AXES]
        for it, t in enumerate(times):
            data = {}
            for n in names:
                v = nc.variables[n]
                arr = np.asarray(v[it] if v.dimensions[0] == "time" else v[:], dtype=float)
                data[n] = arr.ravel()
            target = out_dir / f"grid_{it:06d}.vtu"
            meshio.write(target, meshio.Mesh(points, [(cell_type, cells)], point_data=data), binary=True)
            written.append(target)
            entries.append((float(t), target.name))
    if written:
        written.append(_write_pvd(out_dir / "grid.pvd", entries))
    return written


def export_vtk(run_dir, grid_fields=None, out_dir=None, warn=None) -> list[Path]:
    """Everything of a run for ParaView: particle snapshots, and gridded fields if given.

    Writes into ``RUN_DIR/vtk/`` (or ``out_dir``); returns the files written,
    the .pvd collections last.  ``grid_fields`` defaults to ``RUN_DIR/fields.nc``
    or ``RUN_DIR/../fields.nc`` (the workflow's layout) when one exists.
    """
    run_dir = Path(run_dir)
    out_dir = Path(out_dir) if out_dir else run_dir / "vtk"
    written = export_particles(run_dir, out_dir, warn)
    if grid_fields is None:
        grid_fields = next((p for p in (run_dir / "fields.nc", run_dir.parent / "fields.nc") if p.exists()), None)
    if grid_fields is not None and Path(grid_fields).exists():
        written += export_grid(grid_fields, out_dir)
    return written
