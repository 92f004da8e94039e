"""Each pair once (``numerics.pairs: half``, sph/half_pairs.py): the rates of the gather passes
(sph/forces.py), on any number of per-thread chunks.

The chunks are what makes the half passes race-free: each adds into its own scratch row.  Their
number comes from Python (``integrators.terms``), so a test on one thread can cut the particles
into several chunks and check the rows' reduction without a second thread.
"""
import numpy as np
import pytest

from sph import half_pairs, integrators, scene, simulation

from test_particles import spillway_2d


def _run(scene_dict, steps, monkeypatch=None, chunks=None):
    """The state after ``steps`` steps, by particle id (every velocity, position and density field)."""
    if chunks is not None:
        real = integrators.terms
        monkeypatch.setattr(integrators, "terms", lambda P, C: real(P, C)._replace(chunks=chunks))
    sim = simulation.Simulation(scene_dict)
    status, bad, done = sim.advance(1e9, steps)
    assert done == steps, sim.failure_message(status, bad)
    order = np.argsort(sim.pid)
    fields = {f: np.array(getattr(sim, f))[order] for f in ("x", "y", "z", "u", "v", "w", "rho")
              if getattr(sim, f) is not None}
    fields["pairs"] = int(sim.pairs.sum())
    if chunks is not None:
        monkeypatch.undo()
    return fields


def _largest_difference(a, b):
    """The largest difference per field: velocities relative to the largest speed, positions to the
    domain's extent, densities to the largest density; the pair counts as a plain difference."""
    speed = max(np.abs(a[f]).max() for f in ("u", "v", "w") if f in a)
    out = {}
    for f in a:
        if f == "pairs":
            out[f] = abs(a[f] - b[f])
            continue
        scale = speed if f in ("u", "v", "w") else np.abs(a[f]).max()
        out[f] = float(np.abs(a[f] - b[f]).max() / max(scale, 1e-300))
    return out


# Round-off: each pass sums the same terms in another order (the rows, the pair's two sides);
# fastmath's reassociation allows 1e-16 per operation, the steps carry it.  1e-11 is well above
# what a few dozen steps accumulate and far below any physical change of one step (a wrong sign
# or a dropped term moves the velocities by the step's acceleration dt a, ~1e-3 of the speed).
ROUND_OFF = 1e-11


def test_chunk_bounds_cover_every_particle_once():
    for n in (0, 1, 5, 1000, 1001):
        for threads in (1, 2, 3, 16):
            nt, bounds = half_pairs.chunks(n, threads)
            assert nt == max(1, min(threads, n))
            assert bounds[0] == 0 and bounds[-1] == n and np.all(np.diff(bounds) >= 0)


@pytest.mark.xdist_group("laminar_channel")
def test_more_chunks_than_threads_give_the_same_state(monkeypatch):
    """The laminar channel (the wall layer, the neighbour list) over 40 steps in one chunk and in
    three (the scratch rows added up): the same state to round-off and the same pair count."""
    laminar = scene.load("laminar_channel")
    one = _run(laminar, 40, monkeypatch, chunks=1)
    three = _run(laminar, 40, monkeypatch, chunks=3)
    diff = _largest_difference(one, three)
    assert diff.pop("pairs") == 0
    assert max(diff.values()) < ROUND_OFF, diff


@pytest.mark.full
@pytest.mark.xdist_group("stepped_spillway")
def test_more_chunks_than_threads_with_two_phases_les_and_open_boundaries(monkeypatch):
    """The 2D spillway (LES, the wall layer, delta-SPH, two phases, inflows and an outflow):
    one chunk against four (its kernel set is compiled by the full tier only; the laminar
    channel's above checks the chunks in the fast one)."""
    one = _run(spillway_2d(), 20, monkeypatch, chunks=1)
    four = _run(spillway_2d(), 20, monkeypatch, chunks=4)
    diff = _largest_difference(one, four)
    assert diff.pop("pairs") == 0
    assert max(diff.values()) < ROUND_OFF, diff


@pytest.mark.full
@pytest.mark.parametrize("name,overrides,steps", [
    ("laminar_channel", [], 100),
    ("dam_break", [], 100),
    ("turbulent_channel", [], 50),
    # the local viscous correction (a third half pass, after the gradients) and LES, in 2D
    ("laminar_channel", ["physics.les.model=smagorinsky", "physics.lattice_correction=local"], 50),
    # the difference pressure form (antisymmetric pp_ab) and artificial viscosity
    ("dam_break", ["physics.pressure_gradient=difference", "physics.artificial_viscosity={alpha: 0.1}"], 50),
    # the RKGC pressure form (a pair vector not along r_ab, the correction matrices' pass), in 3D with walls
    ("turbulent_channel", ["physics.pressure_gradient=rkgc"], 30),
])
def test_each_pair_once_agrees_with_the_gather(name, overrides, steps):
    """The default passes and the gather passes, from the same start: the same state to round-off
    and the same pair count (each ordered pair within 2h counted once per pass)."""
    half = _run(scene.load(name, overrides), steps)
    gather = _run(scene.load(name, overrides + ["numerics.pairs=gather"]), steps)
    diff = _largest_difference(gather, half)
    assert diff.pop("pairs") == 0
    assert max(diff.values()) < ROUND_OFF, diff
