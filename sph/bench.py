"""``sph bench``: the cost of one full step on a fixed, documented scene.

The scene: a block of water on a cubic (3D) or square (2D) lattice, about
``particles`` particles, h = 1.3 r0 (the paper's ratio), periodic on every
axis, no gravity, a random velocity of 1 % of c0 so that every term has
work to do.  Each optional term is then switched on alone, and its step time
reported:

- ``les``: Smagorinsky on (adds the velocity-gradient pass);
- ``viscous_local``: the local viscous correction (the velocity gradient and a
  second visit of the listed neighbours, ``sph/viscosity.py``);
- ``wall_model``: y no longer periodic, walls at both y faces, the paper's
  wall layer (per-particle geometry, wall law, the gradient pass for the
  particles in the layer);
- ``two_phase``: the upper half of the block is air (rho_0 / 20), with what the
  two-phase scenes use for a density ratio (sph/scenes/dam_break_obstacle_air.yaml):
  the Colagrossi-Landrini pressure term (``physics.pressure_gradient: interface``)
  and c0_air = u_max sqrt(ratio / eps) = 20 m/s, u_max = c0 / 10, eps = 5 %, which
  compresses the air by at most eps (with the pressure term of (8) the air leaves
  its density band within a few dozen steps);
- ``shifting``: particle shifting (``physics.shifting``, ``sph/shifting.py``): the
  concentration gradient in the continuity pass and the shift after the step.
- ``rkgc``: the reverse kernel-gradient corrected pressure term
  (``physics.pressure_gradient: rkgc``, ``sph/forces.py``): the correction
  matrices' gather pass and the pair vector in the momentum pass.

The lattice has at least MIN_PER_AXIS particles along each axis, so that the
periodic box is longer than twice the kernel support and each phase's layer
thicker than it; fewer are refused.

A pair interaction is an ordered pair (i, j) with |r_ij| < 2h visited in a
neighbour pass; a step counts every pass it makes.  Timings exclude the
first (compiling) call.
"""
from __future__ import annotations

import math
import time

import numba
import numpy as np

from . import scene as scene_mod
from .simulation import Simulation, versions


# The bench's water: c0 = 10 m/s; u_max = c0 / 10 as the scenes take it (c0 = 10 u_max),
# above the random speeds of 0.1 m/s rms (below 0.5 m/s)
C0 = 10.0
U_MAX = C0 / 10.0
AIR_RATIO = 20.0   # rho_water / rho_air, the paper's
EPS_AIR = 0.05     # the air's largest compression, as in validation/benchmarks/dam_break_stability.py
# 2h = 2.6 r0 at h = 1.3 r0: with 6 rows the unit box is 2.3 supports long and each half
# (water, air) is 3 rows, more than one support
MIN_PER_AXIS = 6


class BenchError(RuntimeError):
    """A bench variant that did not run its steps; the message is one line."""


def lattice_size(dim: int, particles: int) -> int:
    """Particles per axis of the bench lattice for about ``particles`` particles."""
    if particles < MIN_PER_AXIS ** dim:
        raise ValueError(f"--particles {particles}: the {dim}D bench needs at least {MIN_PER_AXIS ** dim} "
                         f"({MIN_PER_AXIS} per axis, the periodic box longer than twice the kernel support)")
    return int(round(particles ** (1.0 / dim)))


VARIANTS = ("base", "les", "viscous_local", "wall_model", "two_phase", "shifting", "rkgc")


def bench_scene(dim: int, particles: int, variant: str = "base", pairs: str = "half",
                kernel_name: str = "cubic_spline", h_over_spacing: float = 1.3) -> dict:
    n = lattice_size(dim, particles)
    r0 = 1.0 / n
    hi = [1.0] * dim
    raw = {
        "name": f"bench_{variant}",
        "dimension": dim,
        "domain": {"lo": [0.0] * dim, "hi": hi, "periodic": [True] * dim},
        "particles": {"spacing": r0, "h_over_spacing": h_over_spacing, "kernel": kernel_name},
        "phases": {"water": {"rho0": 1000.0, "mu": 1e-3, "c0": C0}},
        "fluid": [{"phase": "water", "lo": [0.0] * dim, "hi": hi}],
        "gravity": {"magnitude": 0.0},
        "walls": {"treatment": "wall_layer", "geometry": []},
        "time": {"end": 1.0, "output_interval": 1.0},
        "numerics": {"pairs": pairs},
    }
    if variant == "les":
        raw["physics"] = {"les": {"model": "smagorinsky", "C_S": 0.01}}
    elif variant == "viscous_local":   # physics.lattice_correction: local (sph/viscosity.py)
        raw["physics"] = {"lattice_correction": "local"}
    elif variant == "wall_model":
        raw["domain"]["periodic"][1] = False
        lo_pt, hi_pt = [0.0] * dim, [0.0] * dim
        hi_pt[1] = 1.0
        up, down = [0.0] * dim, [0.0] * dim
        up[1], down[1] = 1.0, -1.0
        raw["walls"]["geometry"] = [{"type": "plane", "point": lo_pt, "normal": up},
                                    {"type": "plane", "point": hi_pt, "normal": down}]
    elif variant == "two_phase":
        c0_air = U_MAX * math.sqrt(AIR_RATIO / EPS_AIR)
        raw["phases"]["air"] = {"rho0": 1000.0 / AIR_RATIO, "mu": 1e-5, "c0": c0_air}
        raw["physics"] = {"pressure_gradient": "interface"}
        # split on a lattice row, so that the block has the base's n^d particles (halves of
        # 31.5 rows each rounded to 32, one row more than the base)
        top = [0.0] * dim
        top[1] = (n // 2) * r0
        mid = list(hi)
        mid[1] = top[1]
        raw["fluid"] = [{"phase": "water", "lo": [0.0] * dim, "hi": mid},
                        {"phase": "air", "lo": top, "hi": hi}]
    elif variant == "shifting":
        raw["physics"] = {"shifting": {}}
    elif variant == "rkgc":
        raw["physics"] = {"pressure_gradient": "rkgc"}
    elif variant != "base":
        raise ValueError(f"unknown bench variant {variant!r}")
    return scene_mod.resolve(raw, origin="bench")


def time_variant(dim: int, particles: int, steps: int, variant: str, pairs: str = "half",
                 kernel_name: str = "cubic_spline", h_over_spacing: float = 1.3) -> dict:
    sim = Simulation(bench_scene(dim, particles, variant, pairs, kernel_name, h_over_spacing))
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
        raise BenchError(f"bench variant {variant!r} stopped early: {sim.failure_message(status, bad)}")
    pairs = int(sim.pairs.sum())
    return {
        "particles": sim.n,
        "step_time_s": wall / steps,
        "pair_interactions_per_step": pairs / steps,
        "pair_interactions_per_second": pairs / wall,
        "particle_steps_per_second": sim.n * steps / wall,
    }


def run_bench(dim: int = 3, particles: int = 100_000, steps: int = 10, variants=None, pairs: str = "half",
              kernel_name: str = "cubic_spline", h_over_spacing: float = 1.3) -> dict:
    """The base step and each of ``variants`` (default: every one of ``VARIANTS``; the base is
    always timed, the variants are reported relative to it); ``pairs``: ``numerics.pairs``;
    ``kernel_name`` and ``h_over_spacing``: ``particles.kernel`` and ``particles.h_over_spacing``
    (a wider kernel has more neighbours per particle: the cost of the kernel choice)."""
    if steps < 1:
        raise ValueError(f"--steps {steps}: at least 1")
    variants = VARIANTS if variants is None else ("base",) + tuple(v for v in variants if v != "base")
    for v in variants:
        if v not in VARIANTS:
            raise ValueError(f"--variant {v!r}: one of {', '.join(VARIANTS)}")
    lattice_size(dim, particles)  # refuse a too small lattice before compiling anything
    results = {v: time_variant(dim, particles, steps, v, pairs, kernel_name, h_over_spacing) for v in variants}
    base = results["base"]
    # the base step makes one neighbour pass (momentum + continuity)
    return {
        "scene": f"periodic {dim}D lattice block, h = {h_over_spacing:g} r0, {kernel_name}, no gravity, "
                 f"random velocity 0.1 m/s, c0 = 10 m/s",
        "kernel": kernel_name,
        "h_over_spacing": h_over_spacing,
        "dimension": dim,
        "particles": base["particles"],
        "neighbours_per_particle": base["pair_interactions_per_step"] / base["particles"],
        "steps": steps,
        "pair_interactions_per_second": base["pair_interactions_per_second"],
        "particle_steps_per_second": base["particle_steps_per_second"],
        "step_time_s": base["step_time_s"],
        "threads": numba.get_num_threads(),
        "pairs": pairs,
        "versions": versions(),
        "optional_terms": {
            v: {"step_time_s": r["step_time_s"], "relative_to_base": r["step_time_s"] / base["step_time_s"],
                "pair_interactions_per_second": r["pair_interactions_per_second"]}
            for v, r in results.items() if v != "base"
        },
    }
