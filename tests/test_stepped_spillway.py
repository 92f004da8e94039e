"""The stepped_spillway scene (sph/scenes/stepped_spillway.yaml) and its regime numbers
(validation/benchmarks/stepped_spillway.py): the twin's geometry, no particle inside a step, the log-law
inflow, a clipped fluid block, and water and air balanced separately through the same openings."""
import json
import math

import numpy as np
import pytest

from sph import output, particles, scene, simulation
from sph.particles import FLUID, INFLOW
from validation.benchmarks import stepped_spillway as SS

TH = math.radians(15.0)
H = 0.05
TREAD = H / math.tan(TH)
D = 0.2**2 / (9.81 * math.sin(TH))


def spillway(r0, *overrides):
    return scene.load("stepped_spillway", [f"particles.spacing={r0}", *overrides])


def test_walls_are_the_twins_steps():
    """Step edges at (k l, (4 - k) h), k = 0..4, a riser under each, the floor to the outlet
    (4 l + 0.3 m, the twin's Xend), an approach along the 15 degree pseudo-bottom under the inflow."""
    s = spillway(0.004)
    pts = np.array(s["walls"]["geometry"][0]["points"])
    assert pts[1] == pytest.approx([0.0, 4 * H])
    for k in range(1, 4):   # tread k ends at the edge (k l, (4 - k) h), riser k + 1 goes down from it
        assert pts[2 * k] == pytest.approx([(k - 1) * TREAD, (4 - k) * H], abs=1e-9)
        assert pts[2 * k + 1] == pytest.approx([k * TREAD, (4 - k) * H], abs=1e-9)
    assert pts[-2] == pytest.approx([4 * TREAD + 0.3, 0.0], abs=1e-9)   # the floor to the outlet
    assert pts[-1][0] == pts[-2][0] and pts[-1][1] < 0.0                  # then down, past the buffer
    approach = pts[1] - pts[0]
    assert math.degrees(math.atan2(-approach[1], approach[0])) == pytest.approx(15.0, abs=1e-6)
    outflow = [op for op in s["open_boundaries"] if op["type"] == "outflow"][0]
    assert outflow["point"][0] == pytest.approx(4 * TREAD + 0.3, abs=1e-9)


@pytest.mark.parametrize("r0", [0.004, 0.002])
def test_no_particle_is_placed_inside_a_step(r0):
    """Every particle at least r0/2 from the walls (fluid) or on the fluid side (buffers), none
    below the pseudo-bottom outside the cavities, and no two closer than 0.55 r0."""
    sim = simulation.Simulation(spillway(r0))
    pos = np.stack([sim.x, sim.y], axis=1)
    signed = sim._signed_distance(pos)
    fluid = sim.kind == FLUID
    assert signed.min() > 0.0
    assert signed[fluid].min() >= 0.5 * r0 * (1 - 1e-9)
    # inside the solid steps: x in [0, k l], y < (4 - k) h for k = 1..3 (topoSetDict's boxes)
    for k in range(1, 4):
        inside = (pos[:, 0] > 0) & (pos[:, 0] < k * TREAD) & (pos[:, 1] < (4 - k) * H)
        assert not inside.any()
    order = np.lexsort((pos[:, 1], pos[:, 0]))
    p = pos[order]
    near = [np.min(np.hypot(*(p[i + 1:i + 200] - p[i]).T)) for i in range(0, len(p) - 1, 7)]
    assert min(near) > 0.55 * r0


def test_a_point_level_with_a_step_edge_is_outside_the_step():
    """Level with the edge (2 l, 0.1) and 0.024 m right of riser 3 the point is in the cavity: the
    tread's end and the riser's start are one vertex at the same distance, and the tread's own
    side (below its extension) once read it 0.024 m inside (a blow-up at t = 0.086 s, r0 = 4 mm).
    Just inside the step below the same edge stays inside."""
    sim = simulation.Simulation(spillway(0.004))
    edge = np.array([2 * TREAD, 2 * H])
    pts = np.array([edge + [0.0242, 0.0], edge + [0.0242, -1e-12], edge + [0.0242, 1e-12],
                    edge + [-0.01, -0.01], edge + [-0.0242, -1e-12]])
    signed = sim._signed_distance(pts)
    assert np.all(signed[:3] == pytest.approx(0.0242, rel=1e-6))
    assert np.all(signed[3:] < 0.0)


def test_clip_keeps_one_side_of_each_half_plane():
    """A fluid block's clip: the lattice of its box less what lies beyond any half-plane."""
    pts, vol = particles.lattice_block([0, 0], [1, 1], 0.1, [{"point": [0, 1.05], "normal": [-1, -1]}])
    assert len(pts) == 55 and np.all(pts[:, 0] + pts[:, 1] <= 1.05) and vol == pytest.approx(0.01)
    raw = spillway(0.004)
    with pytest.raises(scene.SceneError, match=r"fluid.0.clip.0.normal"):
        raw["fluid"][0]["clip"][0]["normal"] = [0.0, 0.0]
        scene.resolve(raw)


def test_inflow_carries_the_twins_log_law_with_eight_rows():
    """At the default r0 = 2 mm: 8 rows across d, each at u* ln(9.8 s u*/nu)/0.41 (the twin's
    inflow), the water flux sum(rho ds u) within 1 % of rho q of the exact integral; the air
    above at half the water's surface speed; both phases in the buffers."""
    sim = simulation.Simulation(spillway(0.002))
    row = [r for r in sim.openings.inflows if sim.phases[r["phase"]] == "water"][0]
    assert row["s"].size == 8 and row["s"].size >= D / 0.002 - 0.5
    law = 0.2 * np.log(9.8 * row["s"] * 0.2 / 1e-6) / 0.41
    assert np.allclose(row["speed"], law, rtol=1e-9)
    q = SS.regime()["q"]
    flux = float(np.sum(row["rho"] * row["ds"] * row["speed"]))
    assert flux == pytest.approx(1000.0 * q, rel=0.01)
    air = [r for r in sim.openings.inflows if sim.phases[r["phase"]] == "air"][0]
    assert np.allclose(air["speed"], 0.5 * SS.regime()["surface_velocity"], rtol=1e-6)   # Couette mean
    buffer = sim.kind == INFLOW
    assert set(np.unique(sim.phase[buffer])) == {0, 1}


def test_regime_numbers():
    """The issue's numbers: d = 0.01575 m, q = 0.0717 m2/s (mean 4.55 m/s, Froude 11.6),
    d_c/h = 1.61 (skimming: above Chanson's 1.2 - 0.325 h/l = 1.113 and Rajaratnam's 0.8),
    F* = 4.24, L_i = 1.18 m (Chanson 1994) and 0.91 m (Hunt & Kadavy 2010) against a 0.773 m chute."""
    r = SS.regime()
    assert r["depth"] == pytest.approx(0.015754, rel=1e-4)
    assert r["q"] == pytest.approx(0.0717, rel=2e-3)
    assert r["mean_velocity"] == pytest.approx(4.55, rel=2e-3)
    assert r["froude"] == pytest.approx(11.6, rel=5e-3)
    assert r["dc_over_h"] == pytest.approx(1.61, rel=3e-3)
    assert r["skimming_onset_chanson"] == pytest.approx(1.2 - 0.325 * math.tan(TH))
    assert r["skimming_chanson"] and r["skimming_rajaratnam"]
    k = H * math.cos(TH)
    assert r["F_star"] == pytest.approx(r["q"] / math.sqrt(9.81 * math.sin(TH) * k**3))
    assert r["F_star"] == pytest.approx(4.24, rel=2e-3)
    assert r["inception_length_chanson"] == pytest.approx(1.18, rel=5e-3)
    assert r["inception_length_hunt_kadavy"] == pytest.approx(0.907, rel=5e-3)
    assert r["chute_length"] == pytest.approx(4 * TREAD / math.cos(TH))
    assert not r["inception_on_chute"]
    # the exact integral against a fine midpoint sum of the same law
    s = (np.arange(100000) + 0.5) * D / 100000
    yp = s * 0.2 / 1e-6
    u = 0.2 * np.where(yp < 11, yp, np.log(9.8 * yp) / 0.41)
    assert r["q"] == pytest.approx(float(u.mean() * D), rel=1e-6)


@pytest.mark.full
def test_water_and_air_balance_separately(tmp_path):
    """A few steps at r0 = 6 mm: initial + in - out - final = 0 for water, for air and for both,
    the phases summing to the total, in run.json and in the snapshot attributes."""
    s = spillway(0.006, "time.end=0.004", "time.output_interval=0.002")
    record = simulation.run(s, tmp_path, progress=False)
    assert record["status"] == "finished"
    mb = json.loads((tmp_path / "run.json").read_text())["mass_balance"]
    assert set(mb["phases"]) == {"water", "air"}
    for key in ("initial", "inflow", "outflow", "final"):
        assert mb[key] == pytest.approx(sum(p[key] for p in mb["phases"].values()), rel=1e-12)
    for name, book in mb["phases"].items():
        assert abs(book["residual"]) <= 1e-12 * mb["initial"], name
        assert book["inflow"] > 0, name
    last = output.read_snapshot(output.snapshots(tmp_path)[-1])
    assert last.attrs["mass_in_water"] == mb["phases"]["water"]["inflow"]
    assert last.attrs["mass_out_air"] == mb["phases"]["air"]["outflow"]


def test_steady_window_is_found_from_the_ledgers():
    """Synthetic ledgers: in at 72 kg/(m s) throughout, out at 60 until t = 0.4 s and 72 after:
    the first 5-pass window (1.18 s) whose mean fluxes agree within 1 % starts where the 12 kg/(m s)
    deficit left in it is 1 % of 72 x 1.18 kg/m: t0 = 0.4 - 0.0707 s; the fluxes over a 0.2 s window
    ending at 1.0 s are 72 both."""
    t = np.linspace(0.0, 2.0, 201)
    m_in = 72.0 * t
    m_out = np.where(t < 0.4, 60.0 * t, 60.0 * 0.4 + 72.0 * (t - 0.4))
    window = 5 * SS.regime()["pass_time"]
    assert SS.steady_start(t, m_in, m_out, window) == pytest.approx(0.4 - 0.01 * 72 * window / 12, abs=0.011)
    assert math.isnan(SS.steady_start(t[:100], m_in[:100], m_out[:100], window))
    # a deficit and a surplus that cancel over the window from t = 0 do not make it steady
    cancel = np.where(t < 0.2, 60.0 * t, np.where(t < 0.4, 12.0 + 84.0 * (t - 0.2), 28.8 + 72.0 * (t - 0.4)))
    assert SS.steady_start(t, m_in, cancel, window) == pytest.approx(0.4 - 0.01 * 72 * window / 12, abs=0.011)
    f = SS.window_fluxes(t, m_in, m_out, 0.2)
    k = np.argmin(abs(t - 1.0))
    assert f["in"][k] == pytest.approx(72.0) and f["out"][k] == pytest.approx(72.0)
    assert math.isnan(f["in"][0]) and f["imbalance"][k] < 1e-9


# ------------------------------------------------------------------ the time-mean flow (item 4)
def _synthetic_fields(depth=0.02, U=4.5, shift_tail=0.0, dx=0.004, times=(1.0, 1.5, 2.0)):
    """Gridded fields of an ideal skimming flow on the twin's chute: water up to ``depth``
    above the pseudo-bottom (and the floor, plus ``shift_tail`` on the tail), u along the bed
    U (n/depth)^(1/7) in the stream, the cavities water at rest, air above, NaN inside the steps."""
    import xarray as xr

    g = SS.geometry()
    x = np.arange(0.0, 1.044, dx) + dx / 2
    y = np.arange(0.0, 0.3, dx) + dx / 2
    X, Y = np.meshgrid(x, y, indexing="ij")
    chute = X < g["toe_x"]
    n = np.where(chute, (X - 0.0) * g["normal"][0] + (Y - 0.2) * g["normal"][1], Y)
    t = np.where(chute[..., None], g["tangent"], np.array([1.0, 0.0]))
    top = np.where(chute, depth, depth + shift_tail)
    k = np.ceil(X / g["tread"])
    solid = chute & (Y < (g["steps"] - k) * g["step_height"])
    alpha = np.where(n < top, 1.0, 0.0)
    speed = np.where((n > 0) & (n < top), U * np.clip(n / top, 0, 1) ** (1 / 7), 0.0)
    u, v = speed * t[..., 0], speed * t[..., 1]
    for a in (alpha, u, v):
        a[solid] = np.nan
    data = {name: (("time", "x", "y"), np.repeat(a[None], len(times), 0)) for name, a in
            (("u", u), ("v", v), ("alpha_water", alpha))}
    return xr.Dataset(data, coords={"time": list(times), "x": x, "y": y})


def test_bilinear_is_exact_for_a_linear_field_and_skips_missing_corners():
    x = np.arange(5) * 0.1 + 0.05
    y = np.arange(4) * 0.1 + 0.05
    f = 2.0 * x[:, None] - 3.0 * y[None, :] + 1.0
    px, py = np.array([0.12, 0.31, 0.4]), np.array([0.07, 0.22, 0.3])
    assert SS.bilinear(f, x, y, px, py) == pytest.approx(2 * px - 3 * py + 1, abs=1e-12)
    g = f.copy()
    g[1, 0] = np.nan        # a corner inside a wall: the others carry the point
    v = SS.bilinear(g, x, y, np.array([0.12]), np.array([0.07]))
    assert np.isfinite(v[0]) and v[0] == pytest.approx(2 * 0.12 - 3 * 0.07 + 1, abs=0.3)
    assert np.isnan(SS.bilinear(f, x, y, np.array([0.9]), np.array([0.1]))[0])   # outside the grid


def test_flow_summary_reads_surface_profiles_and_boundary_layer_of_an_ideal_stream():
    depth, U = 0.02, 4.5
    s = SS.flow_summary(_synthetic_fields(depth, U), start=1.0)
    assert s["mean"]["samples"] == 3
    surf = s["surface"]
    assert np.isfinite(surf).mean() > 0.95
    assert np.nanmedian(np.abs(surf - depth)) < 0.001          # within a quarter of a 4 mm cell
    # step edges 1..3 (clear of the inlet's first cell and the toe's corner): the 1/7 law
    for k in (1, 2, 3):
        n = s["edge_n"]
        inside = (n > 0.004) & (n < depth - 0.004)
        assert s["edge_u_t"][k][inside] == pytest.approx(U * (n[inside] / depth) ** (1 / 7), rel=0.03)
        assert s["edge_surface"][k] == pytest.approx(depth, abs=0.0015)
    # where a 1/7 profile reaches 0.99 of its largest value, 0.99^7 depth: within a grid cell, the
    # bilinear read mixes the stream's top cell with the air above it (4 mm cells, then 1 mm cells)
    for dx in (0.004, 0.001):
        s = SS.flow_summary(_synthetic_fields(depth, U, dx=dx), start=1.0)
        bl = s["boundary_layer"][s["stations"]["on_chute"]]
        assert np.nanmedian(bl) == pytest.approx(0.99**7 * depth, abs=dx)


def test_surface_and_edge_differences_measure_what_changed():
    a = SS.flow_summary(_synthetic_fields(0.02), 1.0)
    b = SS.flow_summary(_synthetic_fields(0.02), 1.0)
    assert SS.surface_difference(a, b, 0.05) == pytest.approx(0.0, abs=1e-12)
    assert SS.edge_profile_difference(a, b) == pytest.approx(0.0, abs=1e-12)
    c = SS.flow_summary(_synthetic_fields(0.02, shift_tail=0.008), 1.0)   # 8 mm deeper on the tail only
    on_tail = ~a["stations"]["on_chute"]
    expected = 0.008 * on_tail.mean() / 0.05
    assert SS.surface_difference(c, a, 0.05) == pytest.approx(expected, rel=0.1)
    faster = SS.flow_summary(_synthetic_fields(0.02, U=4.95), 1.0)          # 10 % faster everywhere
    assert SS.edge_profile_difference(faster, a) == pytest.approx(0.1, rel=0.05)


def test_cavity_recirculation_centre_strength_and_air():
    """A divergence-free eddy psi = -A xi eta (1 - xi - eta) in cavity 2 (xi, eta across the
    tread and up the riser; psi = 0 on the riser, the tread and the pseudo-bottom): its centre
    is at (l/3, h/3) from the cavity's corner and its extreme -A/27; the lower half of cavity 3
    holds air."""
    import xarray as xr

    g = SS.geometry()
    l, h = g["tread"], g["step_height"]
    dx = 0.002
    x = np.arange(0.0, 1.044, dx) + dx / 2
    y = np.arange(0.0, 0.3, dx) + dx / 2
    X, Y = np.meshgrid(x, y, indexing="ij")
    x0, yb = l, 2 * h                     # cavity 2: riser at x = l, tread at y = 2 h
    xi, eta = (X - x0) / l, (Y - yb) / h
    inside = (xi > 0) & (eta > 0) & (xi + eta < 1)
    A = 0.3
    u = np.where(inside, -A * xi * (1 - xi - 2 * eta) / h, 0.0)
    v = np.where(inside, A * eta * (1 - 2 * xi - eta) / l, 0.0)
    alpha = np.ones_like(X)
    x3, yb3 = 2 * l, h
    alpha[(X > x3) & (X < 3 * l) & (Y > yb3) & (Y < yb3 + 0.5 * h * (1 - (X - x3) / l))] = 0.0
    fields = xr.Dataset({"u": (("time", "x", "y"), u[None]), "v": (("time", "x", "y"), v[None]),
                         "alpha_water": (("time", "x", "y"), alpha[None])},
                        coords={"time": [1.0], "x": x, "y": y})
    cav = SS.cavities(SS.mean_fields(fields, 1.0), g)
    c2 = cav[1]
    assert c2["step"] == 2
    assert c2["centre"][0] == pytest.approx(x0 + l / 3, abs=2 * dx)
    assert c2["centre"][1] == pytest.approx(yb + h / 3, abs=2 * dx)
    assert c2["psi"] == pytest.approx(-A / 27, rel=0.03)
    assert cav[0]["psi"] == pytest.approx(0.0, abs=1e-12) and cav[0]["air_fraction"] == pytest.approx(0.0)
    # the air region: the lower half (by height at each x) of the triangle, i.e. 1/2 of its area
    assert cav[2]["air_fraction"] == pytest.approx(0.5, abs=0.05)
    assert cav[2]["air_area"] == pytest.approx(0.5 * cav[2]["area"], rel=0.1)


# ------------------------------------------------------------------ verdicts that hold from run to run (issue 25 item 6)
def _noisy_ledger(seed, swing=0.45, clumps=0.15, memory=0.2, filled=10.0, tau=0.1, flux=72.0, end=2.5, dt=0.05,
                  particle=0.016):
    """Ledgers like the default profile's runs (written every 0.05 s to 2.5 s): in at ``flux`` kg/(m s);
    the run holds ``filled`` kg/m more water as it fills, over ``tau`` s; the water held swings by
    ``swing`` kg/m (a red noise of ``memory`` s) and the outflow's clumps add white noise of ``clumps``
    kg/m; both ledgers move in whole particles.  Round-off in a run whose air splashes amplify it gives
    another realisation of the swings and clumps: a different ``seed``."""
    t = np.round(np.arange(0.0, end + 1e-9, dt), 9)
    rng = np.random.default_rng(seed)
    a = math.exp(-dt / memory)
    red = np.zeros(t.size)
    red[0] = swing * rng.standard_normal()
    for i in range(1, t.size):
        red[i] = a * red[i - 1] + swing * math.sqrt(1 - a * a) * rng.standard_normal()
    held = filled * (1.0 - np.exp(-t / tau)) + red + clumps * rng.standard_normal(t.size)
    held -= held[0]
    m_in = np.round(flux * t / particle) * particle
    m_out = np.round((m_in - held) / particle) * particle
    return t, m_in, m_out


def test_the_flux_noise_is_what_the_balance_scatters_over_realisations():
    """The flux balance's noise over [1, 2.5] s, read from one run's own windows (held_change_noise), is
    the scatter of that balance over 400 realisations of the run (their median within 15 %): a noise that
    is right, not one wide enough to pass; and one run's estimate is within a factor 2 of it."""
    window = SS.STEADY_WINDOW_PASSES * SS.regime()["pass_time"]
    est, signed = [], []
    for seed in range(400):
        t, m_in, m_out = _noisy_ledger(seed)
        sigma = SS.held_change_noise(t, m_in, m_out, window)
        a, b = np.flatnonzero(t >= 1.0 - 1e-9)[[0, -1]]
        est.append(SS.imbalance_noise(m_in, a, b, sigma))
        signed.append(((m_in[b] - m_in[a]) - (m_out[b] - m_out[a])) / (m_in[b] - m_in[a]))
    truth = np.std(signed)
    assert np.median(est) == pytest.approx(truth, rel=0.15)
    assert 0.5 * truth < np.percentile(est, 5) and np.percentile(est, 95) < 2.0 * truth


def test_two_realisations_of_round_off_give_one_steady_window_and_one_verdict():
    """Twenty realisations of the same run (issue 25: a cold Numba cache against a cached one): issue 9's
    hard 1 % (k = 0) puts the steady start anywhere from the filling to the end of the run (or nowhere),
    its steady passes on both sides of 5; steady_window's start lies within 0.1 s (two samples) in
    every one, inside its own band, and its steady passes pass in every one."""
    window = SS.STEADY_WINDOW_PASSES * SS.regime()["pass_time"]
    passes = SS.regime()["pass_time"]
    old, new = [], []
    for seed in range(20):
        t, m_in, m_out = _noisy_ledger(seed)
        old.append(SS.steady_window(t, m_in, m_out, window, k=0.0))
        new.append(SS.steady_window(t, m_in, m_out, window))
    to_passes = lambda t0: (t[-1] - t0) / passes if math.isfinite(t0) else 0.0  # noqa: E731
    old_passes = [to_passes(r["start"]) for r in old]
    assert min(old_passes) < 5.0 < max(old_passes)           # the hard rule: round-off decides
    assert any(math.isnan(r["start"]) for r in old)
    starts = np.array([r["start"] for r in new])
    assert np.isfinite(starts).all() and starts.max() - starts.min() <= 0.1 + 1e-9
    for r in new:
        lo, hi = r["band"]
        assert lo <= r["start"] <= hi
        assert to_passes(r["start"]) > 5.0
    # the filling (its deficit over tau = 0.1 s) is still not called steady
    assert starts.min() >= 0.1 - 1e-9


def test_steady_window_without_noise_is_issue_9s_rule():
    """Noise-free ledgers (the synthetic ones of test_steady_window_is_found_from_the_ledgers) have no
    noise to allow for: the start is the hard rule's, and its band is that one point."""
    t = np.linspace(0.0, 2.0, 201)
    m_in = 72.0 * t
    m_out = np.where(t < 0.4, 60.0 * t, 60.0 * 0.4 + 72.0 * (t - 0.4))
    window = 5 * SS.regime()["pass_time"]
    r = SS.steady_window(t, m_in, m_out, window)
    assert r["sigma_change"] == pytest.approx(0.0, abs=1e-9)
    assert r["start"] == SS.steady_start(t, m_in, m_out, window, k=0.0) == r["band"][0] == r["band"][1]


def test_the_surface_metrics_noise_is_their_scatter_over_realisations():
    """A surface 5 mm above the twin's that jitters by 2 mm from sample to sample over 1.0-2.5 s (16
    samples): the surface difference's noise from batches of the window (batch_noise) is the scatter
    of the difference over 30 realisations (its RMS within 35 %), and near that of the jitter's mean,
    2 mm / sqrt(16) / L."""
    import xarray as xr

    times = np.round(np.arange(1.0, 2.5 + 1e-9, 0.1), 9)
    twin = SS.flow_summary(_synthetic_fields(0.02), 1.0)
    values, noise = [], []
    for seed in range(30):
        rng = np.random.default_rng(seed)
        fields = xr.concat([_synthetic_fields(0.025 + 0.002 * rng.standard_normal(), times=(t,)) for t in times], "time")
        diff = lambda s: SS.surface_difference(s, twin, 0.05)  # noqa: E731
        values.append(diff(SS.flow_summary(fields, 1.0)))
        noise.append(SS.batch_noise([diff(b) for b in SS.batch_summaries(fields, 1.0)]))
    truth = np.std(values, ddof=1)
    assert math.sqrt(np.mean(np.square(noise))) == pytest.approx(truth, rel=0.35)
    assert truth == pytest.approx(0.002 / math.sqrt(times.size) / 0.05, rel=0.5)
