"""The dam-break scenes and the density stability options (sph/density_diffusion.py).

Coarse (L/10 to L/20) and short: the whole file runs in well under a minute
once the Numba cache is warm.
"""
import numpy as np
import pytest

from sph import eos, integrators, scene, simulation

COARSE = "particles.spacing=0.0146"  # L/10: 10 x 20 water particles
MEDIUM = "particles.spacing=0.0073"  # L/20: where the air case blew up at t = 0.0026 s


def _run(sim, t_stop):
    while True:
        status, bad, _ = sim.advance(t_stop, 100_000)
        if status != integrators.RUNNING:
            return status, bad


@pytest.mark.parametrize("spacing", [COARSE, MEDIUM])
def test_obstacle_air_layer_is_where_air_gets_trapped(spacing):
    s = scene.load("dam_break_obstacle_air", [spacing])
    sim = simulation.Simulation(s)
    air = sim.phase == sim.phases.index("air")
    assert air.any() and (~air).any()
    assert sim.phase_rho0[sim.phases.index("air")] == pytest.approx(1000.0 / 20)
    # beside the column, below a third of its height, never inside the obstacle (nor within
    # r0/2 of it; at L/20 the floor row inside the box was placed: the floor is nearer than the box face)
    assert sim.x[air].min() > 0.1461 and sim.y[air].max() < 0.292 / 3
    m = 0.5 * sim.r0 * (1 - 1e-9)
    inside = (sim.x > 0.292 - m) & (sim.x < 0.316 + m) & (sim.y < 0.048 + m)
    assert not inside.any()
    assert sim.volume_form  # two phases: continuity in volume form
    assert sim.interface_form  # and the Colagrossi-Landrini pressure term


@pytest.mark.full
def test_air_case_runs_past_the_old_blow_up():
    """The scene as it was (the pressure term of (8), c0_air = c0_water, no floor) blows up within a few ms at L/20."""
    sim = simulation.Simulation(scene.load("dam_break_obstacle_air", [MEDIUM]))
    status, bad = _run(sim, 0.02)
    assert status == integrators.REACHED, sim.failure_message(status, bad)
    old = simulation.Simulation(scene.load("dam_break_obstacle_air", [
        MEDIUM, "physics.pressure_gradient=symmetric", "phases.air.c0=24.0", "physics.density_floor=false"]))
    status, bad = _run(old, 0.02)
    assert status == integrators.DENSITY and old.phase[bad] == old.phases.index("air")


def _two_phase_box(pressure_gradient, n=16, r0=0.01):
    """Periodic box, water below, air (1/20) above, no gravity and no walls."""
    L = n * r0
    raw = {"name": "box", "dimension": 2, "domain": {"lo": [0.0, 0.0], "hi": [L, L], "periodic": [True, True]},
           "particles": {"spacing": r0},
           "phases": {"water": {"rho0": 1000.0, "mu": 1e-3, "c0": 10.0}, "air": {"rho0": 50.0, "mu": 1.8e-5, "c0": 20.0}},
           "fluid": [{"phase": "water", "lo": [0.0, 0.0], "hi": [L, L / 2]}, {"phase": "air", "lo": [0.0, L / 2], "hi": [L, L]}],
           "gravity": {"magnitude": 0.0}, "physics": {"pressure_gradient": pressure_gradient},
           "time": {"end": 1.0, "output_interval": 1.0}}
    return simulation.Simulation(scene.resolve(raw))


@pytest.mark.full
def test_interface_pressure_term_conserves_momentum_and_keeps_a_uniform_pressure_at_rest():
    """(p_a + p_b)/(rho_a rho_b) is antisymmetric per pair; with one pressure in both phases it exerts no force,
    where (8)'s p_a/rho_a^2 + p_b/rho_b^2 weighted by the masses accelerates the interface rows."""
    acc = {}
    for form in ("interface", "symmetric"):
        sim = _two_phase_box(form)
        # the same pressure p = 100 Pa in both phases
        for k, name in enumerate(sim.phases):
            sel = sim.phase == k
            sim.rho[sel] = eos.tait_density(100.0, sim.phase_rho0[k], sim.phase_B[k], sim.phase_gamma[k])
        sim.mass[:] = sim.rho * sim.r0**2
        sim.advance(1.0, 1)
        acc[form] = np.hypot(sim.ax, sim.ay).max()
    assert acc["interface"] < 1e-6 * acc["symmetric"] and acc["symmetric"] > 1.0
    sim = _two_phase_box("interface")
    rng = np.random.default_rng(5)
    sim.u[:] = 0.1 * rng.standard_normal(sim.n)
    sim.v[:] = 0.1 * rng.standard_normal(sim.n)
    before = np.array([np.sum(sim.mass * sim.u), np.sum(sim.mass * sim.v)])
    scale = np.sum(sim.mass * np.hypot(sim.u, sim.v))
    status, bad, steps = sim.advance(1.0, 20)
    assert steps == 20, sim.failure_message(status, bad)
    after = np.array([np.sum(sim.mass * sim.u), np.sum(sim.mass * sim.v)])
    assert np.abs(after - before).max() < 1e-12 * scale


# through the impact, each treatment compiling a kernel set of its own: the full tier (the fast one
# steps the shipped dam break, interpreted, in tests/test_scene.py)
@pytest.mark.full
@pytest.mark.parametrize("treatment", ["wall_layer", "free_slip", "repulsive"])
def test_mass_conserved_and_no_particle_in_a_wall(treatment):
    """Through the impact on the right wall (t ~ 0.29 s): same particles, same mass, none in a wall."""
    extra = ["physics.artificial_viscosity={alpha: 0.1}"] if treatment == "free_slip" else []
    sim = simulation.Simulation(scene.load("dam_break", [COARSE, f"walls.treatment={treatment}",
                                                         "physics.density_diffusion={delta: 0.1}", *extra]))
    n0, ids = sim.n, np.sort(sim.pid)
    m0 = sim.mass[np.argsort(sim.pid)].copy()
    for t in (0.1, 0.2, 0.3, 0.4):
        status, bad = _run(sim, t)
        assert status == integrators.REACHED, sim.failure_message(status, bad)
        assert sim.n == n0 and np.array_equal(np.sort(sim.pid), ids)
        # exactly: every particle keeps its mass (compared by id: the sum's order changes with the sort)
        assert np.array_equal(sim.mass[np.argsort(sim.pid)], m0)
        assert sim.signed.min() >= 0.0


def _column(extra=()):
    """A water column at rest, hydrostatic, in a closed box (no flow should start)."""
    return simulation.Simulation(scene.load("dam_break", [
        COARSE, "fluid.0.hi=[0.584, 0.146]", "fluid.0.hydrostatic_surface=0.146", "physics.les=null",
        "physics.density_diffusion=null", *extra]))


def _first_step_drho(extra):
    sim = _column(extra)
    rho0 = sim.rho.copy()
    pid0 = sim.pid.copy()
    sim.advance(1.0, 1)
    back = np.empty_like(rho0)
    back[pid0] = rho0
    return sim.rho - back[sim.pid], sim


@pytest.mark.full
def test_delta_sph_with_hydrostatic_correction_leaves_a_column_at_rest():
    """Fourtakas et al. (2019): the diffusion of a hydrostatic column vanishes; without the correction it does not."""
    base, _ = _first_step_drho([])
    plain, _ = _first_step_drho(["physics.density_diffusion={delta: 0.1, hydrostatic: false}"])
    corrected, _ = _first_step_drho(["physics.density_diffusion={delta: 0.1, hydrostatic: true}"])
    d_plain = np.abs(plain - base).max()
    d_corr = np.abs(corrected - base).max()
    assert d_plain > 0.0
    assert d_corr < 0.05 * d_plain
    # and over 0.2 s the corrected column stays at rest as well as without diffusion
    speeds = {}
    for key, extra in (("none", []), ("delta", ["physics.density_diffusion={delta: 0.1}"])):
        sim = _column(extra)
        status, bad = _run(sim, 0.2)
        assert status == integrators.REACHED, sim.failure_message(status, bad)
        speeds[key] = np.hypot(sim.u, sim.v).max()
    assert speeds["delta"] < 0.05 * np.sqrt(9.81 * 0.146)
    assert speeds["delta"] <= 1.5 * speeds["none"] + 1e-3


@pytest.mark.full
def test_density_diffusion_smooths_density_noise():
    """Random density noise on a column decays faster with delta-SPH."""
    spread = {}
    for key, extra in (("none", []), ("delta", ["physics.density_diffusion={delta: 0.1}"])):
        sim = _column(extra)
        rng = np.random.default_rng(3)
        sim.rho *= 1.0 + 0.002 * rng.standard_normal(sim.n)
        sim.advance(1.0, 20)
        # subtract the hydrostatic trend: noise is what is left
        fit = np.polyval(np.polyfit(sim.y, sim.rho, 1), sim.y)
        spread[key] = np.std(sim.rho - fit)
    assert spread["delta"] < 0.8 * spread["none"]


@pytest.mark.full
def test_density_floor_keeps_pressure_non_negative():
    sim = simulation.Simulation(scene.load("dam_break", [COARSE, "physics.density_floor=true"]))
    status, bad = _run(sim, 0.3)
    assert status == integrators.REACHED, sim.failure_message(status, bad)
    assert np.all(sim.rho >= sim.phase_rho0[sim.phase])
    off = simulation.Simulation(scene.load("dam_break", [COARSE, "physics.density_diffusion=null"]))
    _run(off, 0.3)
    assert np.any(off.rho < off.phase_rho0[off.phase])  # without it, the splash goes under-dense


def test_options_off_by_default():
    assert scene.DEFAULTS["physics"]["density_diffusion"] is None
    assert scene.DEFAULTS["physics"]["density_floor"] is False
    sim = simulation.Simulation(scene.load("laminar_channel"))
    assert sim.diffusion is None and sim.density_floor is None
    on = simulation.Simulation(scene.load("dam_break"))  # the dam breaks switch delta-SPH on
    assert on.diffusion == pytest.approx(2 * 0.1 * on.h) and on.phase_rho0_over_c02[0] > 0


def test_bad_option_is_refused():
    with pytest.raises(scene.SceneError, match="density_diffusion"):
        scene.load("dam_break", ["physics.density_diffusion={delta: 2.0}"])


def test_front_errors_against_the_band():
    from validation.benchmarks import dam_break_front as D

    T, lo, hi = D.experiment_band()
    tf, lf = D.scaling()
    mid = 0.5 * (lo + hi)
    inside = D.front_errors(T / tf, mid / lf)
    assert inside["inside_band"] and inside["max_excess_over_L"] == 0.0
    assert abs(inside["T_at_Z3"] - 2.70) < 0.05
    fast = D.front_errors(T / tf, (mid + 0.3) / lf)
    assert fast["max_excess_over_L"] == pytest.approx(0.3, abs=0.02) and fast["max_rel_error"] > 0


def test_stability_rows_summary_and_report_entry(tmp_path):
    """The table's rows cover issue 5's settings; summary, HTML and the report index's link from fake rows."""
    from validation.report import pages as P
    from validation.benchmarks import dam_break as D, dam_break_stability as S

    assert [S.air_c0(r) for r in (20, 100, 1000)] == [47.9, 107.0, 338.5]
    full = S.rows(0.0073, "full")
    values = " ".join(v for _, v, _, _ in full)
    for text in ("1/20", "1/100", "1/1000", "10 x u_max", "20 x u_max", "40 x u_max", "dt_factor = 4", "L/40",
                 "air gamma 1.4, density floor on water only"):
        assert text in values
    with pytest.raises(ValueError, match="quick, default, full"):
        S.rows(0.0073, "all")
    fe = {"max_excess_over_L": 0.5, "rms_excess_over_L": 0.3, "max_rel_error": 0.2, "rms_rel_error": 0.1,
          "T_at_Z3": 2.3, "T_at_Z3_experiment": 2.7, "inside_band": False}
    row = {"scene": "dam_break", "overrides": [], "message": "stable to 1 s", "t_reached": 1.0, "particles": 800,
           "steps": 100, "wall_time_s": 1.0, "mass_exact": True}
    rows = [{**row, "setting": "dt_factor", "value": "dt_factor = 1", "stable": True},
            {**row, "setting": "dt_factor", "value": "dt_factor = 2", "stable": False, "message": "blow-up at step 9"},
            {**row, "setting": "resolution", "value": "r0 = L/20 = 0.0073 m", "stable": True, "front": fe},
            {**row, "setting": "density_ratio", "value": "1/1000: interface term", "stable": True}]
    summary = S.summarise(rows)
    assert summary["largest stable dt_factor (tried 1, 2)"] == "1"
    assert "none of the resolutions tried" in summary["coarsest resolution with the front inside the band (T <= 2.7)"]
    assert summary["density ratio 1/1000"] == "interface term: stable"
    result = {"spacing": 0.0073, "t_end": 1.0, "row_set": "full", "max_wall": 300.0, "rows": rows, "summary": summary}
    assert "blow-up at step 9" in S.table_html(result)
    result["html"] = S.table_html(result)
    record = {"spacing": 0.00365, "obstacle_spacing": 0.0073, "front_errors": {"wall_layer": fe},
              "trapped_air": [{"t": 0.4, "sph_trapped_air_area_m2": 1e-3, "vof_trapped_air_area_m2": 2e-3}],
              "runs": {"dam_break wall_layer": {**row, "status": "stable", "cost_us_per_particle_step": 1.0}}}
    entry = D.report_entry(record, result, "dam_break_study.html")
    P.index_page([], {}, [], "smoke", {"sph": "test"}, tmp_path / "index.html", [entry])
    assert '<a href="dam_break_study.html">' in (tmp_path / "index.html").read_text()
    assert any("1/1000" in line for line in entry["summary"])
    # the page: without the real-air rows it says how to run them, with them it shows their table
    D.write_page(record, [], tmp_path / "study.html", result)
    assert "validation.benchmarks.air_robustness run" in (tmp_path / "study.html").read_text()
    from validation.benchmarks import air_robustness as AR

    air_rows = [{"name": "obstacle_filled_0.0146", "scene": AR.OBSTACLE, "what": "filled", "status": "finished",
                 "message": "", "time": 1.0, "end": 1.0, "steps": 1, "particles": 1, "wall_time_s": 1.0,
                 "air_rho_over_rho0": [0.99, 1.0, 1.03, 1.06], "air_speed_max": 8.0,
                 "water_rho_over_rho0": [1.0, 1.02], "mass_residual": {"water": 0.0, "air": 1e-17}}]
    air = {"t_end": 1.0, "rows": air_rows, "headline": AR.headline(air_rows)}
    D.write_page(record, [], tmp_path / "study.html", result, air)
    page = (tmp_path / "study.html").read_text()
    assert "obstacle, air filling the tank, shifting: 1 of 1 rows to the end" in page
    assert "<td>obstacle_filled_0.0146</td>" in page
    record["air_robustness"] = air["headline"]
    assert "real air (1/1000), obstacle, air filling the tank, shifting: 1 of 1 rows to the end" in \
        D.report_entry(record, result, "dam_break_study.html")["summary"]


def test_outlines_leave_out_the_times_no_run_reached(tmp_path):
    """A run that stopped at 0.1 s draws one panel, not eight with seven empty; none at all, no figure."""
    import matplotlib.image

    from validation.benchmarks import dam_break as D

    x = np.linspace(0.0, 0.1, 20)
    snap = {"x": x, "y": 0.5 * x, "phase": np.zeros(20, dtype=int)}
    runs = {"wall_layer": {"snapshots": {0.1: snap}}}
    out = D.fig_outlines(runs, None, tmp_path / "outlines.png", times=D.OUTLINE_TIMES)
    assert matplotlib.image.imread(out).shape[1] == 4 * 110  # one column of 4 inches at 110 dpi
    assert D.fig_outlines({"wall_layer": {"snapshots": {}}}, None, tmp_path / "none.png") is None


# every kernel (sph/kernel.py) through the impact at L/10: one compiled set (the kernel is a run-time
# code), the dam break's own options; the full tier, a second of simulated time each
@pytest.mark.full
@pytest.mark.parametrize("kernel_name", ["cubic_spline", "wendland_c2", "wendland_c4"])
def test_every_kernel_runs_the_dam_break_through_the_impact_with_the_front_in_the_published_spread(kernel_name):
    """Stable to t = 0.4 s (the impact on the far wall is at ~0.29 s), every particle's mass kept,
    and the front's relative RMS against Koshizuka et al. (1995) to T = 2.7 under the workflow's
    threshold, 0.16 (the MPS front of Koshizuka & Oka 1996 on the same metric: config/config.yaml)."""
    from validation.benchmarks import dam_break_front as D

    out = D.run_case("dam_break", [COARSE, f"particles.kernel={kernel_name}"], t_end=0.4, every=0.01,
                     log=lambda *_: None)
    assert out["status"] == "stable", out["message"]
    assert out["mass_exact"]
    errors = D.front_errors(out["t"], out["front_x"])
    assert errors["rms_rel_error"] < 0.16, errors
