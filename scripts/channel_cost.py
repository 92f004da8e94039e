"""The turbulent channel's cost per H/u* at a few resolutions, for the neighbour passes given.

    NUMBA_NUM_THREADS=2 .venv/bin/python scripts/channel_cost.py [--steps 20] [--pairs half gather] [--per-h 10 14 28]
                                                                 [--passes]

Per resolution and pass: the scene as built in at spacing H/n, two steps to compile or load the
kernels and sort, then ``--steps`` timed steps; the cost per H/u* is the timed wall time per step
times the steps one H/u* takes at the mean time step of the timed ones (the first steps'
dt is the run's: the CFL limit of the initial log law, c0 fixed).  One JSON line per run.
``--passes`` adds the minimum over 9 calls of one step, the continuity pass and the momentum
pass alone (on a shared machine the minimum is the stable measure; medians vary by tens of
percent between processes).
"""
import argparse
import json
import time

import numba
import numpy as np

from sph import forces, half_pairs, integrators, scene, simulation

H, U_STAR = 0.1, 0.008          # sph/scenes/turbulent_channel.yaml: H/u* = 12.5 s


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--pairs", nargs="+", default=["half", "gather"])
    ap.add_argument("--per-h", nargs="+", type=int, default=[10, 14, 28])
    ap.add_argument("--passes", action="store_true", help="also time one step and each pass alone")
    args = ap.parse_args()
    for per_h in args.per_h:
        for pairs in args.pairs:
            sim = simulation.Simulation(scene.load("turbulent_channel", [f"particles.spacing={H / per_h!r}",
                                                                         f"numerics.pairs={pairs}"]))
            sim.advance(1e9, 2)
            t0, wall0 = sim.t, time.perf_counter()
            status, bad, done = sim.advance(1e9, args.steps)
            wall = time.perf_counter() - wall0
            dt = (sim.t - t0) / done
            step = wall / done
            print(json.dumps({"per_H": per_h, "pairs": pairs, "particles": sim.n, "threads": numba.get_num_threads(),
                              "steps": done, "status": status, "step_s": step, "dt_s": dt,
                              "steps_per_H_over_u_star": H / U_STAR / dt,
                              "wall_s_per_H_over_u_star": H / U_STAR / dt * step,
                              **(_passes(sim, pairs) if args.passes else {})}), flush=True)


def _least(f, *a, calls=9) -> float:
    best = np.inf
    for _ in range(calls):
        t0 = time.perf_counter()
        f(*a)
        best = min(best, time.perf_counter() - t0)
    return best


def _passes(sim, pairs: str) -> dict:
    """Seconds (min of 9) of one step, the continuity pass and the momentum pass, at the state."""
    P, C, W = sim.state.arrays(), sim.constants, sim.walls
    NL = sim._neighbour_list()
    T = integrators.terms(P, C)
    L, _ = integrators.rates_density(P, C, T, W, sim.grid.group(), NL)
    cont, mom = ((half_pairs.continuity, half_pairs.momentum) if pairs == "half"
                 else (forces.continuity_gradient, forces.momentum))
    return {"step_min_s": _least(sim.advance, 1e9, 1),
            "continuity_min_s": _least(cont, P, P.z, L, C, NL, C.volume_form, C.diffusion, T.les, T.wall, T.layer,
                                       T.visc, T.gradc, T.mirror),
            "momentum_min_s": _least(mom, P, P.z, L, C, NL, C.av_alpha, C.interface_form, P.apx)}


if __name__ == "__main__":
    main()
