"""Link-cell neighbour search (Hockney & Eastwood 1988), section 2.4.

The paper uses cells of width 2h (the kernel support), so every neighbour
lies in the own or an adjacent cell.  Here cells have width >= 2h/k with
k = ``numerics.cell_divisions`` (k = 1 is the paper's 2h); a particle then
visits the cells within +-k.  The candidates checked per particle fall
from (3 * 2h)^d to ((2k+1)/k * 2h)^d: with k = 2 in 3D, 58 % of the k = 1
work, which `sph bench` measures as the faster choice (k = 2 is the default).

Each step:

1. ``bin_and_sort``: a counting sort by cell index (x fastest), O(N); the
   caller permutes every particle array with the returned order, so
   particles of one cell are contiguous in memory ("plain arrays sorted by
   cell");
2. ``cell_ranges``: for every cell, the particle index ranges [start, end)
   to visit and the periodic shift of each, in compressed rows (CSR).
   Adjacent cells along x are contiguous after the sort, so a row of 2k+1
   cells is one range; a periodic side splits it and carries the shift
   (a multiple of the period) to add to the neighbour's coordinate.

A periodic axis needs L >= 2h; with fewer cells than 2k+1 along it, the
offsets reach distinct periodic images (each unwrapped cell index is one
cell and one image), which is what a box narrower than twice the support
needs.  Particles beyond a non-periodic side are clamped into the edge
cell until the end of the chunk of steps, when the open boundaries remove
them (``sph.open_boundaries``; without openings nothing leaves a closed
tank): clamping never separates two particles closer than 2h by more than k
cells, so no pair is lost.
"""
from collections import namedtuple

import numpy as np

from .jit import jit, jit_parallel, prange

DEFAULT_CELL_DIVISIONS = 2

# The link-cell layout, one group for the Numba layer
Cells = namedtuple("Cells", "lo width n periodic length k dim")


class CellGrid:
    """Link-cell layout of a box: origin, cell counts and widths per axis."""

    def __init__(self, lo, hi, periodic, h, divisions=DEFAULT_CELL_DIVISIONS, skin=0.0):
        lo = np.asarray(lo, float)
        hi = np.asarray(hi, float)
        self.dim = lo.size
        self.k = int(divisions)
        self.lo = np.zeros(3)
        self.lo[: self.dim] = lo
        self.length = np.ones(3)
        self.length[: self.dim] = hi - lo
        self.periodic = np.zeros(3, np.bool_)
        self.periodic[: self.dim] = periodic
        support = 2.0 * h
        short = [a for a in range(self.dim) if self.periodic[a] and self.length[a] < support]
        support += skin
        if short:
            names = ", ".join("xyz"[a] for a in short)
            raise ValueError(f"periodic axis {names} is shorter than the kernel support 2h = {support:g} m")
        n = np.ones(3, np.int64)
        n[: self.dim] = np.maximum(1, np.floor(self.length[: self.dim] * self.k / support)).astype(np.int64)
        self.n = n
        self.width = self.length / n
        self.ncells = int(np.prod(n))

    def group(self) -> Cells:
        return Cells(self.lo, self.width, self.n, self.periodic, self.length, self.k, self.dim)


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
    if 0 <= cc < n:
        return cc, 0.0, True
    if not periodic:
        return 0, 0.0, False
    q = cc // n
    return cc - q * n, q * length, True


@jit
def _cell_rows(c, start, n, periodic, length, dim, k, lo_out, hi_out, shift_out, write, base):
    """Ranges of one cell (written from index ``base`` when ``write``); returns their number."""
    cx = c % n[0]
    cy = (c // n[0]) % n[1]
    cz = c // (n[0] * n[1])
    m = 0
    zk = k if dim == 3 else 0
    for oz in range(-zk, zk + 1):
        nz, sz, okz = _axis_neighbour(cz, oz, n[2], periodic[2], length[2])
        if not okz:
            continue
        for oy in range(-k, k + 1):
            ny, sy, oky = _axis_neighbour(cy, oy, n[1], periodic[1], length[1])
            if not oky:
                continue
            row = n[0] * (ny + n[1] * nz)
            last = -10
            last_sx = np.nan
            for ox in range(-k, k + 1):
                nx, sx, okx = _axis_neighbour(cx, ox, n[0], periodic[0], length[0])
                if not okx:
                    continue
                if m > 0 and nx == last + 1 and sx == last_sx:
                    if write:
                        hi_out[base + m - 1] = start[row + nx + 1]
                else:
                    if write:
                        lo_out[base + m] = start[row + nx]
                        hi_out[base + m] = start[row + nx + 1]
                        shift_out[base + m, 0] = sx
                        shift_out[base + m, 1] = sy
                        shift_out[base + m, 2] = sz
                    m += 1
                last = nx
                last_sx = sx
    return m


@jit
def cell_ranges(start, n, periodic, length, dim, k):
    """Index ranges each cell's particles visit, compressed by cell.

    Returns (first[ncells + 1], lo[R], hi[R], shift[R, 3]): cell c visits the
    particles lo[r] <= j < hi[r] shifted by shift[r] for first[c] <= r < first[c + 1].
    """
    ncells = n[0] * n[1] * n[2]
    first = np.zeros(ncells + 1, np.int64)
    _count_rows(start, n, periodic, length, dim, k, first)
    for c in range(ncells):
        first[c + 1] += first[c]
    total = first[ncells]
    lo = np.empty(total, np.int64)
    hi = np.empty(total, np.int64)
    shift = np.empty((total, 3))
    _write_rows(start, n, periodic, length, dim, k, first, lo, hi, shift)
    return first, lo, hi, shift


# The two loops over the cells in parallel: at the paper's channel resolution (38,000 cells of
# 25 rows each) the serial loops took an eighth of the step.  Their arguments are the same types
# in every scene, so one compiled copy serves every kernel set.

@jit_parallel
def _count_rows(start, n, periodic, length, dim, k, first):
    """first[c + 1] = the number of rows of cell c (0 for an empty cell)."""
    dummy_i = np.zeros(1, np.int64)
    dummy_f = np.zeros((1, 3))
    for c in prange(first.shape[0] - 1):
        if start[c + 1] > start[c]:  # empty cells visit nothing (most of a dam-break tank)
            first[c + 1] = _cell_rows(c, start, n, periodic, length, dim, k, dummy_i, dummy_i, dummy_f, False, 0)


@jit_parallel
def _write_rows(start, n, periodic, length, dim, k, first, lo, hi, shift):
    for c in prange(first.shape[0] - 1):
        if first[c + 1] > first[c]:
            _cell_rows(c, start, n, periodic, length, dim, k, lo, hi, shift, True, first[c])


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
