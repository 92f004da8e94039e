"""The registry of particle fields: every field survives the sort, growing, compacting, a snapshot and a resume.

The scenes are tiny (open_channel at r0 = 2 mm, 580 particles; a 3D variant
with a span of three rows, 1740): each test takes a step or two, not a run.
"""
import copy
import itertools

import numpy as np
import pytest
import xarray as xr

from sph import integrators, output, particles, scene, simulation
from sph.particles import FIELDS, FLUID, INFLOW, OUTFLOW, PERSISTENT, TERMS, ParticleState

R0 = 0.002
LES = {"model": "smagorinsky", "C_S": 0.1}


def open_channel_2d():
    raw = scene.load("open_channel", [f"particles.spacing={R0}"])
    raw["physics"]["les"] = LES
    return scene.resolve(raw)


def spillway_2d():
    """The built-in stepped spillway at 5 mm (coarse): LES, the wall layer, inflows and an
    outflow, two phases. Its kernels are those the full tier's compiled step of the shipped scene
    (tests/test_scene.py) uses, so the 2D tests that step here in that tier run on its xdist worker
    and load them (``Simulation.kernel_signature`` is the same: checked below); in the fast tier
    the one that steps runs interpreted."""
    return scene.load("stepped_spillway", ["particles.spacing=0.005"])


def open_channel_3d():
    """open_channel with a periodic span of 3 r0 (three rows across: 2h = 2.6 r0 is the least)."""
    raw = copy.deepcopy(scene.load("open_channel", [f"particles.spacing={R0}"]))
    span = [0.0, 3 * R0]
    raw["dimension"] = 3
    raw["domain"] = {"lo": [-0.01, 0.0, 0.0], "hi": [0.11, 0.04, span[1]], "periodic": [False, False, True]}
    raw["fluid"][0]["lo"] = [0.0, 0.0, 0.0]
    raw["fluid"][0]["hi"] = [0.11, 0.02, span[1]]
    for op in raw["open_boundaries"]:
        op["point"] = [op["point"][0], 0.0, 0.0]
        op["normal"] = [1.0, 0.0, 0.0]
        op["span"] = span
    raw["walls"]["geometry"] = [{"type": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 1.0, 0.0]}]
    raw["physics"]["les"] = LES
    return scene.resolve(raw)


SCENES = {"2d": spillway_2d, "3d": open_channel_3d}
# the 2D kernels are the shipped spillway's (tests/test_scene.py): one xdist worker for both
SPILLWAY = pytest.mark.xdist_group("stepped_spillway")
OPTIONAL = [t for t in TERMS if t != "base"]


def by_id(sim, names=None):
    """{field: values ordered by particle id} of the active particles."""
    order = np.argsort(sim.state["id"], kind="stable")
    names = names or sim.state.names(PERSISTENT)
    return {name: sim.state[name][order].copy() for name in names}


def tag(sim):
    """Set every persistent field except the positions (which decide the sort) to a
    function of the particle's id and the field's index, so any mix-up shows."""
    ids = sim.state["id"]
    tags = {}
    for k, name in enumerate(sim.state.names(PERSISTENT)):
        if name in ("x", "y", "z", "id"):
            continue
        field = sim.state[name]
        field[:] = (ids * 7 + k) if field.dtype.kind == "i" else ids + 0.001 * k
        tags[name] = k
    return tags


def scramble(sim, seed=0):
    sim.state.permute(np.random.default_rng(seed).permutation(sim.n))


# ------------------------------------------------------------------ the registry
def test_every_term_names_registered_fields_and_every_field_has_a_term():
    for term, names in TERMS.items():
        assert set(names) <= set(particles.BY_NAME), term
    claimed = {name for names in TERMS.values() for name in names}
    assert claimed == set(particles.BY_NAME)
    assert len(particles.BY_NAME) == len(FIELDS)             # no name declared twice
    for f in FIELDS:
        assert f.units and f.long_name, f.name
        assert f.role in (particles.PERSISTENT, particles.OUTPUT, particles.SCRATCH)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("terms", [c for k in range(len(OPTIONAL) + 1) for c in itertools.combinations(OPTIONAL, k)],
                         ids=lambda c: "+".join(c) or "base")
def test_enabled_fields_are_those_of_the_terms_with_z_components_in_3d_only(terms, dim):
    wanted = {name for t in ("base", *terms) for name in TERMS[t]}
    expected = [f for f in FIELDS if f.name in wanted and (dim == 3 or f.axis != 2)]
    got = particles.enabled_fields(terms, dim)
    assert [f.name for f in got] == [f.name for f in expected]          # registry order
    has_z = {f.name for f in got if f.axis == 2}
    assert has_z == ({f.name for f in FIELDS if f.axis == 2 and f.name in wanted} if dim == 3 else set())
    assert ("z" in has_z) == (dim == 3)


def test_an_unknown_term_is_an_error_that_lists_the_known_ones():
    with pytest.raises(ValueError, match="known: base"):
        particles.enabled_fields(("les", "turbulence"), 2)


@pytest.mark.parametrize("dim", [pytest.param("2d", marks=SPILLWAY), "3d"])
def test_the_state_of_a_scene_has_the_fields_of_its_terms(dim):
    """LES on, walls with the wall layer, open boundaries: nu_t, kind, u_b ... exist, w_b in 3D only."""
    sim = simulation.Simulation(SCENES[dim]())
    assert set(sim.terms) >= {"les", "walls", "wall_layer", "open_boundaries"}
    for name in ("nu_t", "kind", "u_b", "v_b", "rho_b", "rn", "div_t"):
        assert name in sim.state
    assert ("w_b" in sim.state) == ("z" in sim.state) == (dim == "3d")
    assert sim.nu_t is not None and sim.kind is not None


def test_the_coarse_spillway_compiles_the_kernels_of_the_shipped_one():
    """What lets the full tier's 2D tests here share test_scene's compiled kernels (a coarser
    spacing changes no Numba type); a new field or option in one of the two would show here, not
    as a slow tier."""
    shipped = simulation.Simulation(scene.load("stepped_spillway"))
    assert simulation.Simulation(spillway_2d()).kernel_signature() == shipped.kernel_signature()
    assert simulation.Simulation(open_channel_2d()).kernel_signature() != shipped.kernel_signature()


# ------------------------------------------------------------------ sort
@pytest.mark.parametrize("dim", [pytest.param("2d", marks=SPILLWAY), "3d"])
def test_the_link_cell_sort_keeps_every_persistent_field_with_its_particle(dim):
    """The Numba sort permutes the persistent fields by cell: each of them, tagged with its
    particle's id, still carries that particle's tag afterwards, and the order did change."""
    sim = simulation.Simulation(SCENES[dim]())
    scramble(sim)
    tags = tag(sim)
    positions = by_id(sim, [n for n in ("x", "y", "z") if n in sim.state])
    before = sim.state["id"].copy()
    integrators._sort(sim.state.arrays(), sim.grid.group())
    ids = sim.state["id"]
    assert not np.array_equal(ids, before)                  # the sort moved particles
    assert np.array_equal(np.sort(ids), np.sort(before))    # and lost or doubled none
    for name, k in tags.items():
        field = sim.state[name]
        expected = (ids * 7 + k) if field.dtype.kind == "i" else ids + 0.001 * k
        assert np.array_equal(field, expected), name
    for name, values in by_id(sim, list(positions)).items():
        assert np.array_equal(values, positions[name]), name
    assert set(tags) | {"x", "y", "z", "id"} >= set(sim.state.names(PERSISTENT))


@pytest.mark.full
@pytest.mark.parametrize("dim", [pytest.param("2d", marks=SPILLWAY), "3d"])
def test_a_step_after_a_scramble_keeps_mass_phase_kind_and_buffer_values_with_their_particle(dim):
    """A real step (sort, forces, buffers): masses set to a function of id, the buffer
    targets u_b, v_b, rho_b of the inflow particles and every kind stay with their particle;
    positions move by less than r0/10 (a mix-up would move them by the domain)."""
    sim = simulation.Simulation(SCENES[dim]())
    scramble(sim, seed=1)
    ids = sim.state["id"]
    sim.state["mass"][:] *= 1.0 + 1e-3 * (ids % 5)
    before = by_id(sim)
    n0, next_id = sim.n, sim.next_id
    status, _, steps = sim.advance(1.0, 2)
    assert steps == 2 and status == integrators.RUNNING
    assert sim.created == 0 and sim.removed == 0 and sim.n == n0     # two steps create nothing
    after = by_id(sim)
    assert np.array_equal(after["id"], before["id"]) and sim.next_id == next_id
    assert np.array_equal(after["mass"], before["mass"])
    assert np.array_equal(after["phase"], before["phase"])
    changed = after["kind"] != before["kind"]
    assert np.all((before["kind"][changed] == INFLOW) & (after["kind"][changed] == FLUID)
                  | (before["kind"][changed] == FLUID) & (after["kind"][changed] == OUTFLOW))
    inflow = (before["kind"] == INFLOW) & (after["kind"] == INFLOW)
    for name in ("u_b", "v_b", "rho_b") + (("w_b",) if dim == "3d" else ()):
        assert np.array_equal(after[name][inflow], before[name][inflow]), name
    for name in ("x", "y") + (("z",) if dim == "3d" else ()):
        assert np.abs(after[name] - before[name]).max() < 0.1 * sim.r0, name


# ------------------------------------------------------------------ grow and compact
def random_state(capacity, n, seed=0, fields=None):
    fields = fields or particles.enabled_fields(("les", "walls", "wall_layer", "open_boundaries"), 3)
    st = ParticleState(fields, capacity)
    rng = np.random.default_rng(seed)
    values = {f.name: (rng.integers(-10**9, 10**9, n) if f.dtype == "i8" else rng.standard_normal(n))
              for f in fields}
    st.append(n, **values)
    return st, values


def raw(st):
    """Every field's active rows as bytes (bit for bit, NaN and -0.0 included)."""
    return {name: st[name].tobytes() for name in st.names()}


def test_reserve_keeps_every_row_bit_for_bit():
    st, _ = random_state(10, 10)
    st["u"][3] = -0.0
    st["v"][4] = np.nan
    before = raw(st)
    st.reserve(1000)
    assert st.capacity == 1000 and st.n == 10
    assert raw(st) == before
    st.reserve(5)                        # never shrinks
    assert st.capacity == 1000 and raw(st) == before


def test_append_past_the_capacity_keeps_existing_rows_and_fills_the_rest():
    st, _ = random_state(8, 8, seed=2)
    before = raw(st)
    rows = st.append(21, x=np.arange(21.0), id=np.arange(100, 121), kind=INFLOW)
    assert rows == slice(8, 29) and st.n == 29 and st.capacity >= 29
    assert {name: st[name][:8].tobytes() for name in st.names()} == before
    assert np.array_equal(st["x"][8:], np.arange(21.0)) and np.all(st["kind"][8:] == INFLOW)
    for f in st.fields:
        if f.name not in ("x", "id", "kind"):
            assert np.all(st[f.name][8:] == f.fill), f.name          # rn and signed: inf
    with pytest.raises(KeyError, match="not fields"):
        st.append(1, nonsense=1.0)


def test_remove_keeps_every_other_particles_fields_and_order():
    st, values = random_state(64, 50, seed=3)
    mask = np.random.default_rng(4).random(50) < 0.3
    mask[0] = mask[-1] = True
    removed = st.remove(mask)
    assert removed == mask.sum() and st.n == 50 - removed
    for name, v in values.items():
        assert st[name].tobytes() == v[~mask].astype(st[name].dtype).tobytes(), name
    st.append(3, id=np.array([7, 8, 9]))        # rows freed by the removal are reused from their fill
    assert np.all(st["x"][-3:] == 0.0) and np.all(st["rn"][-3:] == np.inf)
    with pytest.raises(ValueError, match="mask has shape"):
        st.remove(np.zeros(3, bool))


def test_removing_nobody_or_everybody():
    st, values = random_state(16, 16, seed=5)
    before = raw(st)
    assert st.remove(np.zeros(16, bool)) == 0 and raw(st) == before
    assert st.remove(np.ones(16, bool)) == 16 and st.n == 0


# ------------------------------------------------------------------ snapshot and resume
# the fast tier steps the spillway's option set interpreted (no other fast test compiles it); 3D
# compiles kernels of its own (every optional term on): in the full tier
@pytest.mark.parametrize("dim", [pytest.param("2d", marks=[SPILLWAY, pytest.mark.interpreted]),
                                 pytest.param("3d", marks=pytest.mark.full)])
def test_a_snapshot_holds_every_persistent_field_with_units_and_long_name_and_load_restores_it(tmp_path, dim):
    sim = simulation.Simulation(SCENES[dim]())
    sim.advance(1.0, 3)
    assert np.any(sim.nu_t > 0) and np.any(sim.ax != sim.gravity[0])
    path = output.snapshot_path(tmp_path, 1)
    output.write_snapshot(path, sim.fields(), sim.attrs("scheduled"))
    with xr.open_dataset(path) as ds:
        for f in sim.state.fields:
            if f.role == particles.SCRATCH:
                assert f.name not in ds, f.name
                continue
            assert f.name in ds, f.name
            assert ds[f.name].attrs["units"] == f.units and ds[f.name].attrs["long_name"] == f.long_name
            assert ds[f.name].dtype == np.dtype(f.dtype), f.name
    ds = output.read_snapshot(path)
    fresh = simulation.Simulation(SCENES[dim]())
    fresh.load_state(ds)
    assert fresh.n == sim.n and fresh.t == sim.t and fresh.step == sim.step and fresh.dt_ref == sim.dt_ref
    assert fresh.next_id == sim.next_id and np.array_equal(fresh.ledger, sim.ledger)
    assert fresh.mass_balance() == sim.mass_balance()
    for name in sim.state.names(PERSISTENT):
        assert fresh.state[name].tobytes() == sim.state[name].tobytes(), name
    # and the two go on identically
    sim.advance(1.0, 3)
    fresh.advance(1.0, 3)
    for name in sim.state.names(PERSISTENT):
        assert fresh.state[name].tobytes() == sim.state[name].tobytes(), name


def test_a_snapshot_without_a_field_the_scene_needs_cannot_resume(tmp_path):
    sim = simulation.Simulation(open_channel_2d())
    fields = sim.fields()
    del fields["nu_t"]
    path = output.snapshot_path(tmp_path, 1)
    output.write_snapshot(path, fields, sim.attrs("scheduled"))
    with pytest.raises(ValueError, match="nu_t"):
        simulation.Simulation(open_channel_2d()).load_state(output.read_snapshot(path))
