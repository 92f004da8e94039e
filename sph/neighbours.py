"""Link-cell neighbour search (Hockney & Eastwood 1988), section 2.4.

Cells have width >= 2h (the kernel support), so every neighbour of a
particle lies in its own cell or an adjacent one.  Each step:

1. ``bin_and_sort``: a counting sort by cell index (x fastest), O(N); the
   caller permutes every particle array with the returned order, so
   particles of one cell are contiguous in memory ("plain arrays sorted by
   cell");
2. ``cell_ranges``: for every cell, the list of particle index ranges
   [start, end) to visit and the periodic shift of each range.  Adjacent
   cells along x are contiguous after the sort, so a row of up to three
   cells is one range; a periodic side splits it and carries the shift
   (-L, 0 or +L) to add to the neighbour's coordinate.

A periodic axis needs L >= 2h (one cell); with one or two cells along it,
the three offsets -1, 0, +1 reach distinct periodic images, which is what a
box narrower than twice the support needs.  Particles beyond a
non-periodic side are clamped into the edge cell: clamping never separates
two particles closer than 2h by more than one cell, so no pair is lost.
"""
import numpy as np

from .jit import jit

MAX_RANGES_2D = 9
MAX_RANGES_3D = 27


class CellGrid:
    """Link-cell layout of a box: origin, cell counts and widths per axis."""

    def __init__(self, lo, hi, periodic, h):
        lo = np.asarray(lo, float)
        hi = np.asarray(hi, float)
        self.dim = lo.size
        self.lo = np.zeros(3)
        self.lo[: self.dim] = lo
        self.length = np.ones(3)
        self.length[: self.dim] = hi - lo
        self.periodic = np.zeros(3, np.bool_)
        self.periodic[: self.dim] = periodic
        support = 2.0 * h
        n = np.ones(3, np.int64)
        n[: self.dim] = np.maximum(1, np.floor(self.length[: self.dim] / support)).astype(np.int64)
        short = [a for a in range(self.dim) if self.periodic[a] and self.length[a] < support]
        if short:
            names = ", ".join("xyz"[a] for a in short)
            raise ValueError(f"periodic axis {names} is shorter than the kernel support 2h = {support:g} m")
        self.n = n
        self.width = self.length / n
        self.ncells = int(np.prod(n))
        self.max_ranges = MAX_RANGES_2D if self.dim == 2 else MAX_RANGES_3D


@jit
def cell_index(x, y, z, lo, width, n):
    """Linear cell index (x fastest) of every particle, clamped into the box."""
    N = x.shape[0]
    cell = np.empty(N, np.int64)
    for i in range(N):
        cx = int(np.floor((x[i] - lo[0]) / width[0]))
        cx = min(max(cx, 0), n[0] - 1)
        cy = int(np.floor((y[i] - lo[1]) / width[1]))
        cy = min(max(cy, 0), n[1] - 1)
        cz = 0
        if z is not None:
            cz = int(np.floor((z[i] - lo[2]) / width[2]))
            cz = min(max(cz, 0), n[2] - 1)
        cell[i] = cx + n[0] * (cy + n[1] * cz)
    return cell


@jit
def bin_and_sort(x, y, z, lo, width, n):
    """Counting sort by cell: (order, cell_start) with cell_start of size ncells + 1.

    ``order[k]`` is the old index of the particle that goes to position k.
    """
    cell = cell_index(x, y, z, lo, width, n)
    ncells = n[0] * n[1] * n[2]
    start = np.zeros(ncells + 1, np.int64)
    for i in range(cell.shape[0]):
        start[cell[i] + 1] += 1
    for c in range(ncells):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(cell.shape[0], np.int64)
    for i in range(cell.shape[0]):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1
    return order, start


@jit
def _axis_neighbour(c, offset, n, periodic, length):
    """Neighbour cell along one axis: (index, shift, valid)."""
    cc = c + offset
    if cc < 0:
        if periodic:
            return cc + n, -length, True
        return 0, 0.0, False
    if cc >= n:
        if periodic:
            return cc - n, length, True
        return 0, 0.0, False
    return cc, 0.0, True


@jit
def cell_ranges(start, n, periodic, length, dim, max_ranges):
    """Index ranges and periodic shifts each cell's particles must visit.

    Returns (ranges[ncells, max_ranges, 2], shifts[ncells, max_ranges, 3], count[ncells]).
    """
    ncells = n[0] * n[1] * n[2]
    ranges = np.zeros((ncells, max_ranges, 2), np.int64)
    shifts = np.zeros((ncells, max_ranges, 3))
    count = np.zeros(ncells, np.int64)
    zoffsets = 3 if dim == 3 else 1
    for c in range(ncells):
        cx = c % n[0]
        cy = (c // n[0]) % n[1]
        cz = c // (n[0] * n[1])
        k = 0
        for oz in range(zoffsets):
            if dim == 3:
                nz, sz, okz = _axis_neighbour(cz, oz - 1, n[2], periodic[2], length[2])
                if not okz:
                    continue
            else:
                nz, sz = 0, 0.0
            for oy in range(3):
                ny, sy, oky = _axis_neighbour(cy, oy - 1, n[1], periodic[1], length[1])
                if not oky:
                    continue
                row = n[0] * (ny + n[1] * nz)
                # walk the row, merging consecutive unshifted cells into one range
                open_range = False
                last = -10
                for ox in range(3):
                    nx, sx, okx = _axis_neighbour(cx, ox - 1, n[0], periodic[0], length[0])
                    if not okx:
                        continue
                    if open_range and sx == 0.0 and shifts[c, k - 1, 0] == 0.0 and nx == last + 1:
                        ranges[c, k - 1, 1] = start[row + nx + 1]
                    else:
                        ranges[c, k, 0] = start[row + nx]
                        ranges[c, k, 1] = start[row + nx + 1]
                        shifts[c, k, 0] = sx
                        shifts[c, k, 1] = sy
                        shifts[c, k, 2] = sz
                        k += 1
                        open_range = True
                    last = nx
        count[c] = k
    return ranges, shifts, count


@jit
def sorted_cells(start):
    """Cell of every position in the sorted arrays."""
    ncells = start.shape[0] - 1
    cell = np.empty(start[-1], np.int64)
    for c in range(ncells):
        for i in range(start[c], start[c + 1]):
            cell[i] = c
    return cell


@jit
def permute(a, order, tmp):
    """a[:] = a[order], through a scratch buffer of the same size and type."""
    for k in range(order.shape[0]):
        tmp[k] = a[order[k]]
    a[:] = tmp
