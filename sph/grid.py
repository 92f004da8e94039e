"""The regular sampling grid shared by the SPH interpolation, the in-run statistics
and the OpenFOAM reader (``validation.foam.read``).

Both sides of every comparison are sampled at the same points, so a grid is
one small, serialisable spec::

    {"x": [lo, hi, n], "y": [lo, hi, n], "z": [lo, hi, n]}   # z only in 3D

Points are cell centres: ``lo + (i + 0.5) * (hi - lo) / n``, i = 0 .. n-1,
in metres.  Datasets on the grid use dimensions ``("x", "y")`` or
``("x", "y", "z")`` in that order.
"""
from __future__ import annotations

import numpy as np

AXES = ("x", "y", "z")


def axis_points(lo: float, hi: float, n: int) -> np.ndarray:
    """Cell-centred points of one axis."""
    if n < 1 or not hi > lo:
        raise ValueError(f"grid axis needs hi > lo and n >= 1, got lo={lo}, hi={hi}, n={n}")
    return lo + (np.arange(n) + 0.5) * (hi - lo) / n


def grid_coords(spec: dict) -> dict[str, np.ndarray]:
    """Coordinates of a grid spec, in axis order (x, y[, z])."""
    unknown = set(spec) - set(AXES)
    if unknown:
        raise ValueError(f"grid spec has unknown axes {sorted(unknown)}; allowed: x, y, z")
    return {a: axis_points(*spec[a]) for a in AXES if a in spec}


def grid_points(spec: dict) -> np.ndarray:
    """All grid points as an (n_points, d) array, C order over (x, y[, z])."""
    coords = grid_coords(spec)
    mesh = np.meshgrid(*coords.values(), indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1)
