"""Inflow and outflow buffers (sph/open_boundaries.py): what is created where, what is removed,
exact mass bookkeeping, resume across an insertion, SIGTERM, and the open channel's steady state.

All runs are open_channel (sph/scenes/open_channel.yaml) at r0 = 2 mm: 500 fluid particles,
4 layers of 10 in each buffer; about 8000 steps per simulated second.
"""
import copy
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from sph import callbacks, forces, integrators, output, scene, simulation
from sph.particles import FLUID, INFLOW, OUTFLOW, PERSISTENT
from tests.sph_helpers import group

# the open channel's kernels, compiled once: these tests and the scene's own step on one xdist worker
pytestmark = pytest.mark.xdist_group("open_channel")

R0 = 0.002
G, H, NU, SLOPE = 9.81, 0.02, 5e-3, math.radians(15.0)
L = 0.1                    # the outflow line


def channel(*overrides):
    return scene.load("open_channel", [f"particles.spacing={R0}", *overrides])


def analytic(y):
    return G * math.sin(SLOPE) / NU * (H * y - 0.5 * y * y)


def by_id(sim):
    order = np.argsort(sim.id)
    return {name: sim.state[name][order].copy() for name in sim.state.names(PERSISTENT)}


def cap_chunks(monkeypatch, steps, interrupt_at=None):
    """At most ``steps`` steps per ``Simulation.advance`` call; with ``interrupt_at``, a
    KeyboardInterrupt on the first call at or past that time (s).  By time, not by a count of
    calls: the run loop sizes its chunks by wall time (fewer steps a call on a busy machine)."""
    original = simulation.Simulation.advance

    def advance(self, t_stop, max_steps):
        if interrupt_at is not None and self.t >= interrupt_at:
            raise KeyboardInterrupt
        return original(self, t_stop, min(max_steps, steps))
    monkeypatch.setattr(simulation.Simulation, "advance", advance)


# ------------------------------------------------------------------ creation
def still_channel():
    """open_channel on a level bed (slope 0) with the inflow at zero velocity: a pool at rest."""
    raw = copy.deepcopy(channel())
    raw["gravity"]["slope_deg"] = 0.0
    raw["open_boundaries"][0]["velocity"] = {"profile": "uniform", "value": [0.0, 0.0]}
    del raw["fluid"][0]["velocity"]
    return scene.resolve(raw)


@pytest.mark.full
def test_at_zero_inflow_velocity_nothing_is_created_and_nothing_crosses():
    sim = simulation.Simulation(still_channel())
    kinds = np.bincount(sim.kind, minlength=3)
    ids = np.sort(sim.id)
    assert kinds[INFLOW] == 40 and kinds[OUTFLOW] == 40
    status, _, steps = sim.advance(10.0, 400)
    assert steps == 400
    assert sim.created == 0 and sim.removed == 0 and sim.escaped == 0
    assert np.array_equal(np.bincount(sim.kind, minlength=3), kinds)
    assert np.array_equal(np.sort(sim.id), ids)
    assert sim.ledger[0] == 0.0 and sim.ledger[1] == 0.0
    assert np.abs(sim.u[sim.kind == INFLOW]).max() == 0.0          # the buffer is held at rest


def test_new_particles_are_placed_at_least_r0_over_2_from_every_particle_and_the_wall():
    """Chunks of 25 steps to t = 0.1 s; after each chunk (the refill is its last act) every
    particle created in it is at least r0/2 from every other particle and from the bed y = 0,
    in the inflow buffer, and has an id above every id that existed before."""
    sim = simulation.Simulation(channel())
    initial = set(sim.id.tolist())
    seen = set(initial)
    removed_ids = set()
    created = 0
    nearest = np.inf
    while sim.t < 0.1:
        before_next, before_ids = sim.next_id, set(sim.id.tolist())
        sim.advance(0.1, 25)
        ids = sim.id
        assert np.unique(ids).size == sim.n                            # no id twice at any time
        new = ids >= before_next
        assert set(ids[new].tolist()).isdisjoint(seen)                 # never an id used before
        assert set(ids[~new].tolist()) <= before_ids
        removed_ids |= before_ids - set(ids.tolist())
        assert removed_ids.isdisjoint(ids.tolist())
        seen |= set(ids[new].tolist())
        if not new.any():
            continue
        created += int(new.sum())
        px, py = sim.x[new], sim.y[new]
        d = np.hypot(px[:, None] - sim.x[None, :], py[:, None] - sim.y[None, :])
        d[np.arange(new.sum()), np.flatnonzero(new)] = np.inf          # not from itself
        nearest = min(nearest, d.min())
        assert d.min() >= 0.5 * R0 * (1 - 1e-9), d.min()
        assert py.min() >= 0.5 * R0 * (1 - 1e-9)
        assert np.all(sim.kind[new] == INFLOW)
        assert np.all((px < 0.0) & (px >= -4 * R0 * (1 + 1e-9)))
    assert created == sim.created > 0 and sim.removed > 0
    assert min(seen - initial) > max(initial)                         # created ids lie above all initial ones
    # stronger than r0/2, measured: the nearest neighbour of a new particle is r0 away (to
    # round-off, 0.9999999999999996 r0): the refill keeps the inflow a lattice
    assert nearest >= 0.99 * R0, nearest


def test_removal_keeps_every_other_particles_fields():
    """Spy on the buffers' update (removal, then refill) until one removes particles: every
    particle it keeps has all its persistent fields unchanged, bit for bit; the removed ones
    were outflow buffer particles past the buffer's end (x >= L + 4 r0)."""
    sim = simulation.Simulation(channel())
    update = sim.openings.update
    seen = []

    def spy():
        before = by_id(sim)
        update()
        after = by_id(sim)
        seen.append((before, after))
    sim.openings.update = spy
    while sim.removed == 0:
        sim.advance(1.0, 10)
    before, after = seen[-1]
    kept = np.isin(before["id"], after["id"])
    old = np.isin(after["id"], before["id"])
    assert (~kept).sum() == sim.removed
    for name in before:
        assert before[name][kept].tobytes() == after[name][old].tobytes(), name
    assert np.all(before["kind"][~kept] == OUTFLOW)
    assert np.all(before["x"][~kept] >= L + 4 * R0 * (1 - 1e-9))


# ------------------------------------------------------------------ mass balance
def test_mass_balance_is_exact_and_the_ledger_grows(tmp_path):
    """To t = 0.1 s, a snapshot every 0.01 s: initial + in - out = final to round-off in
    run.json and in every snapshot (fluid mass of the snapshot), particles were created,
    crossed and were removed, and mass_in, mass_out never decrease.  Measured: residual 0.0."""
    s = channel("time.end=0.1", "time.output_interval=0.01")
    record = simulation.run(s, tmp_path, progress=False)
    assert record["status"] == "finished"
    mb = json.loads((tmp_path / "run.json").read_text())["mass_balance"]
    assert abs(mb["residual"]) <= 1e-12 * mb["initial"]
    assert mb["inflow"] > 0 and mb["outflow"] > 0 and mb["created"] > 0 and mb["removed"] > 0
    assert mb["left_domain"] == 0
    snaps = [output.read_snapshot(p) for p in output.snapshots(tmp_path)]
    assert len(snaps) == 11
    m_in = np.array([ds.attrs["mass_in"] for ds in snaps])
    m_out = np.array([ds.attrs["mass_out"] for ds in snaps])
    assert m_in[0] == 0.0 and m_out[0] == 0.0
    assert np.all(np.diff(m_in) >= 0) and np.all(np.diff(m_out) >= 0)
    assert m_in[-1] == mb["inflow"] and m_out[-1] == mb["outflow"]
    for ds in snaps:
        fluid = float(ds.mass.values[ds.kind.values == FLUID].sum())
        a = ds.attrs
        assert abs(a["mass_initial"] + a["mass_in"] - a["mass_out"] - fluid) <= 1e-12 * a["mass_initial"]
    # about one particle row (10 particles) every 0.015 s crosses each line: q = 1.354 kg/s/m
    q = 1000.0 * G * math.sin(SLOPE) * H**3 / (3 * NU)
    assert mb["inflow"] == pytest.approx(q * 0.1, rel=0.1)


# ------------------------------------------------------------------ resume
def resume_case(tmp_path, monkeypatch, cap_everywhere):
    """Straight run to 0.1 s; a run interrupted at t ~ 0.03 s (the first chunk boundary past it) and
    resumed.  ``cap_everywhere``: the straight and resumed runs take the same 7-step chunks too."""
    s = channel("time.end=0.1", "time.output_interval=0.05")
    with monkeypatch.context() as m:
        if cap_everywhere:
            cap_chunks(m, 7)
        straight = simulation.run(s, tmp_path / "a", progress=False)
    with monkeypatch.context() as m:
        cap_chunks(m, 7, interrupt_at=0.03)
        broken = simulation.run(s, tmp_path / "b", progress=False)
    assert broken["status"] == "interrupted"
    cut = output.read_snapshot(output.snapshots(tmp_path / "b")[-1])
    assert cut.attrs["kind"] == "interrupt"
    assert cut.attrs["created"] > 0 and cut.attrs["removed"] > 0        # across an insertion and a removal
    with monkeypatch.context() as m:
        if cap_everywhere:
            cap_chunks(m, 7)
        resumed = simulation.run(s, tmp_path / "b", resume=True, progress=False)
    assert resumed["status"] == "finished" and resumed["steps"] == straight["steps"]
    a = output.read_snapshot(output.snapshots(tmp_path / "a")[-1])
    b = output.read_snapshot(output.snapshots(tmp_path / "b")[-1])
    assert a.attrs["time"] == b.attrs["time"] == pytest.approx(0.1)
    assert b.attrs["mass_in"] == a.attrs["mass_in"] and b.attrs["mass_out"] == a.attrs["mass_out"]
    a, b = a.sortby("id"), b.sortby("id")
    assert np.array_equal(a.id.values, b.id.values)
    for var in ("x", "y", "u", "v", "rho", "kind", "id"):
        assert np.array_equal(a[var].values, b[var].values), var
    assert resumed["mass_balance"] == straight["mass_balance"]


def test_resume_across_an_insertion_with_the_same_chunks_is_bit_for_bit(tmp_path, monkeypatch):
    """The snapshot is the whole state: with the same chunks of steps before and after the
    cut, the resumed run equals the uninterrupted one exactly."""
    resume_case(tmp_path, monkeypatch, cap_everywhere=True)


def test_resume_across_an_insertion_is_bit_for_bit(tmp_path, monkeypatch):
    """sph/simulation.py's docstring: resume reproduces an uninterrupted run exactly, however
    the run was chunked before the cut (here 7 steps per call, against the uninterrupted
    run's wall-time-sized chunks; a real Ctrl-C lands at an arbitrary chunk boundary)."""
    resume_case(tmp_path, monkeypatch, cap_everywhere=False)


def test_the_open_channel_does_not_depend_on_how_its_steps_are_chunked(monkeypatch):
    """run_loop sizes chunks by wall time, so the chunks are not reproducible: the state at
    t = 0.1 s (by id) must be the same for chunks of 7 steps and for run_loop's own."""
    states = []
    for cap in (None, 7):
        sim = simulation.Simulation(channel())
        with monkeypatch.context() as m:
            if cap:
                cap_chunks(m, cap)
            simulation.run_loop(sim, 0.1)
        states.append(by_id(sim))
    a, b = states
    assert np.array_equal(a["id"], b["id"])
    for name in a:
        assert np.array_equal(a[name], b[name]), name


# ------------------------------------------------------------------ SIGTERM
def sph_command():
    return str(Path(sys.executable).with_name("sph"))


ENV = {**os.environ, "NUMBA_NUM_THREADS": os.environ.get("NUMBA_NUM_THREADS", "1")}


def wait_for(predicate, seconds, what, poll=0.05):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(poll)
    raise AssertionError(f"waited {seconds} s for {what}")


def record_time(path):
    try:
        return json.loads(path.read_text())["time"]
    except (OSError, ValueError, KeyError):
        return None


@pytest.mark.full
def test_sigterm_writes_a_resumable_snapshot_and_run_json_follows_the_run(tmp_path):
    """``sph run`` of open_channel to 1.5 s (about 3 s of wall time here, a snapshot every
    0.1 s), killed by SIGTERM just after run.json was rewritten with a later time than at
    snapshot 1 (so between two snapshot writes): exit 130, status "interrupted", the newest
    snapshot an "interrupt" one at the recorded time; --resume finishes the run."""
    out = tmp_path / "run"
    args = [sph_command(), "run", "open_channel", "--out", str(out), "--quiet",
            "--set", f"particles.spacing={R0}", "--set", "time.end=1.5", "--set", "time.output_interval=0.1"]
    proc = subprocess.Popen(args, env=ENV, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    record = out / "run.json"
    try:
        wait_for(lambda: output.snapshot_path(out, 1).exists() or proc.poll() is not None, 120, "snapshot 1")
        assert proc.poll() is None, proc.communicate()
        t1 = wait_for(lambda: record_time(record), 10, "run.json")
        t2 = wait_for(lambda: (record_time(record) or 0) > t1 and record_time(record), 30, "run.json to grow",
                      poll=0.002)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert t2 > t1 > 0
    assert proc.returncode == 130, err
    saved = json.loads(record.read_text())
    assert saved["status"] == "interrupted" and "resume" in saved["message"]
    assert t2 <= saved["time"] < 1.5
    last = output.read_snapshot(output.snapshots(out)[-1])
    assert last.attrs["kind"] == "interrupt" and last.attrs["time"] == saved["time"]
    done = subprocess.run(args + ["--resume"], env=ENV, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    final = json.loads(record.read_text())
    assert final["status"] == "finished" and final["time"] == pytest.approx(1.5)
    assert abs(final["mass_balance"]["residual"]) <= 1e-12 * final["mass_balance"]["initial"]
    times = [output.read_snapshot(p).attrs["time"] for p in output.snapshots(out)]
    assert np.allclose(times, np.arange(16) * 0.1)


# A signal is delivered to Python between any two bytecodes, so a SIGTERM can arrive while
# xarray writes a snapshot.  This child runs ``sph run`` and delivers SIGTERM at one such
# moment, deterministically: just after xarray took its global netCDF lock.
SIGTERM_IN_A_WRITE = """
import os, pathlib, signal, sys
from xarray.backends import locks
from sph import cli
original, fired = locks.acquire, []
def acquire(lock, blocking=True):
    got = original(lock, blocking)
    if not fired and lock is locks.NETCDFC_LOCK and callable(signal.getsignal(signal.SIGTERM)):  # the run's handler
        fired.append(True)
        pathlib.Path(os.environ["SIGTERM_SENT"]).touch()
        signal.raise_signal(signal.SIGTERM)
    return got
locks.acquire = acquire
sys.exit(cli.main(sys.argv[1:]))
"""


@pytest.mark.full
def test_sigterm_during_a_snapshot_write_still_ends_interrupted_with_a_snapshot(tmp_path):
    """SIGTERM delivered while the snapshot at t = 0.05 s is being written: the run must still
    end within seconds with exit 130, an "interrupt" snapshot and status "interrupted".
    (fb0082c + the working tree: it hangs for ever; the interrupt snapshot's write waits
    on the lock the interrupted write still holds.)"""
    out = tmp_path / "run"
    args = [sys.executable, "-c", SIGTERM_IN_A_WRITE, "run", "open_channel", "--out", str(out), "--quiet",
            "--set", f"particles.spacing={R0}", "--set", "time.end=0.2", "--set", "time.output_interval=0.05"]
    sent = tmp_path / "sigterm_sent"
    proc = subprocess.Popen(args, env={**ENV, "SIGTERM_SENT": str(sent)}, cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_for(lambda: sent.exists() or proc.poll() is not None, 120, "the SIGTERM")   # start-up, compiling
        try:
            _, err = proc.communicate(timeout=15)
        except subprocess.TimeoutExpired:
            pytest.fail("the run hung after a SIGTERM that arrived during a snapshot write")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert sent.exists() and proc.returncode == 130, err
    assert json.loads((out / "run.json").read_text())["status"] == "interrupted"
    assert output.read_snapshot(output.snapshots(out)[-1]).attrs["kind"] == "interrupt"


@pytest.mark.full
def test_an_interrupt_during_a_scheduled_snapshot_loses_no_snapshot(tmp_path, monkeypatch):
    """Ctrl-C (or SIGTERM) while snapshot 1 (t = 0.05 s) is being written, then --resume:
    the run's snapshots are 0, 1, 2, 3, 4 at 0, 0.05, ... 0.2 s, none missing."""
    s = channel("time.end=0.2", "time.output_interval=0.05")
    write = output.write_snapshot

    def interrupted_write(path, fields, attrs, **options):
        if Path(path).name == "snap_000001.nc" and attrs["kind"] == "scheduled":
            raise KeyboardInterrupt
        write(path, fields, attrs, **options)
    with monkeypatch.context() as m:
        m.setattr(output, "write_snapshot", interrupted_write)
        assert simulation.run(s, tmp_path, progress=False)["status"] == "interrupted"
    assert simulation.run(s, tmp_path, resume=True, progress=False)["status"] == "finished"
    snaps = output.snapshots(tmp_path)
    assert [p.name for p in snaps] == [f"snap_{k:06d}.nc" for k in range(5)]
    assert np.allclose([output.read_snapshot(p).attrs["time"] for p in snaps], [0, 0.05, 0.1, 0.15, 0.2])


# ------------------------------------------------------------------ steady state
@pytest.mark.full
def test_open_channel_carries_the_half_poiseuille_profile_depth_and_flux():
    """open_channel at r0 = 2 mm (H/10) to t = 0.5 s (~4000 steps, ~1 s of wall time here).

    Measured (fb0082c and 39577aa alike): u at mid-length (0.04 < x < 0.06) 1.02 % relative L2
    from the analytic profile at 0.5 s (at most 1.03 %, mean 0.70 %, sampled every 5 ms over
    0.2-0.5 s); at 0.5 s the highest fluid particle
    + r0/2 within 0.55 % of H in every 1 cm of the channel (0.01996 ... 0.02011 m); mass
    flux (least-squares slope of the ledger sampled every 5 ms over 0.2-0.5 s) in 1.3602,
    out 1.3667 kg/s/m: 0.48 % apart, analytic q = rho g sin(theta) H^3/(3 nu) = 1.3541.
    The end points of the ledger alone differ by one particle's mass (0.98 %): at H/10 a
    particle (4 g per metre) is 1 % of the 0.41 kg that cross in 0.3 s, so the slope, not
    the end points, is compared.
    """
    s = channel("time.end=0.5")
    sim = simulation.Simulation(s)
    times, m_in, m_out, errors = [], [], [], []

    def probe(sim, t):
        times.append(t)
        m_in.append(sim.ledger[0])
        m_out.append(sim.ledger[1])
        mid = (sim.kind == FLUID) & (sim.x > 0.04) & (sim.x < 0.06)
        y, u = sim.y[mid], sim.u[mid]
        errors.append(np.sqrt(np.mean((u - analytic(y)) ** 2) / np.mean(analytic(y) ** 2)))
    loop = simulation.run_loop(sim, 0.5, [callbacks.Sampler(np.round(np.arange(0.2, 0.5 + 1e-9, 0.005), 6), probe)])
    assert loop.status == "finished" and times[-1] == pytest.approx(0.5)
    assert errors[-1] < 0.02 and max(errors) < 0.02, (errors[-1], max(errors))
    fluid = sim.kind == FLUID
    x, y = sim.x[fluid], sim.y[fluid]
    for lo in np.arange(0.0, L, 0.01):
        column = (x >= lo) & (x < lo + 0.01)
        assert column.sum() >= 30
        assert abs(y[column].max() + 0.5 * R0 - H) < 0.02 * H, (lo, y[column].max())
    q_in = np.polyfit(times, m_in, 1)[0]
    q_out = np.polyfit(times, m_out, 1)[0]
    q = 1000.0 * G * math.sin(SLOPE) * H**3 / (3 * NU)
    assert abs(q_in - q_out) < 0.01 * q, (q_in, q_out)
    assert q_in == pytest.approx(q, rel=0.02) and q_out == pytest.approx(q, rel=0.02)
    mb = sim.mass_balance()
    assert abs(mb["residual"]) <= 1e-12 * mb["initial"] and mb["left_domain"] == 0


def test_an_outflow_freezes_no_backflow():
    """A particle that crossed the outflow with its velocity turned back into the domain keeps
    only the tangential part (the normal part of the frozen velocity is clipped at zero); one
    moving out keeps its velocity whole."""
    from sph import open_boundaries, particles

    table = np.zeros((1, open_boundaries.COLUMNS))
    # outflow at x = 1 (normal +x, tangent +y), 0.1 wide, buffer 0.02 thick
    table[0, :12] = [particles.OUTFLOW, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.1, 0.02]
    n = 2
    kind = np.full(n, particles.FLUID)
    x, y = np.array([1.001, 1.001]), np.array([0.05, 0.05])
    u, v = np.array([-4.4, 3.0]), np.array([-48.0, -1.0])
    rho = np.array([1.02, 1000.0])
    u_b, v_b, rho_b = np.zeros(n), np.zeros(n), np.zeros(n)
    ledger = np.zeros(6)
    P = group(particles.Arrays, kind=kind, x=x, y=y, u=u, v=v, rho=rho, u_b=u_b, v_b=v_b, rho_b=rho_b,
               mass=np.ones(n), phase=np.array([1, 0]))
    open_boundaries.transfer(kind, P, None, table, ledger)
    assert kind.tolist() == [particles.OUTFLOW] * 2
    assert u_b.tolist() == [0.0, 3.0] and v_b.tolist() == [-48.0, -1.0]
    assert ledger[1] == 2.0


def _outflow_with_fluid_behind(zero_gradient):
    """An outflow at x = 1 (normal +x), 0.2 wide, buffer 0.04 thick; behind it a lattice of fluid
    (r0 = 0.01, h = 0.013) whose lower half is water at 1010 kg/m3, upper half air at 1.2; four buffer
    particles frozen at 900: water and air just past the line, water past the fluid's support (2h),
    and water in a second, frozen outflow beside the first."""
    from sph import open_boundaries, particles

    table = np.zeros((2, open_boundaries.COLUMNS))
    table[0, :12] = [particles.OUTFLOW, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.2, 0.04]
    table[0, open_boundaries.ZERO_GRADIENT_COLUMN] = float(zero_gradient)
    table[1, :12] = [particles.OUTFLOW, 1.0, 0.3, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.2, 0.04]
    r0 = 0.01
    gx, gy = np.meshgrid(1.0 - (np.arange(6) + 0.5) * r0, (np.arange(50) + 0.5) * r0, indexing="ij")
    x = np.concatenate([gx.ravel(), [1.005, 1.005, 1.035, 1.005]])
    y = np.concatenate([gy.ravel(), [0.055, 0.155, 0.055, 0.355]])
    fluid = gx.size
    phase = np.concatenate([(gy.ravel() > 0.1).astype(np.int64), [0, 1, 0, 0]])
    kind = np.concatenate([np.full(fluid, particles.FLUID), np.full(4, particles.OUTFLOW)])
    rho = np.where(phase == 1, 1.2, 1010.0)
    rho[fluid:] = 900.0
    mass = rho * r0 * r0
    rho_b = rho.copy()
    n = x.size
    # one link cell holding every particle: the candidate range is all of them
    cell, first = np.zeros(n, np.int64), np.array([0, 1])
    rlo, rhi, shift = np.array([0]), np.array([n]), np.zeros((1, 3))
    P = group(particles.Arrays, kind=kind, x=x, y=y, rho=rho, rho_b=rho_b, mass=mass, phase=phase)
    C = group(integrators.Constants, h=1.3 * r0, sigma_d=15.0 / (7.0 * math.pi))
    open_boundaries.outflow_density(table, P, None, forces.Links(cell, first, rlo, rhi, shift), C)
    return rho_b[fluid:]


def test_a_zero_gradient_outflow_takes_its_density_from_the_fluid_of_its_phase():
    """density: zero_gradient: a buffer particle within the support of fluid of its phase gets that
    fluid's Shepard density (uniform here, so exactly it: water 1010, air 1.2, the other phase not
    mixed in); one beyond the fluid's support, and one in a frozen outflow, keep their 900; with the
    opening frozen nothing changes."""
    water, air, deep, other = _outflow_with_fluid_behind(True)
    assert water == pytest.approx(1010.0, rel=1e-12)
    assert air == pytest.approx(1.2, rel=1e-12)
    assert deep == 900.0 and other == 900.0
    assert _outflow_with_fluid_behind(False).tolist() == [900.0] * 4


def test_the_outflow_density_option_is_checked_per_type():
    with pytest.raises(scene.SceneError, match=r"open_boundaries\.1\.density = 'rest'.*frozen or zero_gradient"):
        channel("open_boundaries.1.density=rest")
    with pytest.raises(scene.SceneError, match=r"open_boundaries\.0\.density = 'frozen'.*hydrostatic or rest"):
        channel("open_boundaries.0.density=frozen")
    assert channel()["open_boundaries"][1]["density"] == "frozen"


@pytest.mark.full
def test_the_open_channel_with_a_zero_gradient_outflow_keeps_its_buffer_at_the_fluid_density(tmp_path):
    """The option reaches the step: to t = 0.05 s with ``density: zero_gradient`` every outflow
    buffer particle well inside the fluid's support (volume sum > 0.2) holds the Shepard density of
    the fluid around it (taken here from the snapshot, one step's change apart; measured: within
    0.0012 kg/m3, against the hydrostatic 6 kg/m3 over the depth), the mass balance stays exact;
    frozen, the buffer keeps what it crossed with (measured: 0.67 kg/m3 off the same average)."""
    def buffer_and_shepard(ds, h):
        x, y, rho, m = ds.x.values, ds.y.values, ds.rho.values, ds.mass.values
        fluid = ds.kind.values == FLUID
        out, ref = [], []
        for i in np.flatnonzero(ds.kind.values == OUTFLOW):
            q = np.hypot(x[fluid] - x[i], y[fluid] - y[i]) / h
            w = np.where(q < 1, (2 - q) ** 3 - 4 * (1 - q) ** 3, np.where(q < 2, (2 - q) ** 3, 0.0))
            support = (m[fluid] / rho[fluid] * w).sum() * 10.0 / (7.0 * math.pi * h * h) / 4.0
            if support > 0.2 and x[i] - L > 0.01 * R0:   # the solver's threshold 0.1; not this step's crossers
                out.append(rho[i])
                ref.append((m[fluid] * w).sum() / (m[fluid] / rho[fluid] * w).sum())
        return np.array(out), np.array(ref)

    h = 1.3 * R0
    runs = {}
    for mode in ("zero_gradient", "frozen"):
        s = channel("time.end=0.05", "time.output_interval=0.05", f"open_boundaries.1.density={mode}")
        record = simulation.run(s, tmp_path / mode, progress=False)
        assert record["status"] == "finished"
        mb = record["mass_balance"]
        assert abs(mb["residual"]) <= 1e-12 * mb["initial"]
        runs[mode] = buffer_and_shepard(output.read_snapshot(output.snapshots(tmp_path / mode)[-1]), h)
    out, ref = runs["zero_gradient"]
    assert out.size >= 5
    assert np.max(np.abs(out - ref)) < 0.05
    frozen, frozen_ref = runs["frozen"]
    assert np.max(np.abs(frozen - frozen_ref)) > 0.05
