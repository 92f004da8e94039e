"""Particles to grid: the SPH interpolation of the paper's eq. (18).

A field A carried by particles b (mass m_b, density rho_b) is evaluated at
fixed points r (the grid points of ``sph/grid.py``) by eqs. (3), (18)::

    A(r) = sum_b m_b A_b / rho_b W(r - r_b, h)

with the cubic spline W of eqs. (12), (13).  Three normalisations are
offered; the one used is named in the output (``normalisation``):

``"none"``
    eq. (18) as printed.  Near a free surface or a geometric wall (walls are
    geometry here, not particles) the kernel support is truncated and the sum
    falls short; in single phase the interpolated water indicator therefore
    passes 0.5 at the free surface.
``"shepard"``
    divide by the kernel sum  S(r) = sum_b m_b / rho_b W: constants are
    reproduced exactly wherever any particle is in reach (zeroth-order
    consistency), so profiles near a free surface or a wall are not biased low.
``"linear"``
    first-order corrected kernel (moment matrix of 1, r_b - r): linear fields
    are reproduced exactly wherever the moment matrix is regular.

The water indicator ``alpha_water`` is always the *unnormalised* sum of
m_b/rho_b W over water particles (phase 0): in single phase its 0.5 level is
the free surface; with air present it is ~1 in water, ~0 in air and 0.5 at the
interface, like OpenFOAM's VOF alpha.  Where no particle is in reach a
normalised field is NaN (no data), an unnormalised one 0.

Cost is O(N + G): particles are binned into cells of width 2h (the kernel
support) and each grid point visits its own and the adjacent cells only.
Periodic axes are handled by ghost copies of the particles within 2h of a
periodic side.

Imports only numpy, numba and ``sph.kernel`` (W itself; a local copy stands in
if that module is absent).
"""
from __future__ import annotations

import math
import time

import numpy as np
from . import kernel
from .jit import jit, jit_parallel, prange

NORMALISATIONS = ("none", "shepard", "linear")
# ---------------------------------------------------------------- cell list
@jit
def _cell_index(pos, lo, width, ncell):
    """Flattened cell index of one position (clipped into the cell box)."""
    d = pos.shape[0]
    idx = 0
    for k in range(d):
        c = int(math.floor((pos[k] - lo[k]) / width))
        if c < 0:
            c = 0
        elif c >= ncell[k]:
            c = ncell[k] - 1
        idx = idx * ncell[k] + c
    return idx


@jit
def build_cell_list(positions, lo, width, ncell):
    """Counting sort of particles into cells: (start, order).

    Particles of cell c are ``order[start[c]:start[c + 1]]``.
    """
    n = positions.shape[0]
    total = 1
    for k in range(ncell.shape[0]):
        total *= ncell[k]
    cell = np.empty(n, dtype=np.int64)
    count = np.zeros(total + 1, dtype=np.int64)
    for i in range(n):
        c = _cell_index(positions[i], lo, width, ncell)
        cell[i] = c
        count[c + 1] += 1
    start = np.cumsum(count)
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1
    return start, order


@jit
def _solve_small(m, rhs):
    """Gaussian elimination with partial pivoting for a (k x k) system.

    Returns (solution, ok); ok is False for a (near-)singular matrix.
    """
    k = rhs.shape[0]
    a = m.copy()
    b = rhs.copy()
    scale = 0.0
    for i in range(k):
        for j in range(k):
            scale = max(scale, abs(a[i, j]))
    if scale == 0.0:
        return b, False
    for col in range(k):
        piv = col
        for r in range(col + 1, k):
            if abs(a[r, col]) > abs(a[piv, col]):
                piv = r
        if abs(a[piv, col]) < 1e-12 * scale:
            return b, False
        if piv != col:
            for j in range(k):
                a[col, j], a[piv, j] = a[piv, j], a[col, j]
            b[col], b[piv] = b[piv], b[col]
        for r in range(col + 1, k):
            f = a[r, col] / a[col, col]
            for j in range(col, k):
                a[r, j] -= f * a[col, j]
            b[r] -= f * b[col]
    for col in range(k - 1, -1, -1):
        s = b[col]
        for j in range(col + 1, k):
            s -= a[col, j] * b[j]
        b[col] = s / a[col, col]
    return b, True


@jit_parallel
def _interpolate_kernel(points, positions, volume, values, water, h, sigma_d, kind, lo, width, ncell, mode):
    """Sum over particles for every grid point (prange over grid points).

    mode: 0 none, 1 shepard, 2 linear; kind the kernel's ``kernel.pass_code``.  Returns (fields (G, F), kernel_sum (G),
    alpha_water (G)).
    """
    g, d = points.shape
    nf = values.shape[1]
    start, order = build_cell_list(positions, lo, width, ncell)
    out = np.zeros((g, nf))
    ksum = np.zeros(g)
    alpha = np.zeros(g)
    support2 = (2.0 * h) ** 2
    for p in prange(g):
        r = points[p]
        home = np.empty(d, dtype=np.int64)
        for k in range(d):
            c = int(math.floor((r[k] - lo[k]) / width))
            home[k] = min(max(c, 0), ncell[k] - 1)
        k1 = d + 1
        moment = np.zeros((k1, k1))
        acc = np.zeros((k1, nf))
        s = 0.0
        aw = 0.0
        nb = 3**d
        offs = np.empty(d, dtype=np.int64)
        for nbi in range(nb):
            t = nbi
            inside = True
            for k in range(d):
                offs[k] = home[k] + (t % 3) - 1
                t //= 3
                if offs[k] < 0 or offs[k] >= ncell[k]:
                    inside = False
            if not inside:
                continue
            c = 0
            for k in range(d):
                c = c * ncell[k] + offs[k]
            for jj in range(start[c], start[c + 1]):
                b = order[jj]
                r2 = 0.0
                for k in range(d):
                    dx = positions[b, k] - r[k]
                    r2 += dx * dx
                if r2 >= support2:
                    continue
                wv = volume[b] * kernel.value(math.sqrt(r2), h, sigma_d, d, kind)
                s += wv
                aw += wv * water[b]
                if mode == 2:
                    moment[0, 0] += wv
                    for k in range(d):
                        dk = positions[b, k] - r[k]
                        moment[0, k + 1] += wv * dk
                        moment[k + 1, 0] += wv * dk
                        for l in range(d):
                            moment[k + 1, l + 1] += wv * dk * (positions[b, l] - r[l])
                    for f in range(nf):
                        acc[0, f] += wv * values[b, f]
                        for k in range(d):
                            acc[k + 1, f] += wv * values[b, f] * (positions[b, k] - r[k])
                else:
                    for f in range(nf):
                        acc[0, f] += wv * values[b, f]
        ksum[p] = s
        alpha[p] = aw
        if mode == 0:
            for f in range(nf):
                out[p, f] = acc[0, f]
        elif mode == 1:
            for f in range(nf):
                out[p, f] = acc[0, f] / s if s > 0.0 else np.nan
        else:
            # corrected value A = e1 . M^{-1} acc: solve M^T c = e1 once, then A_f = c . acc[:, f]
            e1 = np.zeros(k1)
            e1[0] = 1.0
            coef, ok = _solve_small(moment, e1)  # M is symmetric
            for f in range(nf):
                if ok:
                    v = 0.0
                    for k in range(k1):
                        v += coef[k] * acc[k, f]
                    out[p, f] = v
                elif s > 0.0:  # too few neighbours for the linear correction: Shepard
                    out[p, f] = acc[0, f] / s
                else:
                    out[p, f] = np.nan
    return out, ksum, alpha


def _periodic_ghosts(positions, arrays, h, periodic):
    """Append ghost copies of particles within 2h of each periodic side."""
    if not periodic:
        return positions, arrays
    for axis, (plo, phi) in periodic.items():
        length = phi - plo
        x = positions[:, axis]
        near_lo = x < plo + 2.0 * h
        near_hi = x > phi - 2.0 * h
        shift_lo = positions[near_lo].copy()
        shift_lo[:, axis] += length
        shift_hi = positions[near_hi].copy()
        shift_hi[:, axis] -= length
        positions = np.concatenate([positions, shift_lo, shift_hi])
        arrays = [np.concatenate([a, a[near_lo], a[near_hi]]) for a in arrays]
    return positions, arrays


def interpolate_to_points(
    points,
    positions,
    mass,
    rho,
    values,
    h,
    water=None,
    normalisation="shepard",
    periodic=None,
    kernel_name="cubic_spline",
):
    """Interpolate particle fields to points by eq. (18).

    Parameters
    ----------
    points : (G, d) array of grid points (m).
    positions : (N, d) particle positions (m).
    mass, rho : (N,) particle mass (kg) and density (kg m^-3).
    values : (N, F) particle values of the F fields to interpolate.
    h : smoothing length (m); the support is 2h.
    water : (N,) water indicator (1 water, 0 air); default all water.
    normalisation : "none" (eq. 18 as printed), "shepard" or "linear".
    periodic : {axis: (lo, hi)} for periodic axes (ghost copies within 2h).
    kernel_name : the run's ``particles.kernel`` (``sph.kernel.KERNELS``), the kernel (18) sums with.

    Returns
    -------
    fields : (G, F), kernel_sum : (G,) = sum m_b/rho_b W, alpha_water : (G,).
    """
    kind = kernel.code(kernel_name)
    if normalisation not in NORMALISATIONS:
        raise ValueError(f"normalisation {normalisation!r} unknown; supported: {', '.join(NORMALISATIONS)}")
    points = np.ascontiguousarray(points, dtype=np.float64)
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    if points.ndim != 2 or positions.ndim != 2 or points.shape[1] != positions.shape[1]:
        raise ValueError("points (G, d) and positions (N, d) need the same d")
    d = positions.shape[1]
    if d not in (1, 2, 3):
        raise ValueError(f"dimension {d} unsupported; supported: 1, 2, 3")
    values = np.asarray(values, dtype=np.float64)
    if values.ndim == 1:
        values = values[:, None]
    n = positions.shape[0]
    water = np.ones(n) if water is None else np.asarray(water, dtype=np.float64)
    volume = np.asarray(mass, dtype=np.float64) / np.asarray(rho, dtype=np.float64)
    positions, (volume, water, values) = _periodic_ghosts(positions, [volume, water, values], h, periodic)
    # the cell box covers the points plus one support; particles beyond it cannot contribute
    width = 2.0 * h
    lo = points.min(axis=0) - width
    hi = points.max(axis=0) + width
    keep = np.all((positions >= lo) & (positions <= hi), axis=1)
    positions = np.ascontiguousarray(positions[keep])
    volume, water, values = volume[keep], water[keep], np.ascontiguousarray(values[keep])
    ncell = np.maximum(1, np.ceil((hi - lo) / width).astype(np.int64))
    mode = NORMALISATIONS.index(normalisation)
    return _interpolate_kernel(points, positions, volume, values, water, float(h), kernel.sigma(d, kind), kernel.pass_code(kind), lo, width,
                               ncell, mode)


def compile_kernels() -> float:
    """Compile the interpolation kernel (or load it from Numba's cache) on a one-particle
    input; its Numba types do not depend on the dimension or the normalisation, so this is
    the one every later call uses.  Returns the seconds it took."""
    start = time.perf_counter()
    one = np.zeros((1, 2))
    interpolate_to_points(one, one, np.ones(1), np.ones(1), np.zeros((1, 1)), 1.0)
    return round(time.perf_counter() - start, 2)
