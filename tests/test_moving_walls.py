"""Moving walls as geometry: a box whose position is a function of time (the dam-break gate)."""
import numpy as np
import pytest

from sph import integrators, scene, simulation, walls
from validation.benchmarks.dam_break_front import L

COARSE = "particles.spacing=0.0146"      # L/10: 10 x 20 particles


def test_displacement_is_at_rest_then_ramps_then_moves_at_the_speed_then_stops():
    d = walls.displacement
    assert d(0.05, 0.1, 0.0, np.inf) == 0.0                      # before the start
    assert d(0.15, 0.1, 0.1, np.inf) == pytest.approx(0.5 * 0.05**2 / 0.1)   # during the ramp
    assert d(0.5, 0.1, 0.1, np.inf) == pytest.approx(0.4 - 0.05)  # V (t - start - ramp/2)
    assert d(0.5, 0.1, 0.0, 0.3) == pytest.approx(0.2)            # held after the stop


def test_the_gate_box_is_where_its_motion_puts_it():
    s = scene.load("dam_break_gate", [COARSE, "walls.geometry.1.motion.velocity=[0, 2.0]"])
    W = walls.walls_group(s["walls"]["geometry"], 2)
    walls.move_boxes(W.boxes, W.boxes0, W.box_motion, 0.1)
    assert W.boxes[0, 1] == pytest.approx(0.2) and W.boxes[0, 4] == pytest.approx(0.8)
    assert W.boxes[0, 0] == pytest.approx(0.146) and W.boxes[0, 3] == pytest.approx(0.166)


def front(sim):
    water = sim.phase == 0
    return sim.x[water].max()


@pytest.mark.full
def test_a_closed_gate_holds_the_column_and_the_lifted_gate_releases_it():
    """Gate lifted from t = 0.1 s: until then the column stands (front at L, speeds of the
    acoustic start-up only); 0.2 s after the lift the front has left the gate."""
    sim = simulation.Simulation(scene.load("dam_break_gate", [
        COARSE, "walls.geometry.1.motion.start=0.1", "walls.geometry.1.motion.velocity=[0, 1.5]"]))
    status, bad, _ = sim.advance(0.09, 10**6)
    assert status == integrators.REACHED, sim.failure_message(status, bad)
    assert front(sim) < L and np.hypot(sim.u, sim.v).max() < 0.1 * np.sqrt(9.81 * 2 * L)
    status, bad, _ = sim.advance(0.3, 10**6)
    assert status == integrators.REACHED, sim.failure_message(status, bad)
    assert front(sim) > L + 0.05
    assert sim.signed.min() >= 0.0                     # nobody inside the tank or the gate
