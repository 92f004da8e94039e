"""SPH-LES: weakly compressible SPH with Kajtar-Monaghan viscosity, Smagorinsky
sub-filter viscosity and a wall-law wall layer (Nakayama & Hisasue; the
method restated in docs/method.md).  Layers, bottom up:

- ``jit``        one place for the Numba flags
- ``particles``  the particle state: one registry of named fields, capacity + active count
- ``kernel``     cubic spline (12)-(13)
- ``eos``        Tait equation of state (11)
- ``viscosity``  Kajtar-Monaghan viscosity (7)/(14) and its constant C_mu
- ``turbulence`` Smagorinsky sub-filter viscosity (15)-(16)
- ``wall_law``   the three-layer law of the wall and u* (17)
- ``walls``      wall geometry: distance and normal to planes, segments, boxes
- ``neighbours`` link cells of width 2h/k (k = numerics.cell_divisions, 2 by default), sorted arrays
- ``forces``     the neighbour passes: continuity (9) + velocity gradient (16), momentum (8)
- ``boundaries`` the per-particle wall treatments and periodic wrapping
- ``open_boundaries``  inflow and outflow buffers, mass bookkeeping
- ``initial_velocity`` a fluid block's velocity at t = 0 (profiles, perturbation, file)
- ``timestep``   the stable time step (CFL, viscous and force limits)
- ``integrators`` euler (the paper's) and symplectic, on grouped arguments
- ``output``     snapshots: netCDF written atomically (fsync + rename), listed by number
- ``run_folder`` a run folder's lock, its refusal of a second run, the removal of leftovers
- ``callbacks``  what the run loop calls: snapshots, run record, statistics, progress, caps
- ``simulation`` the model (state + constants + chunked stepping) and the run loop
- ``scene``      YAML scenes, validated on load
- ``cli``        the ``sph`` command
"""
__version__ = "0.1.0"
