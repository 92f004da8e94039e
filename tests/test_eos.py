"""The equation of state (11) per phase, with a background pressure (sph/eos.py)."""
import numpy as np
import pytest

from sph import eos, scene, simulation


def test_air_with_gamma_1_4_and_background_B_is_the_adiabatic_ideal_gas():
    """p = B((rho/rho0)^1.4 - 1) + p_b with p_b = B = rho0 c0^2/1.4 is p_b (rho/rho0)^1.4."""
    rho0, c0, gamma = 1.2, 343.0, 1.4
    B = eos.tait_B(rho0, c0, gamma)
    rho = np.array([0.5, 1.0, 1.2, 1.5, 3.0])
    p = np.empty_like(rho)
    eos.pressures(rho, np.zeros(5, np.int64), np.array([rho0]), np.array([B]), np.array([gamma]), B, p)
    assert np.allclose(p, B * (rho / rho0) ** gamma, rtol=1e-12)
    assert B == pytest.approx(1.008e5, rel=1e-3)    # real air: c0 = 343 m/s gives about 1 atm
    assert (p > 0).all()                            # no tension at any expansion


def closed_tank(background):
    """Water below air at rest in a closed 2D box, hydrostatic start, density ratio 1/1000."""
    raw = {
        "name": "tank", "dimension": 2,
        "domain": {"lo": [-0.01, -0.01], "hi": [0.11, 0.11]},
        "particles": {"spacing": 0.005, "h_over_spacing": 1.3},
        "phases": {"water": {"rho0": 1000.0, "mu": 1e-3, "c0": 20.0},
                   "air": {"rho0": 1.0, "mu": 1.8e-5, "c0": 340.0, "gamma": 1.4}},
        "fluid": [{"phase": "water", "lo": [0.0, 0.0], "hi": [0.1, 0.05], "hydrostatic_surface": 0.05},
                  {"phase": "air", "lo": [0.0, 0.05], "hi": [0.1, 0.1], "hydrostatic_surface": 0.1}],
        "gravity": {"magnitude": 9.81},
        "walls": {"treatment": "wall_layer", "geometry": [
            {"type": "polyline", "points": [[0.0, 0.1], [0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]]}]},
        "physics": {"pressure_gradient": "interface", "background_pressure": background,
                    "density_diffusion": {"delta": 0.1, "hydrostatic": True}},
        "time": {"end": 1.0, "output_interval": 1.0},
    }
    return simulation.Simulation(scene.resolve(raw))


@pytest.mark.full
def test_background_pressure_reaches_the_momentum_pass_and_not_the_snapshots():
    """A small p_b (100 Pa) keeps the tank at rest as without it, the snapshots carry the gauge
    pressure.  (p_b is not free: in this tank after 0.02 s the largest water speed is 0.017 m/s
    without it and with 100 Pa, 0.045 with 1 kPa, 0.16 with 10 kPa, and at 100 kPa (~B_air) the
    air leaves its density band at step 587: the kernel sums' errors times p_b / rho drive the
    particles, air most, rho_air being 1 kg/m3; see sph/eos.py.)"""
    speeds = {}
    for background in (0.0, 100.0):
        sim = closed_tank(background)
        status, _, steps = sim.advance(0.02, 10**6)
        assert status == 1 and steps > 1000
        water = sim.phase == 0
        speeds[background] = float(np.hypot(sim.u, sim.v)[water].max())
        fields = sim.fields()
        assert fields["p"][water].min() > -200.0 and fields["p"][water].max() < 1000.0 * 9.81 * 0.05 * 1.5
        assert sim.attrs("snapshot")["background_pressure"] == background
    assert speeds[100.0] < 1.5 * speeds[0.0]
    # the pressure the momentum pass used has the background in it
    sim = closed_tank(1.0e4)
    sim.advance(1e-4, 1)
    assert sim.p.min() > 0.5e4


def test_the_scene_refuses_a_negative_background_pressure():
    with pytest.raises(scene.SceneError, match="background_pressure"):
        scene.load("dam_break_obstacle_air", ["physics.background_pressure=-1"])


def test_a_density_floor_on_water_only_leaves_the_air_free_to_expand():
    """physics.density_floor: [water]: water is held at rho >= rho_0, air may expand below its rho_0."""
    from sph import density_diffusion

    rho = np.array([990.0, 1010.0, 0.9, 1.1])
    phase = np.array([0, 0, 1, 1])
    density_diffusion.apply_floor(rho, phase, np.array([1000.0, 1.0]), np.array([True, False]))
    assert rho.tolist() == [1000.0, 1010.0, 0.9, 1.1]
    sim = closed_tank(0.0)
    assert sim.density_floor is None
    for floor, expected in ((True, [True, True]), (["water"], [True, False]), (["air"], [False, True])):
        sc = scene.resolve({**sim.scene, "physics": {**sim.scene["physics"], "density_floor": floor}})
        assert simulation.Simulation(sc).density_floor.tolist() == expected
