"""Do two versions of the solver step alike?  Run scenes and option sets N steps, save each state,
compare two saved sets (the largest difference per field: velocities relative to the largest
speed, the rest to their largest value).

    PYTHONPATH=OLD_TREE python scripts/step_agreement.py run /tmp/old 20
    PYTHONPATH=NEW_TREE python scripts/step_agreement.py run /tmp/new 20
    python scripts/step_agreement.py cmp /tmp/old /tmp/new [CASE ...]

``run`` takes ``--set KEY=VALUE`` (repeatable) to add an override to every case, e.g. the same
tree's two neighbour passes: ``--set numerics.pairs=gather`` against the default ``half``.

Use NUMBA_NUM_THREADS=1 for both, and a SPH_NUMBA_CACHE per tree.  The cases cover every
built-in scene and the options no built-in scene switches on (artificial viscosity, the
symplectic scheme, the neighbour list, repulsive walls, the difference pressure form, LES and
the local viscous correction in 2D, shifting with a surface threshold and in the wall layer).
"""
import sys
import time

import numpy as np

CASES = {
    "laminar_channel": ("laminar_channel", []),
    "laminar_les_local_implicit": ("laminar_channel", ["physics.les.model=smagorinsky", "physics.lattice_correction=local",
                                                       "walls.friction=implicit", "numerics.neighbour_list=true"]),
    "laminar_channel_3d": ("laminar_channel_3d", []),
    "dam_break": ("dam_break", []),
    "dam_break_av_symp_list": ("dam_break", ["physics.artificial_viscosity={alpha: 0.1}", "numerics.integrator=symplectic",
                                             "numerics.neighbour_list=true"]),
    "dam_break_repulsive": ("dam_break", ["walls.treatment=repulsive", "walls.repulsive_strength=2.0"]),
    "dam_break_difference": ("dam_break", ["physics.pressure_gradient=difference"]),
    "dam_break_gate": ("dam_break_gate", []),
    "dam_break_obstacle": ("dam_break_obstacle", []),
    "dam_break_obstacle_air": ("dam_break_obstacle_air", []),
    "open_channel": ("open_channel", []),
    "stepped_spillway": ("stepped_spillway", []),
    "spillway_shift": ("stepped_spillway", ["physics.shifting={surface_threshold: 1.5}"]),
    "turbulent_channel": ("turbulent_channel", []),
    "turbulent_channel_layershift": ("turbulent_channel", ["walls.wall_law_height=first_row",
                                                           "physics.shifting={region: wall_layer}",
                                                           "walls.divergence_correction=false"]),
    "turbulent_channel_free_surface": ("turbulent_channel_free_surface", []),
}

def run(out, steps, names, extra=()):
    from sph import scene, simulation
    for key in names:
        name, over = CASES[key]
        t0 = time.time()
        sim = simulation.Simulation(scene.load(name, over + list(extra)))
        status, bad, done = sim.advance(1e9, steps)
        arrays = {f: np.array(getattr(sim, f)) for f in ("x", "y", "z", "u", "v", "w", "rho") if getattr(sim, f) is not None}
        order = np.argsort(np.array(sim.pid))
        np.savez(f"{out}/{key}.npz", **{k: a[order] for k, a in arrays.items()}, status=status, done=done)
        print(key, status, done, sim.n, f"{time.time()-t0:.1f}s", flush=True)

def compare(a, b, names):
    for key in names:
        A, B = np.load(f"{a}/{key}.npz"), np.load(f"{b}/{key}.npz")
        out = []
        for f in A.files:
            if f in ("status", "done"):
                out.append(f"{f} {int(A[f])}/{int(B[f])}")
                continue
            if A[f].shape != B[f].shape:
                out.append(f"{f} SHAPE {A[f].shape} {B[f].shape}"); continue
            vel = [g for g in ("u", "v", "w") if g in A.files]
            scale = max(max(np.abs(A[g]).max() for g in vel) if f in vel else np.abs(A[f]).max(), 1e-300)
            out.append(f"{f} {np.abs(A[f]-B[f]).max()/scale:.1e}")
        print(f"{key:32s}", "  ".join(out))

if __name__ == "__main__":
    if sys.argv[1] == "run":
        rest, extra = sys.argv[4:], []
        while "--set" in rest:
            k = rest.index("--set")
            extra.append(rest[k + 1])
            del rest[k:k + 2]
        run(sys.argv[2], int(sys.argv[3]), rest or list(CASES), extra)
    else:
        compare(sys.argv[2], sys.argv[3], sys.argv[4:] or list(CASES))
