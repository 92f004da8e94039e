"""The dam break's surge front, in-process: run a scene with probes and score its front.

Shared by the wall-treatment study and its page (``validation.benchmarks.dam_break``),
the stability table (``dam_break_stability``) and the gate study (``dam_break_gate``):

- ``run_case``: a built-in scene run in this process, its front, column height
  and mass every ``every`` s, its particles at chosen times;
- ``front_errors``: a front Z(T) against the band of the two digitisations of
  Koshizuka et al. (1995) up to T = 2.7 (``experiment_band``), in the
  scaling T = t sqrt(2g/L), Z = x/L (``scaling``).

The front is the largest x of water particles within ``FRONT_BAND`` of the
lowest water particle (the toe on the floor, not a droplet above it), as in
``validation.gridding.particle_series``.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

L = 0.146            # column width (m), Koshizuka et al. (1995)
G = 9.81
FRONT_BAND = 0.02    # m above the lowest water particle: the toe (as the workflow config's front_band)
T_MAX = 2.7          # compare up to T = 2.7, where the experiment reaches Z = 3
REFERENCE = Path(__file__).resolve().parents[1] / "reference_data" / "dam_break"


def scaling(L=L, g=G):
    """(factor t -> T, factor x -> Z): T = t sqrt(2g/L), Z = x/L."""
    return math.sqrt(2.0 * g / L), 1.0 / L


def read_table(path: Path) -> np.ndarray:
    """A digitised curve's columns: a .csv with one header line, else whitespace columns with # comments."""
    if path.suffix == ".csv":
        return np.genfromtxt(path, delimiter=",", skip_header=1)
    return np.genfromtxt(path, comments="#")


def experiment_band(reference=REFERENCE):
    """(T, Z_lo, Z_hi) at the digitisation-a times: the band of the two digitisations."""
    a = read_table(Path(reference) / "koshizuka_1995_surge_front_digitised_a.csv")
    b = read_table(Path(reference) / "koshizuka_1995_surge_front_digitised_b.dat")
    T = a[:, 0]
    zb = np.interp(T, b[:, 0], b[:, 1])
    return T, np.minimum(a[:, 1], zb), np.maximum(a[:, 1], zb)


def front_errors(t, x_front, reference=REFERENCE, T_max=T_MAX) -> dict:
    """Front Z(T) against the band at the experiment's times 0 < T <= T_max.

    ``excess``: how far Z lies outside the band (0 inside), in units of L;
    ``rel``: (Z - band middle) / band middle.  Also T where Z first reaches 3
    (experiment: 2.70).
    """
    tf, lf = scaling()
    T, Z = np.asarray(t) * tf, np.asarray(x_front) * lf
    Te, lo, hi = experiment_band(reference)
    sel = (Te > 0) & (Te <= T_max + 0.01) & (Te <= T.max())  # the experiment reaches Z = 3 at T = 2.701
    Zs = np.interp(Te[sel], T, Z)
    excess = np.maximum(np.maximum(Zs - hi[sel], lo[sel] - Zs), 0.0)
    mid = 0.5 * (lo[sel] + hi[sel])
    rel = (Zs - mid) / mid
    above = np.nonzero(Z >= 3.0)[0]
    T3 = float(np.interp(3.0, Z[above[0] - 1:above[0] + 1], T[above[0] - 1:above[0] + 1])) if len(above) and above[0] > 0 else float("nan")
    return {
        "T": Te[sel].tolist(), "Z_sph": Zs.tolist(), "Z_lo": lo[sel].tolist(), "Z_hi": hi[sel].tolist(),
        "max_excess_over_L": float(excess.max()) if excess.size else float("nan"),
        "rms_excess_over_L": float(np.sqrt(np.mean(excess**2))) if excess.size else float("nan"),
        "max_rel_error": float(rel[np.argmax(np.abs(rel))]) if rel.size else float("nan"),
        "rms_rel_error": float(np.sqrt(np.mean(rel**2))) if rel.size else float("nan"),
        "inside_band": bool(excess.size and excess.max() == 0.0),
        "T_at_Z3": T3, "T_at_Z3_experiment": 2.70,
    }


def run_case(name: str, overrides=(), t_end=1.0, every=0.02, keep=(), log=print, max_wall=None) -> dict:
    """Run a scene in-process; the front, column height and mass every ``every`` s, particles at ``keep``.

    ``max_wall``: stop after this many seconds of wall time (status "too_slow",
    with the time step reached), so that a run whose time step shrinks cannot
    hold up the workflow.
    """
    from sph import callbacks, scene, simulation

    sim = simulation.Simulation(scene.load(name, list(overrides)))
    # every particle's own mass, by identifier: a float sum would change with the order the sort leaves
    n0, m0 = sim.n, sim.mass[np.argsort(sim.pid)].copy()
    times = np.round(np.arange(every, t_end + 1e-9, every), 10)
    keep = {round(t, 10) for t in keep}
    rows, snaps = [(0.0, L, 2 * L)], {}

    def probe(sim, t):
        water = sim.phase == 0
        x, y = sim.x[water], sim.y[water]
        toe = y <= y.min() + FRONT_BAND
        near = x <= sim.r0
        rows.append((sim.t, float(x[toe].max()), float(y[near].max()) if near.any() else float("nan")))
        if round(float(t), 10) in keep:
            snaps[round(float(t), 10)] = {"x": sim.x.copy(), "y": sim.y.copy(), "phase": sim.phase.copy()}

    attached = [callbacks.Sampler(times, probe)]
    if max_wall is not None:
        attached.append(callbacks.WallTimeCap(max_wall))
    t0 = time.perf_counter()
    loop = simulation.run_loop(sim, float(times[-1]), attached)
    if loop.status == "interrupted":
        raise KeyboardInterrupt(loop.message)   # a study or table stops as a whole
    status = {"finished": "stable"}.get(loop.status, loop.status)
    message = f"stable to {t_end:g} s" if status == "stable" else loop.message
    wall = time.perf_counter() - t0
    arr = np.array(rows)
    out = {
        "scene": name, "overrides": list(overrides), "status": status, "message": message,
        "t_reached": float(sim.t), "steps": int(sim.step), "particles": int(sim.n),
        "wall_time_s": wall, "cost_us_per_particle_step": 1e6 * wall / max(sim.step * sim.n, 1),
        "mass_exact": bool(sim.n == n0 and np.array_equal(sim.mass[np.argsort(sim.pid)], m0)),
        "t": arr[:, 0], "front_x": arr[:, 1], "column_height": arr[:, 2], "snapshots": snaps,
        "phases": list(sim.phases), "spacing": float(sim.r0),
    }
    log(f"{name} {' '.join(overrides)}: {message} ({wall:.0f} s wall, {sim.step} steps, {sim.n} particles)")
    return out
