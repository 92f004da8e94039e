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

from validation.foam import run as foam_run
from validation.foam.cli import main
from validation.foam.read import column_height, sample_case, surge_front, water_volume, write_netcdf
from validation.foam.run import CASE_NAMES, FoamRunError, OpenFOAMNotFound, run_case

requires_openfoam = pytest.mark.skipif(
    shutil.which("blockMesh") is None,
    reason="OpenFOAM is not installed (blockMesh absent): sudo apt-get install openfoam, or make setup",
)

# Tiny runs: seconds each on two cores.
TINY = {
    "laminar_channel": {"nx": 2, "ny": 10, "endTime": 0.5, "writeInterval": 0.25},
    # from rest (u0 = 0), so that the outlet has to grow the inlet's profile by itself
    "open_channel": {"nx": 10, "ny": 10, "endTime": 0.3, "writeInterval": 0.15, "u0": 0},
    "turbulent_channel": {"nx": 12, "ny": 6, "nz": 6, "endTime": 0.2, "averageStart": 0.05,
                          "writeInterval": 0.1, "spectrumInterval": 0.05},
    "dam_break": {"nx": 24, "ny": 41, "endTime": 0.1, "writeInterval": 0.05},  # tank 0.584 m x 1.0 m
    "dam_break_obstacle": {"nx": 46, "ny": 50, "endTime": 0.05, "writeInterval": 0.025},
    "stepped_spillway": {"nx": 52, "ny": 16, "endTime": 0.02, "writeInterval": 0.01},
}
GRIDS = {
    "laminar_channel": {"x": [0, 0.04, 2], "y": [0, 0.02, 10]},
    "open_channel": {"x": [0, 0.1, 10], "y": [0, 0.02, 10]},
    "turbulent_channel": {"x": [0, 0.4, 6], "y": [0, 0.1, 4], "z": [0, 0.1, 3]},
    "dam_break": {"x": [0, 0.584, 20], "y": [0, 1.0, 34]},
    "dam_break_obstacle": {"x": [0, 0.584, 73], "y": [0, 0.584, 73]},
    "stepped_spillway": {"x": [0, 1.046, 40], "y": [0, 0.3, 12]},
}
EXPECTED = {
    "laminar_channel": {"u", "v", "p"},
    "open_channel": {"u", "v", "p"},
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
            record = {**run_case(case, workdir, TINY[case]), "dir": workdir}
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
    # and at the hydrostatic level, p = 0 at the surface y = H: the top cell (the reference cell) holds
    # rho |gy| dy / 2, where a reference value of 0 put the profile 4.8 % of rho |gy| H below; below it
    # the zero gradient of fixedFluxPressure at the bed leaves a first-order excess (2.6 % at the bed cell)
    H = record["parameters"]["H"]
    hydrostatic = -rho * gy * (H - y)
    assert abs(p[-1] - hydrostatic[-1]) < 1e-3 * hydrostatic[0]
    assert np.all(np.abs(p - hydrostatic) < 0.03 * -rho * gy * H)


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
def test_open_channel_outlet_carries_the_inlet_profile(runs):
    """The open channel from rest (u0 = 0) on 10 x 10 cells to 0.3 s (steady by 0.15 s;
    about half a second on one core). The inlet imposes u(y) at the face centres
    (fixedProfile), the outlet is zeroGradient in U and p, gravity drives the flow.
    Measured on these cells: outlet column against the inlet column 0.107 %, outlet
    against u(y) 0.148 %, mid-length 0.151 % (the periodic twin has 0.34 % at ny = 10);
    the tolerances are about twice that. The patch fluxes are equal (incompressible)
    and are the midpoint sum of the inlet's face values, q (1 + 1/(8 ny^2))."""
    record, _ = runs("open_channel")
    par = record["parameters"]
    H, L, nx, ny, nu, gx = par["H"], par["L"], par["nx"], par["ny"], par["nu"], par["gx"]
    assert (H, L, nu, par["u0"]) == (0.02, 0.1, 5e-3, 0)
    ds = sample_case(runs("open_channel")[1].attrs["case_dir"], {"x": [0, L, nx], "y": [0, H, ny]},
                     interpolation="cell")  # the cell centres
    y = ds["y"].values
    u_exact = gx / nu * (H * y - y**2 / 2)
    u, v = ds["u"].isel(time=-1).values, ds["v"].isel(time=-1).values  # (x, y)

    def rel(a, b):
        return np.linalg.norm(a - b) / np.linalg.norm(b)

    assert rel(u[-1], u[0]) < 0.002
    assert rel(u[-1], u_exact) < 0.003
    assert rel(u[nx // 2], u_exact) < 0.003
    assert np.abs(v).max() < 0.015 * u_exact.max()  # the near-wall artefact of the periodic twin (1.1 %)
    np.testing.assert_allclose(ds["u"].isel(time=-2), u, rtol=1e-6, atol=1e-9)  # steady
    q = gx * H**3 / (3 * nu)
    flux = {}
    for side in ("Inlet", "Outlet"):
        table = np.loadtxt(Path(ds.attrs["case_dir"]) / f"postProcessing/flux{side}/0/surfaceFieldValue.dat", ndmin=2)
        flux[side] = table[-1, 1] / (H / ny)  # per unit width: the slab is H/ny deep in z
    np.testing.assert_allclose(-flux["Inlet"], flux["Outlet"], rtol=1e-9)
    np.testing.assert_allclose(-flux["Inlet"], q * (1 + 1 / (8 * ny**2)), rtol=1e-6)


@requires_openfoam
def test_open_channel_metrics_of_the_twin(runs):
    """validation.benchmarks.open_channel on the sampled twin (10 x 10 grid, cellPoint): the
    mid-length profile (measured 0.152 %), the fluxes on the grid columns next to
    inlet and outlet (midpoint rule; in vs out 0.038 %, against rho0 q 0.10 % and
    0.14 %), depth H by construction; tolerances about twice the measured."""
    from validation.benchmarks.open_channel import foam_quantities
    from validation.scoring.compare import foam_statistics

    _, ds = runs("open_channel")
    par = {"depth": 0.02, "nu": 5e-3, "slope_deg": 15.0, "g": 9.81, "rho0": 1000.0, "L": 0.1}
    out = foam_quantities(ds, foam_statistics(ds, 0.15), par)
    assert out["depth"] == 0.0 and np.isnan(out["mass_balance"]) and np.isnan(out["number_density"])
    assert out["u_profile"] < 0.003
    assert out["flux_in_vs_out"] < 0.001
    assert out["flux_in_vs_analytic"] < 0.003 and out["flux_out_vs_analytic"] < 0.003
    assert out["flux_reference"] == pytest.approx(1.3541, rel=1e-4)


@requires_openfoam
def test_turbulent_channel_statistics_are_sane(runs):
    _, ds = runs("turbulent_channel")
    last = ds.isel(time=-1)
    assert np.isnan(ds["u_mean"].isel(time=0)).all()  # before averaging starts
    assert float(last["u_mean"].mean()) == pytest.approx(0.16, rel=0.3)
    assert (last[["u_rms", "v_rms", "w_rms"]].to_array() >= 0).all()


@requires_openfoam
def test_turbulent_channel_writes_its_mid_depth_row_while_it_runs(runs):
    """system/midDepth: from averageStart on, every spectrumInterval, one sample per cell of the
    row just above y = H/2 (at its cells' x and z), the cells' own values: at the written times
    the same as sample_case with interpolation "cell" at the row's centres reads, so the twin's
    spectrum (validation.benchmarks.turbulent_channel) is the same from either."""
    from validation.benchmarks import turbulent_channel as TC
    from validation.foam.read import surface_samples

    record, _ = runs("turbulent_channel")
    samples = surface_samples(record["dir"], "midDepth", "row")
    times = [t for t, _ in samples]
    assert times == pytest.approx([0.05, 0.1, 0.15, 0.2], abs=0.02)         # the steps nearest
    nx, ny, nz = 12, 6, 6
    row_y = (ny // 2 + 0.5) * 0.1 / ny
    grid = {"x": [0.0, 0.4, nx], "y": [row_y - 1e-6, row_y + 1e-6, 1], "z": [0.0, 0.1, nz]}
    cells = sample_case(record["dir"], grid, times="all", interpolation="cell")
    for t in (0.1, 0.2):                        # the written times (writeInterval 0.1)
        rows = samples[int(np.argmin(np.abs(np.array(times) - t)))][1]
        assert rows.shape == (nx * nz, 6)
        at = cells.sel(time=t).isel(y=0)
        for k, c in enumerate("uvw"):
            on_grid = at[c].sel(x=xr.DataArray(rows[:, 0]), z=xr.DataArray(rows[:, 2]), method="nearest")
            assert rows[:, 3 + k] == pytest.approx(on_grid.values, rel=1e-6, abs=1e-9)
    own = TC.foam_mid_depth_spectrum(record["dir"], 0.1, 0.2)
    assert own["times"] == pytest.approx([0.1, 0.15, 0.2], abs=1e-12)
    assert own["samples_per_strip"] == 2 * nx       # strips one x cell wide: two z cells of this mesh
    both = TC.foam_mid_depth_spectrum(record["dir"], 0.2, 0.2)
    last = TC.foam_window_spectrum(cells, 0.2, 0.2, 0.4, 0.1)
    assert both["power"] == pytest.approx(last["power"], rel=1e-6, abs=1e-15)
    assert both["uv"] == pytest.approx(last["uv"], rel=1e-6, abs=1e-15)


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
    assert not list((tmp_path / "run").glob("processor*")), "the reconstructed case replaces the pieces"


@requires_openfoam
def test_two_ranks_give_the_fields_of_one_within_solver_tolerance(tmp_path):
    """open_channel on 10 x 10 cells, decomposed along the flow (inlet and outlet on
    different ranks): the sampled fields of 2 ranks are those of 1 to the solver's
    tolerance (1e-8 on p, 1e-9 on U; written with 8 digits): measured 1e-8 relative."""
    fields = {}
    for ranks in (1, 2):
        record = run_case("open_channel", tmp_path / f"np{ranks}", TINY["open_channel"], parallel=ranks)
        assert record["parallel"] == ranks and ("log.decomposePar" in record["logs"]) == (ranks > 1)
        fields[ranks] = sample_case(tmp_path / f"np{ranks}", GRIDS["open_channel"], times="latest")
    for name in ("u", "v", "p"):
        one, two = fields[1][name].values, fields[2][name].values
        assert np.abs(two - one).max() <= 1e-6 * np.abs(one).max(), name


def test_foam_mass_series_uses_the_case_volume_not_the_grid():
    """compare.foam_series takes the water mass from water_volume when the
    reader gave it; a coarse grid over a smeared interface would drift."""
    from validation.scoring.compare import foam_series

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


# ---------------------------------------------------------------- open_channel metrics, synthetic particles
# The snapshot contract of the SPH scene (sph/scenes/open_channel.yaml, the lead's): per
# particle x y u v rho p mass phase id kind (0 fluid, 1 inflow buffer, 2 outflow buffer),
# attributes time, mass_in, mass_out; run.json mass_balance {initial, inflow, outflow,
# final, created, removed}. These tests stand in for it with lattices.

OC_H, OC_L, OC_NU, OC_R0 = 0.02, 0.1, 5e-3, 0.002
OC_PAR = {"depth": OC_H, "nu": OC_NU, "slope_deg": 15.0, "g": 9.81, "rho0": 1000.0, "L": OC_L}


def _open_channel_lattice(r0=OC_R0, buffer_columns=4, jitter=0.0, seed=0):
    """Fluid on a square lattice over [0, L] x [0, H], buffers of ``buffer_columns``
    columns upstream (kind 1) and downstream (kind 2), u the analytic profile."""
    from validation.metrics import laminar_open_channel_u

    nx, ny = int(round(OC_L / r0)), int(round(OC_H / r0))
    cols = np.arange(-buffer_columns, nx + buffer_columns)
    x, y = np.meshgrid((cols + 0.5) * r0, (np.arange(ny) + 0.5) * r0, indexing="ij")
    x, y = x.ravel(), y.ravel()
    if jitter:
        rng = np.random.default_rng(seed)
        x = x + rng.uniform(-jitter, jitter, x.shape) * r0
        y = np.clip(y + rng.uniform(-jitter, jitter, y.shape) * r0, 1e-6, OC_H - 0.5 * r0)
    kind = np.where(x < 0, 1, np.where(x > OC_L, 2, 0))
    u = laminar_open_channel_u(y, OC_H, OC_NU)
    return {"x": x, "y": y, "u": u, "kind": kind}


def test_open_channel_profile_error_of_the_analytic_lattice_is_zero():
    from validation.metrics import particle_profile_error

    kw = dict(depth=OC_H, nu=OC_NU, x0=OC_L / 2, half_width=OC_R0, bin_width=OC_R0)
    lattice = _open_channel_lattice()
    assert particle_profile_error([lattice], **kw) < 1e-12
    # wherever the particles sit: each is measured against u at its own y
    assert particle_profile_error([_open_channel_lattice(jitter=0.3)], **kw) < 1e-12
    fast = dict(lattice, u=1.01 * lattice["u"])
    assert particle_profile_error([fast], **kw) == pytest.approx(0.01, rel=1e-9)
    # buffers are not the fluid: a wrong inflow buffer does not count at mid-length, nor anywhere
    wrong_buffer = dict(lattice, u=np.where(lattice["kind"] == 1, 0.0, lattice["u"]))
    assert particle_profile_error([wrong_buffer], **kw) < 1e-12
    # the time mean: a snapshot 2 % fast and one 2 % slow average out
    slow = dict(lattice, u=0.98 * lattice["u"])
    assert particle_profile_error([dict(lattice, u=1.02 * lattice["u"]), slow], **kw) < 1e-12


def test_open_channel_depth_from_the_highest_particles():
    from validation.metrics import depth_error, free_surface_depth

    lattice = _open_channel_lattice()
    xc, depth = free_surface_depth(lattice["x"], lattice["y"], lattice["kind"], OC_R0, OC_L)
    assert len(xc) == 25 and np.allclose(depth, OC_H)  # top row at H - r0/2, plus r0/2
    assert depth_error([lattice], OC_H, OC_R0, OC_L) < 1e-12
    # the top row missing over 0.04 < x < 0.05: the depth there is H - r0, 10 % low
    keep = ~((lattice["y"] > OC_H - OC_R0) & (lattice["x"] > 0.04) & (lattice["x"] < 0.05))
    dip = {k: v[keep] for k, v in lattice.items()}
    assert depth_error([dip], OC_H, OC_R0, OC_L) == pytest.approx(OC_R0 / OC_H, rel=1e-9)
    assert depth_error([dip, lattice], OC_H, OC_R0, OC_L) == pytest.approx(0.5 * OC_R0 / OC_H, rel=1e-9)


def test_open_channel_number_density_finds_a_void_behind_the_inlet():
    from validation.metrics import inlet_number_density_deficit

    h = 1.3 * OC_R0
    lattice = _open_channel_lattice()
    full = inlet_number_density_deficit([lattice], h, OC_L)
    assert full["deficit"] < 1e-12 and full["inlet"] > 0
    # the inflow buffer's last column (x = -r0/2) missing: a gap of one r0 at the inlet
    keep = ~((lattice["kind"] == 1) & (lattice["x"] > -OC_R0))
    gap = inlet_number_density_deficit([{k: v[keep] for k, v in lattice.items()}], h, OC_L)
    assert gap["deficit"] > 0.02  # measured 0.23
    assert gap["interior"] == pytest.approx(full["interior"], rel=1e-12)
    # the buffer 0.2 r0 too far upstream is already 8 % short
    shifted = dict(lattice, x=np.where(lattice["kind"] == 1, lattice["x"] - 0.2 * OC_R0, lattice["x"]))
    assert inlet_number_density_deficit([shifted], h, OC_L)["deficit"] > 0.05
    # no fluid at all within h of the inlet: a void, deficit 1
    keep = ~((lattice["kind"] == 0) & (lattice["x"] < h))
    empty = inlet_number_density_deficit([{k: v[keep] for k, v in lattice.items()}], h, OC_L)
    assert empty["deficit"] == pytest.approx(1.0)
    # a jittered lattice (+-0.1 r0) stays within the 2 % of the config (measured 0.2 %)
    jittered = [_open_channel_lattice(jitter=0.1, seed=s) for s in range(4)]
    assert inlet_number_density_deficit(jittered, h, OC_L)["deficit"] < 0.02


def test_open_channel_flux_and_mass_ledgers():
    from validation.metrics import flux_balance, flux_rates, mass_balance_residual, open_channel_flux

    q = 1000.0 * open_channel_flux(OC_H, OC_NU)
    assert q == pytest.approx(1000 * 9.81 * np.sin(np.radians(15)) * OC_H**3 / (3 * OC_NU))
    t = np.arange(0, 1.0001, 0.05)
    mass_in = 0.7 + q * t
    mass_out = np.where(t < 0.3, 0.0, 1.005 * q * (t - 0.3))  # nothing leaves before 0.3 s
    rates = flux_rates(t, mass_in, mass_out, t1=0.3)
    assert (rates["t1"], rates["t2"]) == pytest.approx((0.3, 1.0))
    assert rates["in"] == pytest.approx(q) and rates["out"] == pytest.approx(1.005 * q)
    balance = flux_balance(rates["in"], rates["out"], q)
    assert balance["in_vs_out"] == pytest.approx(0.005)
    assert balance["in_vs_analytic"] == pytest.approx(0.0, abs=1e-12)
    assert balance["out_vs_analytic"] == pytest.approx(0.005)
    assert np.isnan(flux_rates(t[:1], mass_in[:1], mass_out[:1])["in"])
    # a ledger in steps of one particle (4e-3 kg/m): both within one particle over the window
    particle = 4e-3
    stepped_in = particle * np.floor((0.7 + q * t) / particle)
    for method in ("endpoints", "fit"):
        rate = flux_rates(t, stepped_in, stepped_in, t1=0.3, method=method)["in"]
        assert abs(rate - q) < particle / 0.7
    assert flux_rates(t, mass_in, mass_out, t1=0.3, method="fit")["in"] == pytest.approx(q)
    with pytest.raises(ValueError, match="endpoints or fit"):
        flux_rates(t, mass_in, mass_out, method="mean")
    ledger = {"initial": 0.4, "inflow": 1.354, "outflow": 1.350, "final": 0.404, "created": 1.4, "removed": 1.39}
    assert mass_balance_residual(ledger) < 1e-14
    assert mass_balance_residual(dict(ledger, final=0.403)) == pytest.approx(0.001 / 0.4)
    assert np.isnan(mass_balance_residual({}))


def test_open_channel_metrics_read_the_snapshot_contract(tmp_path):
    """The compare stage end to end on a made-up SPH run: lattice snapshots written as
    the scene will write them, run.json with its mass ledger, the config's metrics."""
    import yaml

    from validation.scoring.compare import evaluate, load_runs

    run_dir = tmp_path / "run"
    (run_dir / "snapshots").mkdir(parents=True)
    lattice = _open_channel_lattice()
    n = len(lattice["x"])
    q = 1000.0 * 9.81 * np.sin(np.radians(15)) * OC_H**3 / (3 * OC_NU)
    mass = np.full(n, 1000.0 * OC_R0**2)
    for k, t in enumerate(np.arange(0, 0.51, 0.05)):
        data = {name: ("particle", lattice[name]) for name in ("x", "y", "u", "kind")}
        data.update(v=("particle", np.zeros(n)), rho=("particle", np.full(n, 1000.0)), p=("particle", np.zeros(n)),
                    mass=("particle", mass), phase=("particle", np.zeros(n, dtype=int)), id=("particle", np.arange(n)))
        xr.Dataset(data, attrs={"time": t, "mass_in": q * t, "mass_out": q * t}).to_netcdf(
            run_dir / "snapshots" / f"snap_{k:06d}.nc")
    fluid_mass = float(mass[lattice["kind"] == 0].sum())
    (run_dir / "run.json").write_text(json.dumps({
        "status": "finished", "particles": n,
        "scene": {"particles": {"spacing": OC_R0, "h_over_spacing": 1.3}},
        "mass_balance": {"initial": fluid_mass, "inflow": q * 0.5, "outflow": q * 0.5, "final": fluid_mass,
                         "created": q * 0.5, "removed": q * 0.5}}))
    config = yaml.safe_load((Path(__file__).parents[1] / "config" / "config.yaml").read_text())
    bench = config["benchmarks"]["open_channel"]
    missing = str(tmp_path / "missing.nc")
    inputs = {"sph_fields": [missing], "sph_statistics": [missing], "sph_series": [missing], "sph_runs": [str(run_dir)]}
    bench = dict(bench, sph=dict(bench["sph"], spacings=[OC_R0]))
    record = evaluate(bench, load_runs(inputs, bench), "validation/reference_data")
    values = record["runs"][0]["metrics"]
    assert "_errors" not in values, values
    assert set(values) == {m["name"] for m in bench["metrics"]}
    for m in record["summary"]:
        assert m["sph_pass"] is True, m
    assert values["u_profile_mid_rel_l2"] < 1e-12 and values["depth_max_rel_error"] < 1e-12
    assert values["flux_in_vs_out"] < 1e-12 and values["mass_balance"] < 1e-15


@requires_openfoam
def test_spillway_twin_starts_with_water_filled_cavities_and_runs_as_les(runs, tmp_path):
    """waterCavities 1 (the default, as the SPH scene): at t = 0 the cells under the pseudo-bottom
    are water and the chute above is air; turbulence LES selects Smagorinsky with the SPH scene's
    C_S = 0.01 (Ck = 2.19e-3 at Ce = 1.048: Ck^1.5 / Ce^0.5 = C_S^2)."""
    _, ds = runs("stepped_spillway")
    a0 = ds["alpha_water"].sel(time=0.0)
    # the foot of riser 2, 44 mm under the pseudo-bottom (cells of ~20 mm, cellPoint sampling)
    assert float(a0.sel(x=0.195, y=0.11, method="nearest")) > 0.9
    assert float(a0.sel(x=0.15, y=0.25, method="nearest")) == pytest.approx(0.0)    # above the pseudo-bottom
    record = run_case("stepped_spillway", tmp_path, {**TINY["stepped_spillway"], "turbulence": "LES",
                                                     "endTime": 0.01})
    log = (tmp_path / "log.interFoam").read_text()
    assert "Selecting LES turbulence model Smagorinsky" in log
    ck = float(log.split("Ck")[1].split(";")[0])
    ce = float(log.split("Ce")[1].split(";")[0])
    assert ck**1.5 / ce**0.5 == pytest.approx(0.01**2, rel=0.01)
    assert record["time_steps"] > 0
