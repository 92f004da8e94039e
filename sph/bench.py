"""``sph bench``: the cost of one full step on a fixed, documented scene.

The scene: a block of water on a cubic (3D) or square (2D) lattice, about
``particles`` particles, h = 1.3 r0 (the paper's ratio), periodic on every
axis, no gravity, a random velocity of 1 % of c0 so that every term has
work to do.  Each optional term is then switched on alone, and its step time
reported:

- ``les``: Smagorinsky on (adds the velocity-gradient pass);
- ``wall_model``: y no longer periodic, walls at both y faces, the paper's
  wall layer (per-particle geometry, wall law, the gradient pass for the
  particles in the layer);
- ``two_phase``: the upper half of the block is air (rho_0 / 20).

A pair interaction is an ordered pair (i, j) with |r_ij| < 2h visited in a
neighbour pass; a step counts every pass it makes.  Timings exclude the
first (compiling) call.
"""
from __future__ import annotations

import time

import numba
import numpy as np

from . import scene as scene_mod
from .simulation import Simulation, versions


def bench_scene(dim: int, particles: int, variant: str = "base") -> dict:
    n = max(4, int(round(particles ** (1.0 / dim))))
    r0 = 1.0 / n
    hi = [1.0] * dim
    raw = {
        "name": f"bench_{variant}",
        "dimension": dim,
        "domain": {"lo": [0.0] * dim, "hi": hi, "periodic": [True] * dim},
        "particles": {"spacing": r0, "h_over_spacing": 1.3},
        "phases": {"water": {"rho0": 1000.0, "mu": 1e-3, "c0": 10.0}},
        "fluid": [{"phase": "water", "lo": [0.0] * dim, "hi": hi}],
        "gravity": {"magnitude": 0.0},
        "walls": {"treatment": "wall_layer", "geometry": []},
        "time": {"end": 1.0, "output_interval": 1.0},
    }
    if variant == "les":
        raw["physics"] = {"les": {"model": "smagorinsky", "C_S": 0.01}}
    elif variant == "wall_model":
        raw["domain"]["periodic"][1] = False
        lo_pt, hi_pt = [0.0] * dim, [0.0] * dim
        hi_pt[1] = 1.0
        up, down = [0.0] * dim, [0.0] * dim
        up[1], down[1] = 1.0, -1.0
        raw["walls"]["geometry"] = [{"type": "plane", "point": lo_pt, "normal": up},
                                    {"type": "plane", "point": hi_pt, "normal": down}]
    elif variant == "two_phase":
        raw["phases"]["air"] = {"rho0": 50.0, "mu": 1e-5, "c0": 10.0}
        top = [0.0] * dim
        top[1] = 0.5
        mid = list(hi)
        mid[1] = 0.5
        raw["fluid"] = [{"phase": "water", "lo": [0.0] * dim, "hi": mid},
                        {"phase": "air", "lo": top, "hi": hi}]
    elif variant != "base":
        raise ValueError(f"unknown bench variant {variant!r}")
    return scene_mod.resolve(raw, origin="bench")


def time_variant(dim: int, particles: int, steps: int, variant: str) -> dict:
    sim = Simulation(bench_scene(dim, particles, variant))
    rng = np.random.default_rng(1)
    for comp in (sim.u, sim.v, sim.w):
        if comp is not None:
            comp[:] = 0.1 * rng.standard_normal(sim.n)
    status, _, _ = sim.advance(1e9, 1)  # compile or load from cache, first sort
    sim.pairs[:] = 0
    t0 = time.perf_counter()
    status, bad, done = sim.advance(1e9, steps)
    wall = time.perf_counter() - t0
    if done != steps:
        raise RuntimeError(f"bench variant {variant!r} stopped early: {sim.failure_message(status, bad)}")
    pairs = int(sim.pairs.sum())
    return {
        "particles": sim.n,
        "step_time_s": wall / steps,
        "pair_interactions_per_step": pairs / steps,
        "pair_interactions_per_second": pairs / wall,
        "particle_steps_per_second": sim.n * steps / wall,
    }


def run_bench(dim: int = 3, particles: int = 100_000, steps: int = 10,
              variants=("base", "les", "wall_model", "two_phase")) -> dict:
    results = {v: time_variant(dim, particles, steps, v) for v in variants}
    base = results["base"]
    # the base step makes one neighbour pass (momentum + continuity)
    return {
        "scene": f"periodic {dim}D lattice block, h = 1.3 r0, no gravity, random velocity 0.1 m/s, c0 = 10 m/s",
        "dimension": dim,
        "particles": base["particles"],
        "neighbours_per_particle": base["pair_interactions_per_step"] / base["particles"],
        "steps": steps,
        "pair_interactions_per_second": base["pair_interactions_per_second"],
        "particle_steps_per_second": base["particle_steps_per_second"],
        "step_time_s": base["step_time_s"],
        "threads": numba.get_num_threads(),
        "versions": versions(),
        "optional_terms": {
            v: {"step_time_s": r["step_time_s"], "relative_to_base": r["step_time_s"] / base["step_time_s"],
                "pair_interactions_per_second": r["pair_interactions_per_second"]}
            for v, r in results.items() if v != "base"
        },
    }
