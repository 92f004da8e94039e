"""Link cells: the pairs found equal brute force, with and without periodic sides."""
import numpy as np
import pytest

from sph import neighbours
from tests.sph_helpers import Pairs


def brute_force(pts, lo, hi, periodic, radius):
    L = np.asarray(hi) - np.asarray(lo)
    found = set()
    for i in range(len(pts)):
        d = pts[i] - pts
        # every periodic image within the radius (boxes narrower than 2 radii have several)
        images = [np.zeros(pts.shape[1])]
        for a in range(pts.shape[1]):
            if periodic[a]:
                new = []
                for img in images:
                    for m in (-2, -1, 1, 2):
                        e = img.copy()
                        e[a] += m * L[a]
                        new.append(e)
                images += new
        for img in images:
            r2 = np.sum((d - img) ** 2, axis=1)
            for j in np.nonzero(r2 < radius**2)[0]:
                found.add((i, int(j), tuple(np.round(img, 9) + 0.0)))
    return found


def link_cell_pairs(p: Pairs, radius):
    found = set()
    pos = np.stack([c for c in p.positions() if c is not None], axis=1)
    for i in range(p.n):
        c = p.cell[i]
        for r in range(p.first[c], p.first[c + 1]):
            for j in range(p.rlo[r], p.rhi[r]):
                d = pos[i] - pos[j] - p.shift[r, : p.dim]
                if d @ d < radius**2:
                    found.add((int(p.order[i]), int(p.order[j]), tuple(np.round(p.shift[r, : p.dim], 9) + 0.0)))
    return found


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("periodic_axes", [(), (0,), (0, 1)])
@pytest.mark.parametrize("k", [1, 2])
def test_pairs_equal_brute_force(dim, periodic_axes, k):
    rng = np.random.default_rng(dim * 10 + len(periodic_axes) + k)
    lo, hi = np.zeros(dim), np.array([1.0, 0.7, 0.5][:dim])
    h = 0.06
    periodic = [a in periodic_axes for a in range(dim)]
    pts = rng.uniform(lo, hi, (300 if dim == 2 else 400, dim))
    if not periodic[1 % dim]:
        pts[:5, 1 % dim] = hi[1 % dim] + 0.05  # outside a closed side: clamped into the edge cell
    p = Pairs(pts, lo, hi, periodic, h, k)
    assert link_cell_pairs(p, 2 * h) == brute_force(pts, lo, hi, periodic, 2 * h)


def test_periodic_box_narrower_than_three_cells_reaches_every_image():
    """4 particles across a span of 4 r0 with 2h = 2.6 r0: the paper's 3D laminar channel."""
    rng = np.random.default_rng(5)
    lo, hi = np.zeros(3), np.array([1.0, 1.0, 0.04])
    pts = rng.uniform(lo, hi, (200, 3))
    h = 0.013
    p = Pairs(pts, lo, hi, [False, False, True], h)
    assert p.grid.n[2] < 2 * p.grid.k + 1  # fewer cells than the offsets reach
    assert link_cell_pairs(p, 2 * h) == brute_force(pts, lo, hi, [False, False, True], 2 * h)


def test_periodic_axis_shorter_than_the_support_is_refused():
    with pytest.raises(ValueError, match="shorter than the kernel support"):
        neighbours.CellGrid([0, 0], [1.0, 0.01], [False, True], 0.01)
