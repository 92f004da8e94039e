"""Wall geometry: distances, normals, the inside-a-wall test and the pressure support."""
import numpy as np
import pytest

from sph import kernel, walls


def geometry(points, wall_list, h=0.01, corners="faces", support=False):
    x = np.ascontiguousarray(points[:, 0])
    y = np.ascontiguousarray(points[:, 1])
    out = [np.zeros(len(x)) for _ in range(7)]
    walls.geometry(x, y, None, walls.walls_group(wall_list, 2, corners), h,
                   walls.Geometry(out[0], out[1], out[2], None, out[4], out[5], None, out[6]))
    if support:
        return out[4], out[5]                      # S
    return out[0], out[1], out[2], out[6]        # rn, nx, ny, signed


def quadrature_support(point, inside, h=0.01, step=2.5e-4):
    """S = -integral over the solid of grad_a W(r_a - r') dV' by the midpoint rule (2D)."""
    reach = kernel.SUPPORT * h
    g = np.arange(-reach + 0.5 * step, reach, step)
    X, Y = np.meshgrid(point[0] + g, point[1] + g, indexing="ij")
    dx, dy = point[0] - X, point[1] - Y
    r = np.hypot(dx, dy)
    F = np.array([kernel.gradient_factor(v, h, kernel.sigma(2, kernel.CUBIC_SPLINE), 2, kernel.CUBIC_SPLINE) if v < reach else 0.0
                  for v in r.ravel()]).reshape(r.shape)
    solid = inside(X, Y)
    return -np.sum(F * dx * solid) * step**2, -np.sum(F * dy * solid) * step**2


def test_tank_polyline_distances_and_normals():
    tank = [{"type": "polyline", "points": [[0, 1], [0, 0], [1, 0], [1, 1]]}]
    rn, nx, ny, signed = geometry(np.array([[0.5, 0.1], [0.05, 0.5], [0.5, -0.02]]), tank)
    assert np.allclose(rn, [0.1, 0.05, 0.02])
    assert np.allclose(np.c_[nx, ny][:2], [[0, 1], [1, 0]])
    assert signed[0] > 0 and signed[1] > 0 and signed[2] < 0     # below the floor: inside the wall


def test_inside_an_obstacle_on_the_floor_is_inside_even_near_the_floor():
    """A point inside a box standing on the floor is nearer the floor than the box's faces."""
    scene_walls = [{"type": "polyline", "points": [[0, 1], [0, 0], [1, 0], [1, 1]]},
                   {"type": "box", "lo": [0.4, -0.1], "hi": [0.5, 0.2]}]
    rn, nx, ny, signed = geometry(np.array([[0.45, 0.01], [0.6, 0.01], [0.45, 0.25]]), scene_walls)
    assert signed[0] < 0                                          # in the box, 0.01 above the floor
    assert signed[1] > 0 and np.isclose(rn[1], 0.01)              # fluid beside it: the floor is nearest
    assert signed[2] > 0 and np.isclose(rn[2], 0.05) and np.isclose(ny[2], 1.0)


@pytest.mark.parametrize("dim", [2, 3])
def test_the_strip_table_over_a_whole_face_is_the_flat_wall_support(dim):
    """2 C(delta, 2h) = phi_hat(delta): a face from -2h to 2h is the whole plane as far as W reaches."""
    strip, table = walls.strip_table(dim, kernel.CUBIC_SPLINE), walls.support_table(dim, kernel.CUBIC_SPLINE)
    delta = np.linspace(0.0, kernel.SUPPORT, strip.shape[0])
    full = np.interp(delta, np.linspace(0.0, kernel.SUPPORT, len(table)), table)
    assert np.allclose(2.0 * strip[:, -1], full, atol=1e-6)


BOX = [{"type": "box", "lo": [0.4, -0.1], "hi": [0.5, 0.2]}]
NEAR_CORNER = np.array([[0.45, 0.205], [0.403, 0.204], [0.4005, 0.2003], [0.397, 0.203],
                        [0.396, 0.198], [0.395, 0.19], [0.385, 0.212]])   # (0.4, 0.2) is the corner


def test_exact_support_of_a_box_is_the_integral_over_the_solid_also_past_its_corner():
    """walls.corners = exact: the divergence theorem face by face gives -int grad W over the box,
    in the wedge of a convex corner too, where ``faces`` adds nothing and above a face near
    the corner, where it adds the whole plane."""
    def inside(X, Y):
        return (X > 0.4) & (X < 0.5) & (Y > -0.1) & (Y < 0.2)
    sx, sy = geometry(NEAR_CORNER, BOX, corners="exact", support=True)
    fx, fy = geometry(NEAR_CORNER, BOX, corners="faces", support=True)
    phi0 = walls.support_table(2, kernel.CUBIC_SPLINE)[0] / 0.01
    for k, p in enumerate(NEAR_CORNER):
        qx, qy = quadrature_support(p, inside)
        assert abs(sx[k] - qx) < 0.01 * phi0 and abs(sy[k] - qy) < 0.01 * phi0, (p, sx[k], sy[k], qx, qy)
    assert fx[3] == fy[3] == 0.0 and np.hypot(sx[3], sy[3]) > 0.2 * phi0     # the wedge
    assert fy[1] > 1.3 * sy[1]                                                # above the top, near the corner


def test_exact_support_at_a_concave_corner_counts_the_quadrant_behind_once():
    tank = [{"type": "polyline", "points": [[0, 1], [0, 0], [1, 0], [1, 1]]}]
    p = np.array([[0.004, 0.006], [0.012, 0.003]])
    sx, sy = geometry(p, tank, corners="exact", support=True)
    for k in range(len(p)):
        qx, qy = quadrature_support(p[k], lambda X, Y: (X < 0) | (Y < 0))
        assert abs(sx[k] - qx) < 0.5 and abs(sy[k] - qy) < 0.5
    fx, fy = geometry(p, tank, corners="faces", support=True)
    assert fx[0] > sx[0] and fy[0] > sy[0]         # faces: the quadrant behind the corner twice


def test_past_a_convex_corner_no_wall_layer_with_exact_corners():
    """With ``faces`` a particle past the corner takes the radial normal and r_n to the edge (and
    the wall layer would turn the flow round it); with ``exact`` it is over no face: r_n = inf.
    Over a face the two agree, and the signed distance is the same in both."""
    rn_f, nx_f, ny_f, signed_f = geometry(NEAR_CORNER, BOX, corners="faces")
    rn_e, nx_e, ny_e, signed_e = geometry(NEAR_CORNER, BOX, corners="exact")
    wedge = (NEAR_CORNER[:, 0] < 0.4) & (NEAR_CORNER[:, 1] > 0.2)
    assert np.all(np.isinf(rn_e[wedge])) and np.all(np.isfinite(rn_f[wedge]))
    assert np.allclose(np.hypot(nx_f[wedge], ny_f[wedge]), 1.0)
    assert np.allclose(rn_e[~wedge], rn_f[~wedge]) and np.allclose(ny_e[~wedge], ny_f[~wedge])
    assert np.allclose(signed_e, signed_f)


def _stream_over_an_edge(corners, r0=0.0025, speed=1.0):
    """Water 0.02 m deep at 1 m/s on a box's top, 0.05 m before its sharp right edge (x = 0.05, y = 0)."""
    from sph import scene, simulation

    raw = {"name": "edge", "dimension": 2, "domain": {"lo": [-0.02, -0.12], "hi": [0.2, 0.06]},
           "particles": {"spacing": r0},
           "phases": {"water": {"rho0": 1000.0, "mu": 1e-3, "c0": 15.0}},
           "fluid": [{"phase": "water", "lo": [0.0, 0.0], "hi": [0.05, 0.02], "hydrostatic_surface": 0.02,
                      "velocity": {"profile": "uniform", "value": [speed, 0.0]}}],
           "gravity": {"magnitude": 9.81},
           "walls": {"treatment": "wall_layer", "corners": corners,
                     "geometry": [{"type": "box", "lo": [-0.1, -0.2], "hi": [0.05, 0.0]}]},
           "physics": {"density_diffusion": {"delta": 0.1}},
           "time": {"end": 0.04, "output_interval": 0.04}}
    return simulation.Simulation(scene.resolve(raw))


@pytest.mark.full
def test_a_stream_leaves_a_sharp_edge_freely_with_exact_corners():
    """Past the edge the water falls as thrown (g t^2/2 = 7.8 mm in 0.04 s); with ``faces`` the
    wall layer's v_n = 0 about the edge turns the first row round it and down the vertical face."""
    from sph import integrators

    below = {}
    for corners in ("exact", "faces"):
        sim = _stream_over_an_edge(corners)
        while True:
            status, bad, _ = sim.advance(0.04, 100_000)
            if status != integrators.RUNNING:
                break
        assert status == integrators.REACHED, sim.failure_message(status, bad)
        past = sim.x > 0.05
        assert past.sum() > 100
        below[corners] = int(np.count_nonzero(past & (sim.y < -(0.5 * 9.81 * 0.04**2 + sim.r0))))
    assert below["exact"] == 0
    assert below["faces"] > 0


def test_a_particle_a_hair_inside_a_concave_corner_is_put_back_a_deeper_one_is_not():
    """walls.put_back (the WALL_SLACK round-off at a concave corner): a particle 1e-4 h behind
    the tread at the foot of a riser comes out on the fluid side of both faces; one 1e-2 h
    behind stays where it is and is reported (the run stops as before)."""
    import numpy as np
    from sph import walls

    NO_BOXES = np.zeros((0, 6))
    # the foot of a riser: down the riser x = 0 (fluid at x > 0), then along the tread y = 0
    segs = np.array([[0.0, 0.1, 0.0, 0.0], [0.0, 0.0, 0.1, 0.0]])
    h = 0.0052
    slack = walls.WALL_SLACK * h
    x, y = np.array([0.002]), np.array([-1e-4 * h])
    assert walls.put_back(x, y, 0, segs, NO_BOXES, slack)
    assert y[0] > 0.0 and x[0] == 0.002
    x, y = np.array([1e-4 * h * 0.5]), np.array([-1e-4 * h])   # behind the tread, in front of the riser
    assert walls.put_back(x, y, 0, segs, NO_BOXES, slack) and y[0] > 0.0 and x[0] > 0.0
    x, y = np.array([-0.5e-4 * h]), np.array([-1e-4 * h])     # behind the vertex, the diagonal
    assert walls.put_back(x, y, 0, segs, NO_BOXES, slack) and y[0] > 0.0 and x[0] > 0.0
    # the step above: its tread ends over the riser's top, far behind the particle (the case met)
    steps = np.vstack([[[-0.1, 0.1, 0.0, 0.1]], segs])
    x, y = np.array([1.5e-7]), np.array([-4.3e-7])
    assert walls.put_back(x, y, 0, steps, NO_BOXES, slack) and y[0] > 0.0 and x[0] == 1.5e-7
    x, y = np.array([0.002]), np.array([-1e-2 * h])
    assert not walls.put_back(x, y, 0, segs, NO_BOXES, slack)
    assert y[0] == -1e-2 * h
    # a box (the obstacle, lo (0.292, -0.01), hi (0.316, 0.048)): a hair inside its top corner
    # comes out through the nearest face; a particle deeper inside is left
    box = np.array([[0.292, -0.01, 0.0, 0.316, 0.048, 0.0]])
    x, y = np.array([0.316 - 1e-4 * h]), np.array([0.048 - 2e-4 * h])
    assert walls.put_back(x, y, 0, np.zeros((0, 4)), box, slack) and x[0] > 0.316 and y[0] == 0.048 - 2e-4 * h
    x, y = np.array([0.30]), np.array([0.04])
    assert not walls.put_back(x, y, 0, np.zeros((0, 4)), box, slack) and (x[0], y[0]) == (0.30, 0.04)


def test_run_json_counts_the_particles_put_back():
    """A particle a hair (1e-4 h) below a tank's floor is put back on the first step and counted
    in the mass balance run.json carries (and in the snapshot attributes a resume reads)."""
    from sph import scene, simulation

    raw = {"name": "tank", "dimension": 2, "domain": {"lo": [-0.01, -0.01], "hi": [0.11, 0.11]},
           "particles": {"spacing": 0.005},
           "phases": {"water": {"rho0": 1000.0, "mu": 1e-3, "c0": 10.0}},
           "fluid": [{"phase": "water", "lo": [0.0, 0.0], "hi": [0.1, 0.05]}],
           "gravity": {"magnitude": 0.0},
           "walls": {"geometry": [{"type": "polyline",
                                   "points": [[0.0, 0.1], [0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]]}]},
           "time": {"end": 1.0, "output_interval": 1.0}}
    sim = simulation.Simulation(scene.resolve(raw))
    assert sim.mass_balance()["put_back"] == 0
    low = int(np.argmin(sim.y))
    sim.y[low] = -1e-4 * sim.h
    status, _, steps = sim.advance(1.0, 1)
    assert steps == 1 and sim.mass_balance()["put_back"] == 1
    assert sim.attrs("snapshot")["put_back"] == 1
