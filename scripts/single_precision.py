"""Single precision as a study: what float32 storage of the state would cost in accuracy.

    .venv/bin/python scripts/single_precision.py laminar_channel|dam_break [--mode f64 f32 f32_relative]

Each step in float64 as the solver takes it, then the state rounded to what float32 storage
would keep (issue 24 item 4): ``f32`` rounds positions, velocities and the density to float32
as they are; ``f32_relative`` stores the positions relative to their link cell's corner, the
velocities, and the density as its deviation from rho0, each as float32 (the layout the issue
proposes).  The arithmetic stays float64 here: the rounding of the stored state is the part of
single precision that accumulates from step to step; a float32 pair sum adds an error of the
same order, eps32 ~ 6e-8 relative per operation, over ~40 pairs.  The speed side is measured
with the C reference built in float (``../shared/tools/cref``, see docs/findings/solver.md).

Per mode one JSON line: the benchmark's measure (laminar channel: the relative L2 error of u
against the analytic profile at the end; dam break: the water front x/L at the output times)
and, against the float64 run, the largest difference in it.
"""
import argparse
import json
import numpy as np

from sph import integrators, scene, simulation
from validation import metrics

FIELDS_VELOCITY = ("u", "v", "w")


def _round(sim, mode: str) -> None:
    """The state rounded in place to what ``mode``'s float32 storage keeps."""
    if mode == "f64":
        return
    st = sim.state
    dims = ("x", "y", "z")[:sim.grid.dim]
    for a, name in enumerate(dims):
        x = st.get(name)
        if mode == "f32":
            x[:] = x.astype(np.float32)
        else:                                       # relative to the link cell's corner
            lo, width = sim.grid.lo[a], sim.grid.width[a]
            corner = lo + np.floor((x - lo) / width) * width
            x[:] = corner + (x - corner).astype(np.float32)
    for name in FIELDS_VELOCITY[:sim.grid.dim]:
        v = st.get(name)
        v[:] = v.astype(np.float32)
    rho = st.get("rho")
    if mode == "f32":
        rho[:] = rho.astype(np.float32)
    else:
        rho0 = sim.constants.phase_rho0[st.get("phase")]
        rho[:] = rho0 + (rho - rho0).astype(np.float32)


def laminar(mode: str) -> dict:
    sc = scene.load("laminar_channel")
    sim = simulation.Simulation(sc)
    steps = _run(sim, mode, sc["time"]["end"])
    water = sc["phases"]["water"]
    nu = water["mu"] / water["rho0"]
    depth = 0.02
    inner = (sim.y > 0.1 * depth) & (sim.y < 0.9 * depth)
    ref = metrics.laminar_open_channel_u(sim.y[inner], depth, nu)
    err = float(np.sqrt(np.mean((sim.u[inner] - ref) ** 2) / np.mean(ref ** 2)))
    return {"benchmark": "laminar_channel", "mode": mode, "steps": steps, "u_rel_l2": err}


def dam_break(mode: str) -> dict:
    sc = scene.load("dam_break")
    sim = simulation.Simulation(sc)
    L = 0.146
    fronts, steps = [], 0
    for k in range(1, 11):
        steps += _run(sim, mode, 0.05 * k)
        fronts.append(float(sim.x.max() / L))
    return {"benchmark": "dam_break", "mode": mode, "steps": steps, "front_over_L": fronts}


def _run(sim, mode: str, t_end: float) -> int:
    steps = 0
    while sim.t < t_end * (1 - 1e-12):
        status, bad, done = sim.advance(t_end, 1)
        steps += done
        if status not in (integrators.RUNNING, integrators.REACHED):
            raise RuntimeError(sim.failure_message(status, bad))
        _round(sim, mode)
    return steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("benchmark", choices=["laminar_channel", "dam_break"])
    ap.add_argument("--mode", nargs="+", default=["f64", "f32", "f32_relative"])
    args = ap.parse_args()
    runs = [(laminar if args.benchmark == "laminar_channel" else dam_break)(m) for m in args.mode]
    base = runs[0]
    for r in runs:
        out = dict(r)
        if args.benchmark == "laminar_channel":
            out["u_rel_l2_change"] = r["u_rel_l2"] - base["u_rel_l2"]
        else:
            out["front_max_change"] = float(np.max(np.abs(np.array(r["front_over_L"]) - base["front_over_L"])))
        print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main()
