"""The turbulent channel scenes (issue 12) and the wall-layer options they use:
the free-slip lid, the body force, the wall stress spread over the layer, the
flat-wall correction of the velocity gradient and the implicit wall friction."""
import math

import numpy as np
import pytest

from sph import boundaries, eos, integrators, particles, scene, simulation, turbulence, wall_law, walls
from tests.sph_helpers import group

G = 9.81
H = 0.1
U_STAR = 0.008
NU = 1.0e-6


def _implicit_friction(p, r0, dt, law_floor=0.0):
    """boundaries.implicit_wall_friction on one hand-made 2D particle (h_b = r0, no slip planes)."""
    P = group(particles.Arrays, u=p["u"], v=p["v"], phase=np.zeros(1, np.int64), rn=p["rn"], nxw=p["nxw"],
               nyw=p["nyw"], ax=p["ax"], ay=p["ay"], x=p["x"], y=p["y"])
    C = group(integrators.Constants, treatment=boundaries.WALL_LAYER, phase_nu=np.array([NU]), hb=r0, r0=r0,
               law_floor=law_floor)
    W = group(walls.Walls)
    boundaries.implicit_wall_friction(P, None, C, W, P.rn, True, dt)


def rates(sim, dt=0.0, velocity=True):
    """Both halves of the right-hand side at the current state (particles sorted by cell); pass A
    alone (the continuity pass and what it stores: L_a, grad v, nu_t) without ``velocity``, so a
    test of pass A's fields compiles the one pass it reads."""
    P, C, W = sim.state.arrays(), sim.constants, sim.walls
    NL = sim._neighbour_list()
    L, bad = integrators.rates_density(P, C, integrators.terms(P, C), W, sim.grid.group(), NL)
    assert bad < 0
    if velocity:
        integrators.rates_velocity(P, C, W, NL, L, dt)
    return sim


def channel_2d(r0=0.01, u=0.1, h_over=1.3, walls_options=None, lid=True, velocity=None, extra=None):
    """A 2D periodic channel of depth H between a bed and (optionally) a free-slip lid, no gravity."""
    geometry = [{"type": "plane", "point": [0.0, 0.0], "normal": [0.0, 1.0]}]
    if lid:
        geometry.append({"type": "plane", "point": [0.0, H], "normal": [0.0, -1.0], "treatment": "free_slip"})
    raw = {
        "name": "channel", "dimension": 2,
        "domain": {"lo": [0.0, 0.0], "hi": [0.2, H], "periodic": [True, False]},
        "particles": {"spacing": r0, "h_over_spacing": h_over},
        "phases": {"water": {"rho0": 1000.0, "mu": 1e-3, "c0": 2.0}},
        "fluid": [{"phase": "water", "lo": [0.0, 0.0], "hi": [0.2, H],
                   "velocity": velocity or {"profile": "uniform", "value": [u, 0.0]}}],
        "gravity": {"magnitude": 0.0},
        "walls": {"treatment": "wall_layer", "geometry": geometry, **(walls_options or {})},
        "time": {"end": 0.01, "output_interval": 0.01},
    }
    raw.update(extra or {})
    return simulation.Simulation(scene.resolve(raw))


# ------------------------------------------------------------------ the scenes
def test_both_variants_load_by_name_with_the_imposed_friction_velocity():
    """u*^2 = F H for the lid's body force and g H sin(theta) for the slope, u* = 0.008 m/s,
    Re_tau = 800; the lid is the free-slip plane at y = H."""
    lid = scene.load("turbulent_channel")
    free = scene.load("turbulent_channel_free_surface")
    g_lid = simulation.gravity_vector(lid)
    g_free = simulation.gravity_vector(free)
    assert g_lid[1] == 0.0 and math.sqrt(g_lid[0] * H) == pytest.approx(U_STAR, rel=1e-12)
    assert math.sqrt(g_free[0] * H) == pytest.approx(U_STAR, rel=1e-9)
    for s in (lid, free):
        nu = s["phases"]["water"]["mu"] / s["phases"]["water"]["rho0"]
        assert U_STAR * H / nu == pytest.approx(800.0)
        assert s["domain"]["periodic"] == [True, False, True]
    lids = [w for w in lid["walls"]["geometry"] if w.get("treatment") == "free_slip"]
    assert len(lids) == 1 and lids[0]["point"][1] == H and lids[0]["normal"] == [0.0, -1.0, 0.0]


# the shipped channel's placement compiles the 3D wall geometry: one worker for the tests that build it
SHIPPED = pytest.mark.xdist_group("turbulent_channel_shipped")


@SHIPPED
def test_sound_speeds_follow_the_flow_with_a_lid_and_gravity_with_a_free_surface():
    """Lid: c0 >= 10 x the largest initial speed (the log law at the lid, 0.172 m/s);
    free surface: c0 >= 10 sqrt(g H) to within 1 % (issue 12: 2 m/s compressed the bed 15 %)."""
    lid = simulation.Simulation(scene.load("turbulent_channel"))
    speed = np.sqrt(lid.u**2 + lid.v**2 + lid.w**2).max()
    assert lid.phase_c0[0] >= 10.0 * 0.172 and lid.phase_c0[0] >= 9.0 * speed
    free = scene.load("turbulent_channel_free_surface")
    assert free["phases"]["water"]["c0"] >= 0.99 * 10.0 * math.sqrt(G * H)


@SHIPPED
def test_the_lid_start_is_the_log_law_at_rest_density():
    """The first row (y = r0/2) starts at the log law's u*(ln(y+)/kappa + B) on average, the
    density is rho_0 everywhere (no gravity across the flow, no hydrostatic column)."""
    sim = simulation.Simulation(scene.load("turbulent_channel"))
    r0 = sim.r0
    first = sim.y < r0
    expected = U_STAR * (math.log(0.5 * r0 * U_STAR / NU) / wall_law.KAPPA + wall_law.B_LOG)
    assert sim.u[first].mean() == pytest.approx(expected, rel=0.02)
    assert np.all(sim.rho == 1000.0)


# ------------------------------------------------------------------ the free-slip lid
@pytest.mark.full
def test_a_free_slip_lid_has_no_wall_shear_and_the_bed_has_the_wall_law():
    """Uniform flow on the lattice at rest density: no pair force, so the accelerations are the
    wall terms alone: the bed row loses u*^2/r0 (17), the lid row nothing."""
    sim = rates(channel_2d())
    bed = sim.y < sim.r0
    top = sim.y > H - sim.r0
    us = wall_law.u_star(0.1, 0.5 * sim.r0, NU)
    assert sim.ax[bed] == pytest.approx(-us * us / sim.r0, rel=1e-9)
    assert np.abs(sim.ax[top]).max() < 1e-12
    # without the lid flag both walls have the wall law
    raw = channel_2d(lid=False)
    assert raw.walls.slip is None


# ------------------------------------------------------------------ (a) the stress over the layer
@pytest.mark.full
@pytest.mark.parametrize("h_over", [1.3, 2.0])
def test_the_layer_stress_sums_to_tau_w_per_bed_area_on_the_lattice(h_over):
    """h = 1.3 r0: one row in the layer, both forms give tau_w; h = 2 r0: two rows (r0/2, 3r0/2),
    the printed form applies tau_w to each (2 tau_w in all), the layer form tau_w."""
    r0, u = 0.01, 0.1
    totals = {}
    for stress in ("row", "layer"):
        sim = rates(channel_2d(r0=r0, u=u, h_over=h_over, walls_options={"wall_stress": stress}, lid=False))
        layer = (sim.y < sim.h)
        stars = np.array([wall_law.u_star(u, float(y), NU) for y in sim.y[layer]])
        # the force per unit bed length against the layer's own wall law, rows weighted alike
        force = -(sim.mass[layer] * sim.ax[layer]).sum() / 0.2
        tau = 1000.0 * (stars**2).mean()
        totals[stress] = force / tau
    rows = 1 if h_over == 1.3 else 2
    assert totals["row"] == pytest.approx(rows, rel=1e-6)
    assert totals["layer"] == pytest.approx(1.0, rel=1e-6)


# the 2D bed without a lid, layer stress form: no other fast test compiles its rates, so the two
# tests that take them run interpreted
@pytest.mark.interpreted
def test_the_layer_depths_partition_the_bed_when_the_particles_disorder():
    """Jittered particles (+-0.2 r0 along, +-0.4 r0 across the bed: a quarter of the second row enters the layer): sum over the layer of V_a / L_a,
    the bed length the layer form's stress acts on, is the bed's length within 3 %; the printed
    form's sum of V_a / r0 (the layer's particle volume over r0) is 1.25 x the bed."""
    sim = channel_2d(walls_options={"wall_stress": "layer"}, lid=False)
    rng = np.random.default_rng(3)
    r0 = sim.r0
    sim.x[:] = (sim.x + rng.uniform(-0.2, 0.2, sim.n) * r0) % 0.2
    sim.y[:] = np.clip(sim.y + rng.uniform(-0.4, 0.4, sim.n) * r0, 0.05 * r0, H - 0.05 * r0)
    rates(sim, velocity=False)
    layer = sim.y < sim.h
    volume = sim.mass[layer] / sim.rho[layer]
    assert (volume / sim.layer_depth[layer]).sum() / 0.2 == pytest.approx(1.0, abs=0.03)
    assert (volume / r0).sum() / 0.2 > 1.15, (volume / r0).sum() / 0.2


# ------------------------------------------------------------------ (b) the velocity gradient at a wall
@pytest.mark.full
def test_the_renormalised_gradient_sees_the_whole_shear_at_the_wall():
    """Simple shear u = gamma y with LES, nu_t = C_S h^2 |S(gamma)|: on the first row the truncated
    sum (16) gives about half of it, the renormalised gradient all of it (exact for a linear
    field); in the interior both are (16) on the lattice, within 2 % of it."""
    velocity = {"profile": "uniform", "value": [0.0, 0.0]}
    gamma = 2.0
    ratio = {}
    for corrected in (False, True):
        sim = channel_2d(velocity=velocity, walls_options={"gradient_correction": corrected}, lid=False,
                         extra={"physics": {"les": {"model": "smagorinsky", "C_S": 0.01}}})
        sim.u[:] = gamma * sim.y
        rates(sim)
        exact = turbulence.smagorinsky_nu_t(0.01, sim.h, turbulence.strain_rate_norm_2d(0.0, gamma, 0.0, 0.0))
        first = sim.y < sim.r0
        interior = np.abs(sim.y - 0.055) < 0.1 * sim.r0
        ratio[corrected] = sim.nu_t[first] / exact
        assert sim.nu_t[interior] / exact == pytest.approx(1.0, abs=0.02)
    assert ratio[False].max() < 0.6
    assert ratio[True] == pytest.approx(1.0, rel=1e-9)


@pytest.mark.full
def test_without_the_divergence_correction_div_t_is_the_printed_sums_and_nu_t_stays_corrected():
    """walls.divergence_correction: false on jittered particles in a shear u = gamma y plus a
    compressive u = -k x part: the layer's div_t equals that of gradient_correction off (the printed
    sum), nu_t that of gradient_correction on; and the two div_t differ on this arrangement (so the
    option changes something)."""
    velocity = {"profile": "uniform", "value": [0.0, 0.0]}
    les = {"physics": {"les": {"model": "smagorinsky", "C_S": 0.01}}}
    out = {}
    for name, options in (("printed", {"gradient_correction": False}),
                          ("corrected", {"gradient_correction": True}),
                          ("raw_div_t", {"gradient_correction": True, "divergence_correction": False})):
        sim = channel_2d(velocity=velocity, walls_options={"wall_stress": "layer", **options}, lid=False,
                         extra=les)
        rng = np.random.default_rng(3)
        sim.x[:] = (sim.x + rng.uniform(-0.2, 0.2, sim.n) * sim.r0) % 0.2
        sim.y[:] = np.abs(sim.y + rng.uniform(-0.2, 0.2, sim.n) * sim.r0)
        sim.u[:] = 2.0 * sim.y - 0.5 * np.sin(2 * np.pi * sim.x / 0.2) * 0.2 / (2 * np.pi)
        rates(sim)
        order = np.argsort(sim.id)
        out[name] = (sim.div_t[order].copy(), sim.nu_t[order].copy(), (sim.rn < sim.h)[order])
    layer = out["printed"][2]
    assert layer.sum() > 10 and np.array_equal(layer, out["raw_div_t"][2])
    assert out["raw_div_t"][0][layer] == pytest.approx(out["printed"][0][layer], rel=1e-12, abs=1e-12)
    assert out["raw_div_t"][1] == pytest.approx(out["corrected"][1], rel=1e-12, abs=1e-15)
    assert np.abs(out["corrected"][0][layer] - out["printed"][0][layer]).max() > 0.01


# ------------------------------------------------------------------ (c) the wall friction's stability
def _one_particle(u, rn, r0, a_other):
    """A particle at distance rn above a bed (normal +y) with velocity (u, 0) and acceleration a_other."""
    arr = lambda *v: np.array(v, float)
    return dict(u=arr(u), v=arr(0.0), rn=arr(rn), nxw=arr(0.0), nyw=arr(1.0), ax=arr(a_other), ay=arr(0.0),
                x=arr(0.0), y=arr(rn), r0=r0)


@pytest.mark.parametrize("g_dt", [0.01, 10.0])
def test_implicit_wall_friction_damps_without_overshoot_for_any_step(g_dt):
    """Sublayer shear rate g = nu/(r_n r0): the implicit friction alone takes v_t to v_t/(1 + g dt),
    positive for any dt (explicit: 1 - g dt, -9 at g dt = 10); at g dt = 0.01 the two agree to
    O((g dt)^2)."""
    r0, rn, u = 0.01, 1e-4, 1e-3
    g = NU / (rn * r0)
    assert u * rn / NU < wall_law.Y_SUB**2               # in the sublayer
    dt = g_dt / g
    p = _one_particle(u, rn, r0, 0.0)
    _implicit_friction(p, r0, dt)
    new = u + dt * p["ax"][0]
    assert new == pytest.approx(u / (1.0 + g_dt), rel=1e-12)
    assert new > 0.0
    if g_dt < 1:
        assert new == pytest.approx(u * (1.0 - g_dt), abs=2 * u * g_dt**2)


def test_implicit_wall_friction_keeps_the_explicit_steady_state():
    """Driven by a_t = g v_t (the balance of explicit (17)), the implicit form adds exactly -a_t."""
    r0, rn, u = 0.01, 1e-4, 1e-3
    g = NU / (rn * r0)
    p = _one_particle(u, rn, r0, g * u)
    _implicit_friction(p, r0, 5.0 / g)
    assert abs(p["ax"][0]) < 1e-12 * g * u


def test_the_first_row_height_solves_the_wall_law_no_closer_than_half_a_spacing():
    """walls.wall_law_height: first_row: a particle at 0.1 r0 with the first row's velocity feels the
    wall shear of one at r0/2 (law_floor r0/2), where solved at its own r_n the law gives more."""
    r0, u = 0.0125, 0.115
    dt = 1e-4
    shear = {}
    for label, rn, floor in (("own", 0.1 * r0, 0.0), ("floored", 0.1 * r0, 0.5 * r0), ("row", 0.5 * r0, 0.0)):
        p = _one_particle(u, rn, r0, 0.0)
        _implicit_friction(p, r0, dt, floor)
        shear[label] = -p["ax"][0]
    assert shear["floored"] == pytest.approx(shear["row"], rel=1e-12)
    # u* at r0/2 for 0.115 m/s is about the imposed 0.008 m/s; at 0.1 r0 (y+ ~ 10) far more
    assert shear["own"] > 1.5 * shear["row"]
    assert scene.load("turbulent_channel")["walls"]["wall_law_height"] == "particle"
    with pytest.raises(scene.SceneError, match="wall_law_height"):
        scene.load("turbulent_channel", ["walls.wall_law_height=bed"])


def test_wall_options_are_checked_by_the_scene():
    base = scene.load("turbulent_channel")
    raw = {k: v for k, v in base.items()}
    raw = dict(raw, body_force=[1.0, 0.0])
    with pytest.raises(scene.SceneError, match="body_force"):
        scene.resolve(raw)
    with pytest.raises(scene.SceneError, match="friction"):
        scene.load("turbulent_channel", ["walls.friction=sometimes"])


# ------------------------------------------------------------------ the difference form of the pressure term
def _pressure_channel(form, jitter, p0=1000.0, k=1000.0):
    """The 2D channel at rest with p = p0 + k (H - y) (rho from (11)), particles jittered by +-jitter r0;
    c0 = 50 m/s, so that rho stays within 0.05 % of rho_0 and the particle volumes m/rho match the lattice."""
    sim = channel_2d(u=0.0, extra={"physics": {"pressure_gradient": form},
                                   "phases": {"water": {"rho0": 1000.0, "mu": 1e-3, "c0": 50.0}}})
    rng = np.random.default_rng(5)
    r0 = sim.r0
    sim.x[:] = (sim.x + rng.uniform(-jitter, jitter, sim.n) * r0) % 0.2
    sim.y[:] = sim.y + rng.uniform(-jitter, jitter, sim.n) * r0
    pressure = p0 + k * (H - sim.y)
    sim.rho[:] = [eos.tait_density(p, 1000.0, sim.phase_B[0], 7.0) for p in pressure]
    assert np.abs(sim.rho / 1000.0 - 1.0).max() < 5e-4
    rates(sim)
    interior = (sim.y > 3 * sim.h) & (sim.y < H - 3 * sim.h)
    return sim, interior


@pytest.mark.full
def test_the_difference_form_gives_the_pressure_gradient_without_the_absolute_pressure():
    """p = 1000 Pa + 1000 Pa/m (H - y), particles jittered by +-0.1 r0: in the interior the
    difference form's a_y is -grad p / rho = +1 m/s^2 within 10 % RMS; the symmetric form (8) adds
    the absolute pressure's p/rho^2 sum_b m_b grad W (measured: 12 m/s^2 RMS against 0.04). On the
    lattice both give the gradient within 2 % (1.009, 1.010 of it)."""
    errors = {}
    for form in ("symmetric", "difference"):
        sim, interior = _pressure_channel(form, 0.0)
        expected = 1000.0 / sim.rho[interior]
        assert sim.ay[interior] == pytest.approx(expected, rel=0.02)
        sim, interior = _pressure_channel(form, 0.1)
        expected = 1000.0 / sim.rho[interior]
        errors[form] = np.sqrt(np.mean((sim.ay[interior] - expected) ** 2 + sim.ax[interior] ** 2))
    assert errors["difference"] < 0.1
    assert errors["symmetric"] > 100 * errors["difference"]


@pytest.mark.interpreted
def test_without_the_tangential_correction_the_wall_rows_feel_the_pressure_pairs_alone():
    """Jittered particles at rest under p = 1000 Pa + 1000 Pa/m (H - y): along the bed (x) a wall-row
    particle's acceleration is its pair sum apx once walls.tangential_pressure_correction is off;
    with it on, it is apx / (1 - psi_t) there (larger by up to 2x at the wall).  At rest the wall
    shear is nil, so the layer's stress form and the open top change nothing here; they make the
    channel the layer-depth test's (above)."""
    for correct in (True, False):
        sim = channel_2d(u=0.0, walls_options={"tangential_pressure_correction": correct, "wall_stress": "layer"},
                         lid=False, extra={"phases": {"water": {"rho0": 1000.0, "mu": 1e-3, "c0": 50.0}}})
        rng = np.random.default_rng(5)
        sim.x[:] = (sim.x + rng.uniform(-0.1, 0.1, sim.n) * sim.r0) % 0.2
        sim.y[:] = sim.y + rng.uniform(-0.1, 0.1, sim.n) * sim.r0
        pressure = 1000.0 + 1000.0 * (H - sim.y)
        sim.rho[:] = [eos.tait_density(p, 1000.0, sim.phase_B[0], 7.0) for p in pressure]
        rates(sim)
        near = sim.rn < sim.h
        if correct:
            assert np.all(np.abs(sim.ax[near]) > np.abs(sim.apx[near]))
        else:
            assert sim.ax[near] == pytest.approx(sim.apx[near], rel=1e-12, abs=1e-12)


def test_the_window_statistics_split_a_history_into_halves_and_score_them():
    """validation.benchmarks.turbulent_channel.window_halves: a synthetic history whose rows sit on the log law
    with Nezu & Nakagawa's RMS in the first half and 10 % above the log law with half the RMS in the
    second scores 0 / 0.1 on the log law and 0 / 0.5 on the RMS, the whole window in between."""
    from validation import metrics
    from validation.benchmarks import turbulent_channel as TC

    y = (np.arange(20) + 0.5) * 0.005
    nn = metrics.nezu_nakagawa_rms(y / H)
    history = []
    for k, t in enumerate(np.arange(0.0, 10.01, 0.5)):
        late = t > 5.0
        history.append({"time": float(t), "row_y": y.tolist(),
                        "rows": (TC.log_law(y) * (1.1 if late else 1.0)).tolist(),
                        "row_rms": (np.stack([nn["u"], nn["v"], nn["w"]], axis=1) * (0.5 if late else 1.0)).tolist(),
                        "bulk": 0.15, "u_star_wall": 0.008})
    w = TC.window_halves(history, 0.0, 10.0, H)
    assert w["first_half"]["snapshots"] == 11 and w["second_half"]["snapshots"] == 10
    assert w["first_half"]["log_law_rel_l2"] == pytest.approx(0.0, abs=1e-12)
    assert w["second_half"]["log_law_rel_l2"] == pytest.approx(0.1, rel=1e-9)
    assert w["first_half"]["rms_rel_l2"]["v"] == pytest.approx(0.0, abs=1e-12)
    assert w["second_half"]["rms_rel_l2"]["w"] == pytest.approx(0.5, rel=1e-9)
    assert 0.0 < w["whole"]["log_law_rel_l2"] < 0.1
    with pytest.raises(ValueError, match="no snapshot"):
        TC.window_statistics(history, 20.0, 30.0, H)


def test_the_rows_reynolds_stress_and_its_correlation():
    """snapshot_profile's -<u'v'> per row (about the row's own means) and window_statistics' score of it
    against 1 - y/H and its correlation coefficient: v' = -u' in every row gives -u'v' = u'^2 and a
    correlation of 1; v' independent of u' gives a correlation near 0 (500 particles a row)."""
    import xarray as xr

    from validation.benchmarks import turbulent_channel as TC

    r0 = 0.01
    rng = np.random.default_rng(4)
    y = np.repeat((np.arange(10) + 0.5) * r0, 500)
    for coupled in (True, False):
        xi = rng.standard_normal(y.size)
        u = TC.log_law(y) + U_STAR * xi
        v = -U_STAR * xi if coupled else U_STAR * rng.standard_normal(y.size)
        ds = xr.Dataset({c: ("particle", a) for c, a in (("y", y), ("u", u), ("v", v), ("rho", np.full(y.size, 1e3)))},
                        attrs={"time": 0.0, "step": 0})
        prof = TC.snapshot_profile(ds, r0, 1.3 * r0, H)
        rows = [xi[y == yk] for yk in np.unique(y)]
        w = TC.window_statistics([prof], 0.0, 0.0, H)
        if coupled:
            assert prof["row_uv"] == pytest.approx([np.var(x) for x in rows], rel=1e-9)
            assert w["uv_correlation"] == pytest.approx([1.0] * 10, rel=1e-9)
            expected = _uv_score(np.array(w["uv"]), np.array(w["row_y"]))
            assert w["uv_rel_l2"] == pytest.approx(expected, rel=1e-9)
        else:
            assert np.abs(w["uv_correlation"]).max() < 0.2


def _slab(rng, u_of_x, v_of_x, r0=0.01, length=0.4, width=0.1, jitter=0.3):
    """One snapshot of a jittered lattice slab r0 thick at y = H/2 (u, v given as functions of x
    and the sample index), as snapshot_spectrum reads it."""
    import xarray as xr

    gx, gz = np.meshgrid((np.arange(int(length / r0)) + 0.5) * r0, (np.arange(int(width / r0)) + 0.5) * r0)
    x = (gx.ravel() + jitter * r0 * rng.uniform(-1, 1, gx.size)) % length
    z = np.clip(gz.ravel() + jitter * r0 * rng.uniform(-1, 1, gz.size), 0.0, width - 1e-9)
    y = 0.5 * H + 0.3 * r0 * rng.uniform(-1, 1, x.size)
    data = {"x": x, "y": y, "z": z, "u": 0.15 + u_of_x(x), "v": v_of_x(x)}
    return xr.Dataset({c: ("particle", a) for c, a in data.items()}, attrs={"time": 0.0, "step": 0})


def test_the_spectrum_along_x_puts_a_wave_in_its_mode_and_noise_everywhere():
    """snapshot_spectrum on a jittered slab: a wave of length L/2 with v' = -u' puts its variance
    and its -u'v' into the mode n = 2 (to within the jitter's leakage) and so into the waves >= H;
    uncorrelated samples spread it evenly, and their share of the waves >= H is large_scale_share's
    noise expectation, (1 + 2 L/H) / N."""
    from validation.benchmarks import turbulent_channel as TC

    rng = np.random.default_rng(7)
    L = 0.4
    wave = lambda x: 0.01 * np.sin(2 * np.pi * 2 * x / L + 0.3)
    sp = TC.snapshot_spectrum(_slab(rng, wave, lambda x: -wave(x)), 0.01, L, 0.5 * H)
    assert len(sp["power"]) == 21 and sp["samples_per_strip"] == 40
    assert sp["power"][2] == pytest.approx(sp["variance"], rel=0.02)
    assert sp["cospectrum"][2] == pytest.approx(sp["uv"], rel=0.02)
    assert sp["uv"] == pytest.approx(sp["variance"], rel=1e-12)
    ls = TC.large_scale_share(sp, L, H)
    assert ls["share"] == pytest.approx(1.0, abs=0.02) and ls["uv_share"] == pytest.approx(1.0, abs=0.02)

    noisy = [TC.snapshot_spectrum(_slab(rng, lambda x: 0.01 * rng.standard_normal(x.size),
                                        lambda x: 0.01 * rng.standard_normal(x.size)), 0.01, L, 0.5 * H)
             for _ in range(200)]
    mean = {"power": np.mean([s["power"] for s in noisy], axis=0), "variance": np.mean([s["variance"] for s in noisy]),
            "cospectrum": np.mean([s["cospectrum"] for s in noisy], axis=0), "uv": 1.0, "samples_per_strip": 40.0}
    flat = mean["power"][1:] / mean["variance"]
    assert flat == pytest.approx(np.full(20, 2.0 / 40), rel=0.1)
    ls = TC.large_scale_share(mean, L, H)
    assert ls["noise"] == pytest.approx(9 / 40)
    assert ls["share"] == pytest.approx(ls["noise"], rel=0.05)


def test_the_twins_spectrum_reads_its_grid_as_samples():
    """foam_window_spectrum on a sampled grid (time, x, y, z) whose row nearest H/2 carries a wave
    of length L/4 along x with v' = -u' at every z: its variance and -u'v' in the mode n = 4 alone,
    every written time in the window read (the row at H/4 carries noise, which must not be read)."""
    import xarray as xr

    from validation.benchmarks import turbulent_channel as TC

    rng = np.random.default_rng(3)
    L, times = 0.4, np.array([1.0, 2.0, 3.0, 4.0])
    x, y, z = (np.arange(40) + 0.5) * 0.01, np.array([0.025, 0.055]), (np.arange(10) + 0.5) * 0.01
    u = rng.standard_normal((4, 40, 2, 10))
    u[:, :, 1, :] = np.sin(2 * np.pi * 4 * x / L)[None, :, None] * (1.0 + times)[:, None, None]
    fields = xr.Dataset({"u": (("time", "x", "y", "z"), 0.15 + u), "v": (("time", "x", "y", "z"), -u)},
                        coords={"time": times, "x": x, "y": y, "z": z})
    sp = TC.foam_window_spectrum(fields, 2.0, 4.0, L, H)
    assert sp["snapshots"] == 3 and sp["samples_per_strip"] == 40
    assert sp["variance"] == pytest.approx(np.mean(0.5 * (1.0 + times[1:]) ** 2), rel=1e-9)
    assert sp["power"][4] == pytest.approx(sp["variance"], rel=1e-9)
    assert sp["cospectrum"][4] == pytest.approx(sp["uv"], rel=1e-9)
    assert sp["large_scale"]["share"] == pytest.approx(1.0, rel=1e-9)


def _mid_depth_case(case, times, wave):
    """A twin's case folder: system/caseParameters (H, nx 40, ny 10, nz 10, spectrumInterval 0.5)
    and postProcessing/midDepth/<time>/U_row.raw, one row per cell of the mid-depth row, with
    u = 0.15 + wave(t, x) and v = -wave(t, x), as system/midDepth writes them."""
    (case / "system").mkdir(parents=True)
    (case / "system" / "caseParameters").write_text("H 0.1;\nnx 40;\nny 10;\nnz 10;\nspectrumInterval 0.5;\n")
    gx, gz = np.meshgrid((np.arange(40) + 0.5) * 0.01, (np.arange(10) + 0.5) * 0.01, indexing="ij")
    x, z = gx.ravel(), gz.ravel()
    for t in times:
        folder = case / "postProcessing" / "midDepth" / f"{t:.8g}"
        folder.mkdir(parents=True)
        rows = np.column_stack([x, np.full(x.size, 0.0500001), z, 0.15 + wave(t, x), -wave(t, x), np.zeros(x.size)])
        np.savetxt(folder / "U_row.raw", rows, header=f"U  FACE_DATA {x.size}\nx  y  z  U_x  U_y  U_z")
    return case


def test_the_twins_mid_depth_samples_give_its_spectrum_and_join_the_page(tmp_path, monkeypatch):
    """foam_mid_depth_spectrum on the samples a twin wrote while it ran, at the steps nearest each
    0.5 s (a wave of length L/2 along x with v' = -u'): the samples counted at their multiples of
    0.5 s, the variance and -u'v' in the mode n = 2 alone; the page draws the twin whose window is
    an SPH run's in the spectrum figure and lists it in the spectrum table."""
    from validation.benchmarks import turbulent_channel as TC

    L = 0.4
    wave = lambda t, x: (1.0 + t) * 0.01 * np.sin(2 * np.pi * 2 * x / L)      # noqa: E731
    case = _mid_depth_case(tmp_path / "twin", [0.4996, 1.0003, 1.4991, 2.0004, 2.5002], wave)
    sp = TC.foam_mid_depth_spectrum(case, 1.0, 2.0)
    assert sp["times"] == pytest.approx([1.0, 1.5, 2.0], abs=1e-12)
    assert sp["samples_per_strip"] == 40 and sp["snapshots"] == 3
    assert sp["variance"] == pytest.approx(np.mean([0.5 * (1e-2 * (1 + t)) ** 2 for t in (1.0003, 1.4991, 2.0004)]),
                                           rel=1e-6)
    assert sp["power"][2] == pytest.approx(sp["variance"], rel=1e-6)
    assert sp["cospectrum"][2] == pytest.approx(sp["uv"], rel=1e-6)
    with pytest.raises(ValueError, match="no mid-depth sample"):
        TC.foam_mid_depth_spectrum(case, 3.0, 4.0)
    drawn = []
    monkeypatch.setattr(TC, "fig_spectrum", lambda spectra, path, twins=(): drawn.append(
        ([r.get("label") for r, _ in spectra], [r["label"] for r, _ in twins])))
    run = _run_folder(tmp_path / "sph")
    twin = {"label": "the twin", "log": case / "log.pimpleFoam", "start": 1.0, "end": 2.0}
    _, text = TC.page([run], 1.0, 2.0, tmp_path, labels=["sph"], foam=[twin, {**twin, "label": "other", "end": 2.5}])
    assert drawn == [(["sph"], ["the twin"])]
    table = text[text.index("Eddies or particle noise"):]
    assert "<td>the twin</td>" in table and "<td>other</td>" not in table


def test_the_carriers_as_viscosities_divide_each_stress_by_the_mean_shear():
    """carrier_viscosities: on rows with u = 0.1 + 2 y (dU/dy = 2 /s) each carrier's stress over
    rho dU/dy, their sum, and u* H / sum with H read back from the equilibrium rho u*^2 (1 - y/H)."""
    from validation.benchmarks import turbulent_channel as TC

    y = (np.arange(10) + 0.5) * 0.01
    window = {"row_y": y.tolist(), "u_plus": ((0.1 + 2.0 * y) / U_STAR).tolist()}
    planes = np.array([0.02, 0.05])
    budget = {"y": planes.tolist(), "equilibrium": (1000.0 * U_STAR ** 2 * (1 - planes / H)).tolist(),
              "pressure_pairs": [0.02, 0.01], "viscous_pairs": [0.002, 0.004], "reynolds": [0.01, 0.03]}
    nu = TC.carrier_viscosities(budget, window)
    assert nu["dudy"] == pytest.approx([2.0, 2.0], rel=1e-9)
    assert nu["pressure_pairs"] == pytest.approx([1e-5, 5e-6], rel=1e-9)
    assert nu["viscous_pairs"] == pytest.approx([1e-6, 2e-6], rel=1e-9)
    assert nu["reynolds"] == pytest.approx([5e-6, 1.5e-5], rel=1e-9)
    assert nu["total"] == pytest.approx([1.6e-5, 2.2e-5], rel=1e-9)
    assert nu["re_tau"] == pytest.approx([U_STAR * H / 1.6e-5, U_STAR * H / 2.2e-5], rel=1e-9)


def _uv_score(uv, y):
    from validation import metrics

    outer = (y / H > 0.1) & (y / H < 0.6)
    return metrics.relative_l2(uv[outer], 1.0 - y[outer] / H)


def _running_averages(y, times, t0, signal):
    """OpenFOAM-style running averages from t0 (u_mean, u_rms, ... at each time) of a pointwise
    signal(t, y) -> (u, v, w) sampled finely, on a 2 x len(y) x 2 grid."""
    import xarray as xr

    fine = np.linspace(t0, times[-1], 4001)[:-1] + 0.5 * (times[-1] - t0) / 4000
    data = {f"{c}_{s}": np.zeros((len(times), 2, len(y), 2)) for c in "uvw" for s in ("mean", "rms")}
    for k, t in enumerate(times):
        sel = fine[fine < t]
        if sel.size == 0:
            continue
        vals = np.array([signal(s, y) for s in sel])                  # samples x 3 x y
        for j, c in enumerate("uvw"):
            m, sd = vals[:, j].mean(axis=0), vals[:, j].std(axis=0)
            data[f"{c}_mean"][k] = m[None, :, None]
            data[f"{c}_rms"][k] = sd[None, :, None]
    return xr.Dataset({k: (("time", "x", "y", "z"), v) for k, v in data.items()},
                      coords={"time": times, "x": [0.1, 0.3], "y": y, "z": [0.025, 0.075]})


def test_the_twins_window_splits_its_running_averages_into_halves(tmp_path, monkeypatch):
    """validation.benchmarks.turbulent_channel.foam_window_halves: running averages of a flow on the log law
    whose u fluctuates with Nezu & Nakagawa's RMS in the first half and is 10 % faster and steady in
    the second recover each half (log law 0 / 0.1, u RMS 0 / 1) from the whole and the first."""
    from validation import metrics
    from validation.benchmarks import turbulent_channel as TC

    y = (np.arange(20) + 0.5) * 0.005
    nn = metrics.nezu_nakagawa_rms(y / H)

    def signal(t, y):
        if t < 20.0:   # a square wave of amplitude nn_u u*: its RMS is nn_u u*
            return np.stack([TC.log_law(y) + np.sign(np.sin(40.0 * math.pi * t / 20.0 + 0.1)) * nn["u"] * U_STAR,
                             np.zeros_like(y), np.zeros_like(y)])
        return np.stack([1.1 * TC.log_law(y), np.zeros_like(y), np.zeros_like(y)])

    fields = _running_averages(y, np.arange(0.0, 40.01, 5.0), 0.0, signal)
    w = TC.foam_window_halves(fields, 0.0, 40.0, H)
    assert w["first_half"]["t1"] == 20.0 and w["second_half"]["t0"] == 20.0
    assert w["first_half"]["log_law_rel_l2"] == pytest.approx(0.0, abs=1e-9)
    assert w["second_half"]["log_law_rel_l2"] == pytest.approx(0.1, rel=1e-6)
    assert w["first_half"]["rms_rel_l2"]["u"] == pytest.approx(0.0, abs=1e-6)
    assert w["second_half"]["rms_rel_l2"]["u"] == pytest.approx(1.0, abs=1e-5)     # steady: no RMS
    assert 0.0 < w["whole"]["log_law_rel_l2"] < 0.1
    with pytest.raises(ValueError, match="no written time inside"):
        TC.foam_window_halves(fields.isel(time=[0, -1]), 0.0, 40.0, H)
    # on the page: the twin's three rows, u* from a log that holds G = u*^2 / H
    log = tmp_path / "log.pimpleFoam"
    log.write_text("".join(f"Time = {t}\nPressure gradient source: uncorrected Ubar = 0.16, pressure gradient = "
                           f"{U_STAR ** 2 / H}\n" for t in range(41)))
    _, text = TC.page([], 0.0, 40.0, tmp_path, foam=[{"label": "the twin", "fields": fields, "log": log,
                                                      "start": 0.0, "end": 40.0}])
    assert text.count("the twin") == 3 and text.count("<td>running average</td>") == 3 and "1.000" in text
    _, text = TC.page([], 0.0, 40.0, tmp_path, foam=[{"label": "short twin", "fields": fields.isel(time=[0, -1]),
                                                      "log": log, "start": 0.0}])
    assert "not split" in text
    # beside an SPH run over the same window, the twin is drawn with it in the window figure; an SPH
    # run that stopped before its window's second half has no window and no row, the rest stays
    drawn = []
    monkeypatch.setattr(TC, "fig_window", lambda records, path, **kw: drawn.append(
        ([r.get("label") for r in records], [t["label"] for t in kw.get("twins", ())])))
    run = _run_folder(tmp_path / "sph")
    _, text = TC.page([run, run], 1.0, 2.0, tmp_path, labels=["sph", "stopped"], windows=[(1.0, 2.0), (1.0, 40.0)],
                      foam=[{"label": "the twin", "log": log, "start": 1.0, "end": 2.0,
                             "fields": _running_averages(y, np.arange(1.0, 2.01, 0.5), 1.0, signal)}])
    assert drawn[0] == (["sph"], ["the twin"])
    assert "<td>stopped</td>" not in text and "<td>sph</td>" in text


def test_the_twins_friction_velocity_is_read_from_its_pressure_gradient(tmp_path):
    """foam_u_star: u* = sqrt(G H) with G the mean printed gradient over the window's steps."""
    from validation.benchmarks import turbulent_channel as TC

    log = tmp_path / "log.pimpleFoam"
    log.write_text("Time = 1\nPressure gradient source: uncorrected Ubar = 0.16, pressure gradient = 0.1\n"
                   "Time = 2\nPressure gradient source: uncorrected Ubar = 0.16, pressure gradient = 0.0005\n"
                   "Time = 3\nPressure gradient source: uncorrected Ubar = 0.16, pressure gradient = 0.0007\n")
    assert TC.foam_u_star(log, 1.5, 3.0, H) == pytest.approx(math.sqrt(0.0006 * H), rel=1e-12)
    with pytest.raises(ValueError, match="no pressure gradient"):
        TC.foam_u_star(log, 5.0, 6.0, H)


def _run_folder(run):
    """A run folder of three snapshots (t = 0, 1, 2 s) of 500 particles on the log law, noise of 1 u*."""
    import json

    import xarray as xr

    from validation.benchmarks import turbulent_channel as TC

    (run / "snapshots").mkdir(parents=True)
    r0 = 0.02
    json.dump({"scene": {"name": "turbulent_channel", "particles": {"spacing": r0, "h_over_spacing": 1.3},
                         "domain": {"lo": [0, 0, 0], "hi": [0.4, H, 0.1]}, "phases": {"water": {"mu": 1e-3}},
                         "fluid": [{"lo": [0, 0, 0], "hi": [0.4, H, 0.1]}]}, "particles": 500, "steps": 3,
               "wall_time_s": 1.0, "C_mu": 8.47}, (run / "run.json").open("w"))
    rng = np.random.default_rng(0)
    gx, gy, gz = np.meshgrid((np.arange(20) + 0.5) * r0, (np.arange(5) + 0.5) * r0, (np.arange(5) + 0.5) * r0,
                             indexing="ij")
    y = gy.ravel()
    for k, t in enumerate((0.0, 1.0, 2.0)):
        u = TC.log_law(y) + U_STAR * rng.standard_normal(y.size)
        xr.Dataset({"x": ("particle", gx.ravel()), "y": ("particle", y), "z": ("particle", gz.ravel()),
                    "u": ("particle", u), "v": ("particle", U_STAR * rng.standard_normal(y.size)),
                    "w": ("particle", np.zeros(y.size)), "rho": ("particle", np.full(y.size, 1000.0)),
                    "p": ("particle", np.zeros(y.size)), "mass": ("particle", np.full(y.size, 1000.0 * r0 ** 3))},
                   attrs={"time": t, "step": k}).to_netcdf(run / "snapshots" / f"snap_{k:06d}.nc")
    return run


def test_the_page_section_reads_run_folders_and_draws_the_history_and_the_window(tmp_path):
    """validation.benchmarks.turbulent_channel.page on a run folder of three snapshots (rows on the log law,
    noise of 1 u*): four figures (history, window, who carries the shear, the spectrum along x), the
    window's table with both halves and its length in H/u*."""
    from validation.benchmarks import turbulent_channel as TC

    run = _run_folder(tmp_path / "run")
    figures, text = TC.page([run], 1.0, 2.0, tmp_path)
    assert [f.name for f in figures] == ["history.png", "particle_window.png", "stress_budget.png", "spectrum.png"]
    assert all(f.exists() for f in figures)
    # the spectrum's table: uncorrelated samples (20 a strip) hold about their own share of the long waves
    assert "Eddies or particle noise" in text and "<td>45%</td>" in text
    assert "first half" in text and "second half" in text and "0.08 H/u*" in text
    # the stress table: four planes, nothing from the pressure at p = 0
    assert "Who carries the shear stress" in text and text.count("0.0000</td>") >= 4
    # a run with a window of its own (the long window of issue 21): its own history and window figures,
    # both windows named with their lengths, its halves split at the middle of its own window
    (tmp_path / "two").mkdir()
    figures, text = TC.page([run, run], 1.0, 2.0, tmp_path / "two", labels=[None, "long"], windows=[(1.0, 2.0), (0.0, 2.0)])
    assert [f.name for f in figures] == ["history.png", "particle_window.png", "history_long.png",
                                         "particle_window_long.png", "stress_budget.png", "spectrum.png"]
    assert "1-2 s (0.08 H/u*); 0-2 s (0.16 H/u*)" in text
    assert "<td>0.00-1.00</td>" in text and "<td>1.00-2.00</td>" in text


def test_the_command_line_prints_the_window_the_budget_and_the_spectrum(tmp_path):
    """python -m validation.benchmarks.turbulent_channel RUN --window --stress --spectrum --json, run as
    the module it is (what is defined below main() is not there yet when main() runs): every section
    printed and written."""
    import json
    import subprocess
    import sys

    run = _run_folder(tmp_path / "run")
    out = subprocess.run([sys.executable, "-m", "validation.benchmarks.turbulent_channel", str(run), "--window",
                          "1", "2", "--stress", "--spectrum", "--json", str(tmp_path / "r.json")],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    for text in ("window 1..2 s", "stress across", "as viscosities", "spectrum of u along x"):
        assert text in out.stdout
    record = json.loads((tmp_path / "r.json").read_text())[0]
    assert {"window", "stress", "carrier_viscosities", "spectrum"} <= set(record)


def test_the_plane_stress_of_pressure_pairs_and_the_reynolds_stress():
    """validation.benchmarks.turbulent_channel.plane_stress: one pair across y = Y, the upper particle lagging
    by s, carries m^2 (2 p / rho^2) |F| s downwards per bed area (F from sph/kernel.py), and moving
    faster drags the lower one along by the solver's own viscous pair; a lattice at uniform
    pressure carries nothing (its pairs cancel); the Reynolds part is -rho <u'v'>."""
    import xarray as xr

    from sph import kernel, viscosity
    from validation.benchmarks import turbulent_channel as TC

    r0, h, p, rho, m, s = 0.01, 0.013, 50.0, 1000.0, 1e-3, 0.004
    box = (0.4, 0.1)

    def snap(x, y, z, u=None, v=None):
        n = len(x)
        u = np.zeros(n) if u is None else u
        v = np.zeros(n) if v is None else v
        return xr.Dataset({"x": ("particle", np.asarray(x, float)), "y": ("particle", np.asarray(y, float)),
                           "z": ("particle", np.asarray(z, float)), "u": ("particle", u), "v": ("particle", v),
                           "mass": ("particle", np.full(n, m)), "rho": ("particle", np.full(n, rho)),
                           "p": ("particle", np.full(n, p))}, attrs={"background_pressure": 0.0})

    one = TC.plane_stress(snap([0.2, 0.2 - s], [0.005, 0.015], [0.05, 0.05]), [0.01], h, box, r0)
    F = kernel.gradient_factor(math.hypot(s, r0), h, kernel.sigma(3, kernel.CUBIC_SPLINE), 3, kernel.CUBIC_SPLINE)
    assert F < 0
    assert one["pressure_pairs"][0] == pytest.approx(m * m * 2 * p / rho ** 2 * abs(F) * s / (box[0] * box[1]),
                                                     rel=1e-12)
    # the viscous pair (7) of sph/viscosity.py, the upper particle moving at U: drags the lower one along
    U, mu, C = 0.05, 1e-3, 8.0
    sheared = snap([0.2, 0.2 - s], [0.005, 0.015], [0.05, 0.05], u=np.array([0.0, U]))
    sheared["nu_t"] = ("particle", np.array([1e-6, 3e-6]))
    got = TC.plane_stress(sheared, [0.01], h, box, r0, C_mu=C, mu=mu)["viscous_pairs"][0]
    r2 = s * s + r0 * r0
    Pi = viscosity.kajtar_monaghan(mu + rho * 3e-6, mu + rho * 1e-6, rho, rho, U * (-s), r2, h, C)
    assert got > 0
    assert got == pytest.approx(m * m * Pi * F * (-s) / (box[0] * box[1]), rel=1e-12)
    g = np.meshgrid((np.arange(40) + 0.5) * r0, (np.arange(4) + 0.5) * r0, (np.arange(10) + 0.5) * r0,
                    indexing="ij")
    lattice = snap(*(c.ravel() for c in g))
    assert abs(TC.plane_stress(lattice, [0.01, 0.02], h, box, r0)["pressure_pairs"][0]) < 1e-12
    rng = np.random.default_rng(1)
    up = rng.standard_normal(g[0].size) * 0.01
    both = snap(*(c.ravel() for c in g), u=up, v=-0.5 * up)      # -<u'v'> = 0.5 <u'^2> on the rows at Y
    near = np.abs(g[1].ravel() - 0.02) < r0
    expected = 1000.0 * 0.5 * np.mean((up[near] - up[near].mean()) ** 2)
    assert TC.plane_stress(both, [0.02], h, box, r0)["reynolds"][0] == pytest.approx(expected, rel=1e-12)


@pytest.mark.interpreted
def test_the_stress_budget_reads_the_pressure_pairs_of_the_rkgc_form():
    """validation.benchmarks.turbulent_channel.plane_stress on a run with physics.pressure_gradient:
    rkgc: its pressure pairs across a plane are the x-force the solver's pressure term exerts on the
    particles above it (pairs among them cancel; the lid is free-slip), over the bed area; the
    symmetric form's formula, which the budget used before, reads something else."""
    import xarray as xr
    from validation.benchmarks import turbulent_channel as TC

    box = [0.1, 0.1, 0.06]                      # H/10, 600 particles: an interior beyond 2h of both walls
    raw = scene.load("turbulent_channel", ["physics.pressure_gradient=rkgc", f"domain.hi={box}",
                                           f"fluid.0.hi={box}"])
    sim = simulation.Simulation(raw)
    rng = np.random.default_rng(3)
    sim.x[:] = (sim.x + rng.uniform(-0.15, 0.15, sim.n) * sim.r0) % box[0]
    sim.y[:] = sim.y + rng.uniform(-0.15, 0.15, sim.n) * sim.r0
    sim.rho[:] *= 1.0 + 0.002 * rng.standard_normal(sim.n)
    ds = xr.Dataset({k: ("particle", v) for k, v in sim.fields().items()}, attrs=sim.attrs("output"))
    read = TC._with_correction_matrices(TC._solver(sim.scene), ds)
    assert np.abs(read["bxx"].values - 1.0).max() > 1e-3          # the interior's matrices are not I
    solver = TC._solver(sim.scene)
    solver.load_state(ds)
    solver.evaluate_rates()
    area = box[0] * box[2]
    for Y in (0.03, 0.05):
        above = solver.y >= Y
        expected = -float((solver.mass[above] * solver.apx[above]).sum()) / area
        got = TC.plane_stress(read, [Y], solver.h, (box[0], box[2]), solver.r0)["pressure_pairs"][0]
        assert got == pytest.approx(expected, rel=1e-9, abs=1e-12)
        plain = TC.plane_stress(ds, [Y], solver.h, (box[0], box[2]), solver.r0)["pressure_pairs"][0]
        assert abs(plain - expected) > 0.1 * abs(expected)
