"""Neighbour structures and hand-made groups for the solver tests."""
import numpy as np

from sph import kernel, neighbours


class Pairs:
    """Sorted positions and the link-cell structures a pass needs."""

    def __init__(self, pts, lo, hi, periodic, h, k=neighbours.DEFAULT_CELL_DIVISIONS):
        self.dim = pts.shape[1]
        self.grid = g = neighbours.CellGrid(lo, hi, periodic, h, k)
        x = np.ascontiguousarray(pts[:, 0])
        y = np.ascontiguousarray(pts[:, 1])
        z = np.ascontiguousarray(pts[:, 2]) if self.dim == 3 else None
        order, start = neighbours.bin_and_sort(x, y, z, g.lo, g.width, g.n)
        self.order = order
        self.x, self.y = x[order].copy(), y[order].copy()
        self.z = z[order].copy() if z is not None else None
        self.cell = neighbours.sorted_cells(start)
        self.first, self.rlo, self.rhi, self.shift = neighbours.cell_ranges(start, g.n, g.periodic, g.length,
                                                                            self.dim, g.k)
        self.h = h
        self.sigma = kernel.sigma(self.dim, kernel.CUBIC_SPLINE)

    @property
    def n(self):
        return self.x.size

    def structures(self):
        return self.cell, self.first, self.rlo, self.rhi, self.shift

    def positions(self):
        return self.x, self.y, self.z


def group(group_type, /, **given):
    """A group of the solver's own ``group_type`` (``particles.Arrays``, ``integrators.Constants``
    ...) with the fields given, the rest None.  Kernels called on hand-made particles take these,
    never a named tuple defined in a test module: its type would enter Numba's cache index, which
    a process that cannot import the test module then fails to read."""
    return group_type(**{**dict.fromkeys(group_type._fields), **given})
