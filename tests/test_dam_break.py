"""The dam-break scenes and the density stability options (sph/density_diffusion.py).

Coarse (L/10 to L/20) and short: the whole file runs in well under a minute
once the Numba cache is warm.
"""
import numpy as np
import pytest

from sph import integrators, scene, simulation

COARSE = "particles.spacing=0.0146"  # L/10: 10 x 20 water particles


def _run(sim, t_stop):
    while True:
        status, bad, _ = sim.advance(t_stop, 100_000)
        if status != integrators.RUNNING:
            return status, bad


@pytest.mark.parametrize("name", ["dam_break", "dam_break_obstacle", "dam_break_obstacle_air"])
def test_scene_loads_and_steps(name):
    sim = simulation.Simulation(scene.load(name, [COARSE]))
    status, bad, steps = sim.advance(1.0, 5)
    assert status == integrators.RUNNING and steps == 5, sim.failure_message(status, bad)
    assert np.all(np.isfinite(sim.u)) and np.all(np.isfinite(sim.rho))


def test_obstacle_air_layer_is_where_air_gets_trapped():
    s = scene.load("dam_break_obstacle_air", [COARSE])
    sim = simulation.Simulation(s)
    air = sim.phase == sim.phases.index("air")
    assert air.any() and (~air).any()
    assert sim.phase_rho0[sim.phases.index("air")] == pytest.approx(1000.0 / 20)
    # beside the column, below a third of its height, never inside the obstacle
    assert sim.x[air].min() > 0.1461 and sim.y[air].max() < 0.292 / 3
    inside = (sim.x[air] > 0.292) & (sim.x[air] < 0.316) & (sim.y[air] < 0.048)
    assert not inside.any()
    assert sim.volume_form  # two phases: continuity in volume form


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
    from validation import dam_break as D

    T, lo, hi = D.experiment_band()
    tf, lf = D.scaling()
    mid = 0.5 * (lo + hi)
    inside = D.front_errors(T / tf, mid / lf)
    assert inside["inside_band"] and inside["max_excess_over_L"] == 0.0
    assert abs(inside["T_at_Z3"] - 2.70) < 0.05
    fast = D.front_errors(T / tf, (mid + 0.3) / lf)
    assert fast["max_excess_over_L"] == pytest.approx(0.3, abs=0.02) and fast["max_rel_error"] > 0
