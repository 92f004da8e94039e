"""SPH-LES: weakly compressible SPH with Kajtar-Monaghan viscosity, Smagorinsky
sub-filter viscosity and a wall-law wall layer (Nakayama & Hisasue; see
docs in ../shared/docs/method.md).  Layers, bottom up:

- ``jit``        one place for the Numba flags
- ``kernel``     cubic spline (12)-(13)
- ``eos``        Tait equation of state (11)
- ``viscosity``  Kajtar-Monaghan viscosity (7)/(14) and its constant C_mu
- ``turbulence`` Smagorinsky sub-filter viscosity (15)-(16)
- ``wall_law``   the three-layer law of the wall and u* (17)
- ``walls``      wall geometry: distance and normal to planes, segments, boxes
- ``neighbours`` link cells of width 2h, sorted particle arrays
- ``forces``     the neighbour passes: velocity gradient (16), momentum (8), continuity (9)
- ``boundaries`` the per-particle wall treatments and periodic wrapping
- ``integrators`` euler (the paper's) and predictor_corrector
- ``simulation`` the run loop: schedule, snapshots, blow-up checks, resume
- ``scene``      YAML scenes, validated on load
- ``cli``        the ``sph`` command
"""
__version__ = "0.1.0"
