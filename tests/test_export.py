"""VTK export of a run folder (sph export RUN_DIR --vtk) through meshio."""
import meshio
import netCDF4
import numpy as np

from sph.export import export_vtk


def write_snapshot(path, time, n=12):
    with netCDF4.Dataset(path, "w") as nc:
        nc.time = time
        nc.createDimension("particle", n)
        rng = np.random.default_rng(int(time * 10))
        for name, units in (("x", "m"), ("y", "m"), ("u", "m s-1"), ("v", "m s-1"), ("rho", "kg m-3"),
                            ("p", "Pa"), ("mass", "kg")):
            var = nc.createVariable(name, "f8", ("particle",))
            var.units = units
            var[:] = rng.uniform(size=n)
        nc.createVariable("phase", "i4", ("particle",))[:] = np.zeros(n, dtype=int)


def test_export_writes_vtu_per_snapshot_and_a_pvd(tmp_path):
    snaps = tmp_path / "run" / "snapshots"
    snaps.mkdir(parents=True)
    for i, t in enumerate((0.0, 0.1, 0.2)):
        write_snapshot(snaps / f"snap_{i:06d}.nc", t)
    files = export_vtk(tmp_path / "run")
    assert [f.name for f in files] == ["snap_000000.vtu", "snap_000001.vtu", "snap_000002.vtu", "particles.pvd"]
    mesh = meshio.read(files[1])
    assert mesh.points.shape == (12, 3)
    assert {"u", "v", "rho", "p", "mass", "phase", "velocity"} <= set(mesh.point_data)
    pvd = files[-1].read_text()
    assert 'timestep="0.1"' in pvd and 'file="snap_000002.vtu"' in pvd
