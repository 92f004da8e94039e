"""Three steps of a built-in scene as shipped, and what they leave behind.

Shared by the two tiers' every-scene tests: the fast tier runs it in a child
process with ``NUMBA_DISABLE_JIT=1`` (the same source interpreted by Python,
so no scene pays for compiling a kernel set of its own), the full tier in its
own process with the kernels compiled.  ``python tests/step_scene.py NAME``
prints the result as JSON.
"""
import json
import sys

import numpy as np

# the fields the step's passes write: each must hold what they wrote, not its fill (a parallel
# loop whose writes Numba dropped leaves the fill: sph/forces.py, "Numba's parallel loops")
WRITTEN = ("pairs", "drho", "listed", "nu_t", "layer_depth", "visc_c", "div_t", "apx", "apy", "gcx", "gmx",
           "rn", "signed")


def step_three(name):
    """Status, steps taken, whether velocity and density stay finite, and the written fields that
    still hold their fill, after three steps of the built-in scene ``name``."""
    from sph import integrators, particles, scene, simulation

    sim = simulation.Simulation(scene.load(name))
    status, bad, steps = sim.advance(1.0, 3)
    unwritten = [f for f in WRITTEN if (values := sim.state.get(f)) is not None
                 and not np.any(values != particles.BY_NAME[f].fill)]
    return {"running": status == integrators.RUNNING, "steps": int(steps),
            "failure": None if status == integrators.RUNNING else sim.failure_message(status, bad),
            "finite": bool(np.all(np.isfinite(sim.u)) and np.all(np.isfinite(sim.rho))),
            "unwritten": unwritten}


if __name__ == "__main__":
    print(json.dumps(step_three(sys.argv[1])))
