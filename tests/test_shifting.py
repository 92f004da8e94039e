"""Particle shifting (sph/shifting.py): the shift itself, the gradient it follows, walls and surfaces."""
import numpy as np
import pytest

from sph import integrators, kernel, particles, scene, shifting, simulation, walls
from tests.sph_helpers import group


_ARRAYS = "kind phase x y z u v w gcx gcy gcz divr sx sy sz rn gmx gmy gmz".split()


def _shift(n=4, **kw):
    """shifting.shift on hand-made arrays: 2D, no walls, no buffers unless given."""
    a = dict(kind=None, phase=np.zeros(n, np.int64), x=np.zeros(n), y=np.zeros(n), z=None,
             u=np.ones(n), v=np.zeros(n), w=None, gcx=np.full(n, 10.0), gcy=np.zeros(n), gcz=None,
             divr=np.full(n, 2.0), sx=None, sy=None, sz=None, rn=None, gmx=None, gmy=None, gmz=None,
             psi_n=None, psi_t=None, coefficient=0.01, largest=1.0, threshold=None, moving=np.array([True]),
             h=0.013, dt=1e-3, layer=None)
    a.update(kw)
    P = group(particles.Arrays, **{k: a[k] for k in _ARRAYS})
    C = group(integrators.Constants, shift_largest=a["largest"], shift_moving=a["moving"], h=a["h"],
               shift_threshold=a["threshold"], shift_layer=a["layer"])
    W = group(walls.Walls, psi_n=a["psi_n"], psi_t=a["psi_t"])
    shifting.shift(a["coefficient"], P, P.z, C, W, a["dt"])
    return a


def test_the_shift_is_down_the_gradient_by_A_h_speed_dt_and_capped():
    a = _shift(u=np.array([1.0, 2.0, 0.0, 1.0]), gcy=np.array([0.0, 0.0, 0.0, 5.0]))
    # dr = -A h |v| dt grad C, A h = 0.01
    assert a["x"] == pytest.approx([-1e-4, -2e-4, 0.0, -1e-4])
    assert a["y"] == pytest.approx([0.0, 0.0, 0.0, -5e-5])
    b = _shift(largest=5e-5)
    assert np.hypot(b["x"], b["y"]) == pytest.approx(np.full(4, 5e-5))   # length capped, direction kept


def test_buffers_and_phases_left_out_do_not_move():
    kind = np.array([particles.FLUID, particles.INFLOW, particles.OUTFLOW, particles.FLUID])
    a = _shift(kind=kind, phase=np.array([0, 0, 0, 1]), moving=np.array([True, False]))
    assert a["x"].tolist() == [pytest.approx(-1e-4), 0.0, 0.0, 0.0]


def test_at_a_free_surface_the_shift_fades_with_div_r():
    a = _shift(divr=np.array([1.0, 1.5, 1.75, 2.0]), threshold=1.5)
    assert a["x"] == pytest.approx([0.0, 0.0, -0.5e-4, -1e-4])     # (div r - 1.5)/(2 - 1.5)


def test_in_the_wall_layer_region_only_the_layer_moves_against_the_mirror_images():
    """region wall_layer: particles with r_n < h_b move down the gradient of the fluid and its
    mirror images (the images' in place of the wall support); the rest stay."""
    n = 4
    tables = walls.gradient_deficit_tables(2, kernel.CUBIC_SPLINE)
    a = _shift(rn=np.array([0.002, 0.012, 0.013, 0.05]), gcy=np.full(n, -4.0), gmx=np.full(n, -2.0),
               gmy=np.full(n, 1.0), sx=np.full(n, 7.0), sy=np.full(n, 7.0), psi_n=tables[0], psi_t=tables[1],
               layer=0.013)
    # fluid (10, -4) + images (-2, 1) inside the layer (r_n < 0.013): dr = -A h |v| dt (8, -3);
    # the support S (7, 7) is not used
    assert a["x"] == pytest.approx([-8e-5, -8e-5, 0.0, 0.0])
    assert a["y"] == pytest.approx([3e-5, 3e-5, 0.0, 0.0])


def _box(shift=None, velocity=0.2, lo=(0.0, 0.0), hi=(0.1, 0.05), walls_=(), periodic=(True, True),
         domain_hi=(0.1, 0.05), gravity=0.0, h_over_spacing=1.3):
    raw = {"name": "box", "dimension": 2,
           "domain": {"lo": [0.0, 0.0], "hi": list(domain_hi), "periodic": list(periodic)},
           "particles": {"spacing": 0.005, "h_over_spacing": h_over_spacing},
           "phases": {"water": {"rho0": 1000.0, "mu": 1e-3, "c0": 10.0}},
           "fluid": [{"phase": "water", "lo": list(lo), "hi": list(hi),
                      "velocity": {"profile": "uniform", "value": [velocity, 0.0]}}],
           "gravity": {"magnitude": gravity},
           "walls": {"treatment": "wall_layer", "geometry": list(walls_)},
           "physics": {"shifting": shift},
           "time": {"end": 1.0, "output_interval": 1.0}}
    return simulation.Simulation(scene.resolve(raw))


def _gradient_rms(sim):
    """RMS |grad C| of the last continuity pass (the fluid part: no walls here)."""
    return float(np.sqrt(np.mean(sim.gcx ** 2 + sim.gcy ** 2)))


@pytest.mark.full
def test_shifting_relaxes_a_disordered_lattice_faster_than_the_pressure_alone():
    """A periodic lattice jittered by 0.15 r0, moving at 0.2 m/s: after 100 steps the
    concentration gradient of the shifted run is well below the unshifted one's."""
    rng = np.random.default_rng(3)
    jitter = rng.uniform(-0.15, 0.15, (2, 200)) * 0.005
    result = {}
    # "off": a vanishing coefficient, so that the pass still records grad C to measure
    for label, mode in (("off", {"coefficient": 1e-12}), ("on", {})):
        sim = _box(shift=mode)
        sim.x[:] += jitter[0]
        sim.y[:] += jitter[1]
        sim.advance(1.0, 1)
        start = _gradient_rms(sim)
        status, _, steps = sim.advance(1.0, 100)
        assert steps == 100
        result[label] = (start, _gradient_rms(sim))
    (s_off, e_off), (s_on, e_on) = result["off"], result["on"]
    assert s_on == pytest.approx(s_off, rel=1e-6)
    assert e_on < 0.5 * e_off


@pytest.mark.full
def test_next_to_a_wall_the_lattice_stays_and_a_particle_too_close_is_moved_away():
    """Water over a bed (wall support S included in grad C): the lattice's first row (r0/2) hardly
    moves in the wall's normal direction, a particle put at r0/10 from the bed is pushed off it.
    (The row's residual, 3.6e-4 r0 towards the bed in a step here, is the discrete row sums against
    the continuum integral S: the row settles where they balance, a little below r0/2.)"""
    bed = {"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0]}
    lid = {"type": "plane", "point": [0.0, 0.05], "normal": [0.0, -1.0]}
    sim = _box(shift={}, walls_=(bed, lid), periodic=(True, False), domain_hi=(0.1, 0.05))
    r0 = sim.r0
    low = np.flatnonzero(np.isclose(sim.y, 0.5 * r0))
    close = low[5]
    sim.y[close] = 0.1 * r0
    sim.advance(1.0, 1)          # the first step: its continuity pass sees the moved particle
    y0 = sim.y.copy()
    ids = sim.pid.copy()
    sim.advance(1.0, 1)
    dy = sim.y[np.argsort(sim.pid)] - y0[np.argsort(ids)]
    x0 = sim.x[np.argsort(sim.pid)]
    mover = np.argmin(y0[np.argsort(ids)])
    # the rest of the row, beyond the mover's kernel (its neighbours move up into the room it left)
    row = np.isclose(y0[np.argsort(ids)], 0.5 * r0, atol=0.05 * r0) & (np.abs(x0 - x0[mover]) > 2 * sim.h)
    assert np.abs(dy[row]).max() < 1e-3 * r0
    assert dy[mover] > 3.0 * np.abs(dy[row]).max()


@pytest.mark.full
@pytest.mark.parametrize("h_over_spacing", [1.3, 1.8])
def test_the_mirror_images_balance_the_lattice_row_and_push_a_lowered_particle_back_up(h_over_spacing):
    """The fluid's normal grad C plus its images' (forces.continuity_gradient, gmn) vanishes on the
    lattice's first row, where the continuum support S leaves a residual; a particle lowered to
    0.2 r0 sees a gradient that lifts it (dr = -scale (grad C . n) n, n up)."""
    bed = {"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0]}
    lid = {"type": "plane", "point": [0.0, 0.05], "normal": [0.0, -1.0]}
    sim = _box(shift={"region": "wall_layer", "coefficient": 1e-12}, walls_=(bed, lid), periodic=(True, False),
               h_over_spacing=h_over_spacing)
    r0 = sim.r0
    row = np.flatnonzero(np.isclose(sim.y, 0.5 * r0))
    lowered = sim.pid[row[5]]
    sim.advance(1.0, 1)
    row = np.flatnonzero(np.isclose(sim.y, 0.5 * r0, atol=1e-3 * r0))
    with_images = (sim.gcy + sim.gmy)[row] * r0
    with_support = (sim.gcy - sim.sy)[row] * r0
    assert np.abs(with_images).max() < 1e-6
    assert np.abs(with_support).min() > 5e-3
    sim = _box(shift={"region": "wall_layer", "coefficient": 1e-12}, walls_=(bed, lid), periodic=(True, False),
               h_over_spacing=h_over_spacing)
    sim.y[np.flatnonzero(sim.pid == lowered)] = 0.2 * r0
    sim.advance(1.0, 1)
    j = int(np.flatnonzero(sim.pid == lowered)[0])
    assert (sim.gcy[j] + sim.gmy[j]) * r0 < -1e-3


@pytest.mark.full
def test_the_wall_layer_region_lifts_a_particle_off_the_bed_where_the_layer_alone_leaves_it():
    """In the wall layer v_n = -r_n div_t: nothing lifts a particle that has come too close to the
    bed.  With region wall_layer it is moved up."""
    bed = {"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0]}
    lid = {"type": "plane", "point": [0.0, 0.05], "normal": [0.0, -1.0]}
    moved = {}
    for label, mode in (("off", None), ("layer", {"region": "wall_layer"})):
        sim = _box(shift=mode, walls_=(bed, lid), periodic=(True, False), domain_hi=(0.1, 0.05))
        r0 = sim.r0
        close = np.flatnonzero(np.isclose(sim.y, 0.5 * r0))[5]
        sim.y[close] = 0.1 * r0
        ident = sim.pid[close]
        sim.advance(1.0, 1)
        j = int(np.flatnonzero(sim.pid == ident)[0])
        y0, x0 = sim.y[j], sim.x[j]
        sim.advance(1.0, 5)
        j = int(np.flatnonzero(sim.pid == ident)[0])
        moved[label] = (sim.x[j] - x0, sim.y[j] - y0)
    assert abs(moved["off"][1]) < 1e-3 * r0
    assert moved["layer"][1] > 20.0 * abs(moved["off"][1])


@pytest.mark.full
def test_a_free_surface_threshold_keeps_the_surface_from_being_pushed_out():
    """A layer of water on a bed, free surface on top: without the threshold the surface row is
    shifted outwards (grad C of a cut kernel), with 1.5 (DualSPHysics' 2D value) it is not."""
    bed = {"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0]}
    rise = {}
    for threshold in (None, 1.5):
        sim = _box(shift={"surface_threshold": threshold}, hi=(0.1, 0.03), walls_=(bed,),
                   periodic=(True, False), domain_hi=(0.1, 0.06))
        top = sim.y.max()
        sim.advance(1.0, 1)
        y_before = dict(zip(sim.pid.tolist(), sim.y.tolist()))
        sim.advance(1.0, 1)
        surface = [y - y_before[i] for i, y in zip(sim.pid.tolist(), sim.y.tolist())
                   if y_before[i] > top - 0.5 * sim.r0]
        rise[threshold] = max(surface)
    assert rise[None] > 10.0 * abs(rise[1.5])


def test_the_scene_checks_the_shifting_options():
    sim = _box(shift={})
    assert sim.scene["physics"]["shifting"] == {"coefficient": shifting.COEFFICIENT, "surface_threshold": None,
                                                "phases": None, "region": "all"}
    raw = {k: v for k, v in sim.scene.items()}
    assert scene.resolve(raw) == sim.scene      # a resolved scene (run.json's) resolves to itself
    for bad, words in (({"phases": ["air"]}, "physics.shifting.phases names phase 'air'"),
                       ({"surface_threshold": 2.5}, "must be below it"),
                       ({"region": "bed"}, "region"),
                       ({"region": "wall_layer"}, "needs a wall layer: walls.treatment is 'repulsive'")):
        with pytest.raises(scene.SceneError, match=words):
            scene.resolve({**raw, "physics": {**raw["physics"], "shifting": bad},
                           "walls": {**raw["walls"], "treatment": "repulsive"}})
    assert walls.lookup(0.0, walls.gradient_deficit_tables(2, kernel.CUBIC_SPLINE)[0]) == pytest.approx(0.5, abs=1e-3)
