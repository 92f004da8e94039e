"""The OpenFOAM twins: every case runs for real (tiny mesh, short end time),
the reader puts it on the grid with the right names, units and shapes, the
derived series find a known front, and failures say what failed and where.

The whole file takes some 15 s on two cores.
"""
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from foamlib import FoamFile

from validation import foam_run
from validation.foam import (
    CASE_NAMES,
    FoamRunError,
    OpenFOAMNotFound,
    column_height,
    main,
    run_case,
    sample_case,
    surge_front,
    water_volume,
    write_netcdf,
)

requires_openfoam = pytest.mark.skipif(
    shutil.which("blockMesh") is None,
    reason="OpenFOAM is not installed (blockMesh absent): sudo apt-get install openfoam, or make setup",
)

# Tiny runs: seconds each on two cores.
TINY = {
    "laminar_channel": {"nx": 2, "ny": 10, "endTime": 0.5, "writeInterval": 0.25},
    "turbulent_channel": {"nx": 12, "ny": 6, "nz": 6, "endTime": 0.2, "averageStart": 0.05,
                          "writeInterval": 0.1},
    "dam_break": {"nx": 24, "ny": 41, "endTime": 0.1, "writeInterval": 0.05},  # tank 0.584 m x 1.0 m
    "dam_break_obstacle": {"nx": 46, "ny": 50, "endTime": 0.05, "writeInterval": 0.025},
    "stepped_spillway": {"nx": 52, "ny": 16, "endTime": 0.02, "writeInterval": 0.01},
}
GRIDS = {
    "laminar_channel": {"x": [0, 0.04, 2], "y": [0, 0.02, 10]},
    "turbulent_channel": {"x": [0, 0.4, 6], "y": [0, 0.1, 4], "z": [0, 0.1, 3]},
    "dam_break": {"x": [0, 0.584, 20], "y": [0, 1.0, 34]},
    "dam_break_obstacle": {"x": [0, 0.584, 73], "y": [0, 0.584, 73]},
    "stepped_spillway": {"x": [0, 1.046, 40], "y": [0, 0.3, 12]},
}
EXPECTED = {
    "laminar_channel": {"u", "v", "p"},
    "turbulent_channel": {"u", "v", "w", "p", "u_mean", "v_mean", "w_mean",
                          "u_rms", "v_rms", "w_rms", "uv_mean"},
    "dam_break": {"u", "v", "p", "alpha_water", "water_volume"},
    "dam_break_obstacle": {"u", "v", "p", "alpha_water", "water_volume"},
    "stepped_spillway": {"u", "v", "p", "alpha_water", "water_volume"},
}
UNITS = {"u": "m s-1", "v": "m s-1", "w": "m s-1", "p": "Pa", "alpha_water": "1", "water_volume": "m2",
         "u_mean": "m s-1", "u_rms": "m s-1", "uv_mean": "m2 s-2"}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Run each case once (lazily) and sample it: {case: (record, dataset)}."""
    done = {}

    def get(case):
        if case not in done:
            workdir = tmp_path_factory.mktemp(case)
            record = run_case(case, workdir, TINY[case])
            done[case] = (record, sample_case(workdir, GRIDS[case]))
        return done[case]

    return get


@requires_openfoam
@pytest.mark.parametrize("case", CASE_NAMES)
def test_case_runs_and_reads_onto_the_grid(runs, case):
    record, ds = runs(case)
    assert record["cells"] > 0 and record["time_steps"] > 0
    assert record["openfoam_version"] == "v1912"
    assert record["parameters"]["endTime"] == TINY[case]["endTime"]
    assert set(ds.data_vars) == EXPECTED[case]
    axes = [a for a in ("x", "y", "z") if a in GRIDS[case]]
    shape = (len(record["times"]),) + tuple(GRIDS[case][a][2] for a in axes)
    for name, var in ds.data_vars.items():
        if name == "water_volume":  # the case's own integral: over time only
            assert var.dims == ("time",) and var.shape == shape[:1]
        else:
            assert var.dims == ("time", *axes)
            assert var.shape == shape
        assert var.attrs["long_name"]
        assert var.attrs["units"] == UNITS.get(name, var.attrs["units"])
    for a in axes:
        assert ds[a].attrs["units"] == "m"
    assert ds["time"].attrs["units"] == "s"
    np.testing.assert_allclose(ds["time"][-1], TINY[case]["endTime"])


@requires_openfoam
def test_laminar_channel_accelerates_down_the_slope_and_p_is_hydrostatic(runs):
    _, ds = runs("laminar_channel")
    u = ds["u"].isel(time=-1, x=0).values
    assert np.all(u > 0) and np.all(np.diff(u) > 0)  # no slip at the bed, slip surface on top
    # hydrostatic away from the two cells at each boundary, where the explicit
    # body force and fixedFluxPressure leave a small discretisation error
    record, _ = runs("laminar_channel")
    rho, gy = record["parameters"]["rho"], record["parameters"]["gy"]
    p, y = ds["p"].isel(time=-1, x=0).values, ds["y"].values
    np.testing.assert_allclose((p[2] - p[-3]) / (y[-3] - y[2]), -rho * gy, rtol=0.01)


@requires_openfoam
def test_laminar_channel_reaches_the_analytic_profile_on_a_fine_mesh(tmp_path):
    """The SPH scene's fluid (the case defaults: H = 0.02 m, nu = 5e-3 m2/s,
    15 degree slope) at ny = 20, where nu dt / dy^2 was 50 with the old fixed
    dt = 0.01 s and the PISO pressure overshoot grew u to 0.5 m/s (0.10 m/s
    analytic). The spin-up e-folds in 4 H^2 / (pi^2 nu) = 0.03 s, so 0.2 s is
    steady to 1e-3. About a second on two cores."""
    record = run_case("laminar_channel", tmp_path / "run", {"ny": 20, "endTime": 0.2, "writeInterval": 0.2})
    par = record["parameters"]
    assert (par["H"], par["nu"]) == (0.02, 5e-3)
    np.testing.assert_allclose(np.degrees(np.arctan2(par["gx"], -par["gy"])), 15, atol=0.01)
    H, ny = par["H"], par["ny"]
    ds = sample_case(tmp_path / "run", {"x": [0, 2 * H, 4], "y": [0, H, ny]}, times="latest",
                     interpolation="cell")  # the cell centres
    y = ds["y"].values
    u_exact = par["gx"] / par["nu"] * (H * y - y**2 / 2)
    u = ds["u"].isel(time=-1).values  # (x, y)
    error = np.linalg.norm(u - u_exact, axis=1) / np.linalg.norm(u_exact)
    assert np.all(error < 0.01), error
    assert np.abs(u - u_exact).max() < 0.02 * u_exact.max()
    assert np.abs(ds["v"]).max() < 0.01 * u_exact.max()


@requires_openfoam
def test_turbulent_channel_statistics_are_sane(runs):
    _, ds = runs("turbulent_channel")
    last = ds.isel(time=-1)
    assert np.isnan(ds["u_mean"].isel(time=0)).all()  # before averaging starts
    assert float(last["u_mean"].mean()) == pytest.approx(0.16, rel=0.3)
    assert (last[["u_rms", "v_rms", "w_rms"]].to_array() >= 0).all()


@requires_openfoam
def test_dam_break_front_advances_and_column_falls(runs):
    _, ds = runs("dam_break")
    front, height = surge_front(ds), column_height(ds)
    assert front.attrs["units"] == "m" and height.attrs["units"] == "m"
    assert front[0] == pytest.approx(0.146, abs=0.015)
    assert height[0] == pytest.approx(0.292, abs=0.015)
    assert np.all(np.diff(front) > 0) and np.all(np.diff(height) < 0)


@requires_openfoam
def test_dam_break_water_volume_is_the_column_and_is_conserved(runs):
    """water_volume is OpenFOAM's sum of alpha.water * V, per unit span (2D):
    at t = 0 exactly the setFields column, 0.146 m x 0.292 m, and conserved by
    MULES to the 8 digits alpha is written with, where alpha on the grid drifts."""
    _, ds = runs("dam_break")
    volume = water_volume(ds.attrs["case_dir"])
    assert volume.dims == ("time",) and volume.attrs["units"] == "m2"
    np.testing.assert_allclose(volume["time"], ds["time"])
    np.testing.assert_allclose(volume, ds["water_volume"], rtol=1e-12)
    assert float(volume[0]) == pytest.approx(0.146 * 0.292, rel=1e-9)
    assert float(np.abs(volume - volume[0]).max() / volume[0]) < 1e-6
    latest = water_volume(ds.attrs["case_dir"], times="latest")
    assert latest.sizes["time"] == 1 and float(latest[0]) == pytest.approx(float(volume[-1]), rel=1e-12)


@requires_openfoam
def test_water_volume_of_a_single_phase_case_says_why_not(runs):
    _, ds = runs("laminar_channel")
    with pytest.raises(ValueError, match="not an interFoam run"):
        water_volume(ds.attrs["case_dir"])


@requires_openfoam
def test_obstacle_and_steps_are_outside_the_mesh(runs):
    _, ds = runs("dam_break_obstacle")
    assert np.isnan(ds["alpha_water"].sel(x=0.304, y=0.024, method="nearest")).all()
    assert not np.isnan(ds["alpha_water"].sel(x=0.304, y=0.1, method="nearest")).any()
    _, ds = runs("stepped_spillway")
    assert np.isnan(ds["u"].sel(x=0.1, y=0.1, method="nearest")).all()  # under the first tread
    inflow = ds["alpha_water"].isel(time=-1).sel(x=0.02, y=0.205, method="nearest")
    assert float(inflow) > 0.5  # water enters over the crest


@requires_openfoam
@pytest.mark.parametrize("case, height", [("dam_break", 1.0), ("dam_break_obstacle", 0.584)])
def test_dam_break_tanks_are_closed_like_their_sph_scenes(runs, case, height):
    """The SPH scenes are closed tanks (lid at 1.0 m; 0.584 m with the obstacle),
    so the twins have walls all round and the SPH scene's height: no water
    leaves through the top (the run-up on the right wall reaches it in the
    0.584 m tank; the case READMEs give the drift over 1 s)."""
    _, ds = runs(case)
    mesh = Path(ds.attrs["case_dir"]) / "constant" / "polyMesh"
    types = {name: entry["type"] for name, entry in FoamFile(mesh / "boundary")[None]}
    assert set(types.values()) == {"wall", "empty"}, types
    y = np.asarray(FoamFile(mesh / "points")[None], dtype=float)[:, 1]
    assert (y.min(), y.max()) == pytest.approx((0.0, height), abs=1e-12)


def test_front_detector_on_a_synthetic_field():
    x = (np.arange(100) + 0.5) * 0.01  # 0.005 .. 0.995 m
    y = (np.arange(50) + 0.5) * 0.01
    t = np.array([0.0, 0.1, 0.2])
    fronts, heights = np.array([0.2, 0.45, 0.8]), np.array([0.4, 0.3, 0.2])
    alpha = np.zeros((3, 100, 50))
    for k in range(3):
        # a smooth interface in x along the floor, and one in y at the wall
        alpha[k] = np.clip(0.5 - (x[:, None] - fronts[k]) / 0.02, 0, 1)
        alpha[k, 0, :] = np.clip(0.5 - (y - heights[k]) / 0.02, 0, 1)
    alpha[2, 5:10, 0] = 0.0  # a dry patch behind the front must not matter
    ds = xr.Dataset({"alpha_water": (("time", "x", "y"), alpha)}, coords={"time": t, "x": x, "y": y})
    np.testing.assert_allclose(surge_front(ds), fronts, atol=1e-9)
    np.testing.assert_allclose(column_height(ds), heights, atol=1e-9)
    dry = ds.assign(alpha_water=ds.alpha_water * 0)
    assert np.isnan(surge_front(dry)).all()
    full = ds.assign(alpha_water=ds.alpha_water * 0 + 1)
    np.testing.assert_allclose(surge_front(full), x[-1])


@requires_openfoam
def test_a_broken_case_names_the_failed_utility_and_its_log(tmp_path, monkeypatch):
    cases = tmp_path / "cases"
    shutil.copytree(foam_run.CASES_DIR / "dam_break", cases / "dam_break")
    (cases / "dam_break" / "system" / "setFieldsDict").unlink()
    monkeypatch.setattr(foam_run, "CASES_DIR", cases)
    with pytest.raises(FoamRunError, match=r"'setFields' failed; see its log .*log\.setFields") as error:
        run_case("dam_break", tmp_path / "run", TINY["dam_break"])
    assert error.value.utility == "setFields"
    assert "FOAM FATAL" in error.value.log.read_text()
    assert "setFieldsDict" in str(error.value)


@requires_openfoam
def test_bad_parameters_list_the_supported_ones(tmp_path):
    with pytest.raises(ValueError, match="its parameters are: .*nx"):
        run_case("dam_break", tmp_path / "a", {"cellSize": 0.01})
    with pytest.raises(ValueError, match="Smagorinsky, WALE"):
        run_case("turbulent_channel", tmp_path / "b", {"LESModel": "kEqn"})
    with pytest.raises(ValueError, match="the cases are"):
        run_case("dam_brake", tmp_path / "c")


def test_missing_openfoam_says_how_to_install_it(monkeypatch, capsys):
    monkeypatch.setattr(foam_run.shutil, "which", lambda name: None)
    with pytest.raises(OpenFOAMNotFound, match="apt-get install openfoam"):
        run_case("dam_break", "/nonexistent")
    assert main(["sample", "/nonexistent", "--grid", "{}", "--out", "x.nc"]) == 1
    assert "make setup" in capsys.readouterr().err


@requires_openfoam
def test_command_line_runs_then_samples_to_netcdf(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["run", "laminar_channel", "--out", str(out), "--set", "ny=6", "--set", "endTime=0.1",
            "--set", "writeInterval=0.1", "--set", "nu=2e-4"]
    assert main(args) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["parameters"]["nu"] == 2e-4 and record["cells"] == 4 * 6
    assert json.loads((out / "foam_run.json").read_text()) == record
    nc = tmp_path / "lc.nc"
    grid = json.dumps({"x": [0, 0.04, 1], "y": [0, 0.02, 6]})
    assert main(["sample", str(out), "--grid", grid, "--out", str(nc), "--time", "latest"]) == 0
    with xr.open_dataset(nc) as ds:
        assert ds["u"].shape == (1, 1, 6) and ds["p"].attrs["units"] == "Pa"
    write_netcdf(ds, tmp_path / "again" / "lc.nc")


@requires_openfoam
def test_parallel_run_decomposes_and_reconstructs(tmp_path):
    record = run_case("dam_break", tmp_path / "run", TINY["dam_break"], parallel=2)
    assert {"log.decomposePar", "log.reconstructPar"} <= set(record["logs"])
    assert record["parallel"] == 2 and record["parameters"]["nProcs"] == 2
    np.testing.assert_allclose(record["times"], [0, 0.05, 0.1])
    ds = sample_case(tmp_path / "run", GRIDS["dam_break"], times="latest")
    assert ds["alpha_water"].shape == (1, 20, 34) and not np.isnan(ds["alpha_water"]).any()


def test_foam_mass_series_uses_the_case_volume_not_the_grid():
    """compare.foam_series takes the water mass from water_volume when the
    reader gave it; a coarse grid over a smeared interface would drift."""
    from validation.compare import foam_series

    x = y = (np.arange(4) + 0.5) * 0.25
    t = np.array([0.0, 0.5])
    alpha = np.zeros((2, 4, 4))
    alpha[0, :2, :2], alpha[1, :3, :1] = 1.0, 0.9  # grid integral: 0.25 then 0.169
    volume = xr.DataArray([0.25, 0.25], dims=("time",), coords={"time": t})
    ds = xr.Dataset({"alpha_water": (("time", "x", "y"), alpha)}, coords={"time": t, "x": x, "y": y})
    on_grid = foam_series(ds, {"rho0": 1000.0})["water_mass"].values
    np.testing.assert_allclose(on_grid, [250.0, 168.75])
    own = foam_series(ds.assign(water_volume=volume), {"rho0": 1000.0})["water_mass"].values
    np.testing.assert_allclose(own, [250.0, 250.0])
