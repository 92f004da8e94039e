"""Particles to grid (eq. 18): kernel normalisation, exactness, O(N) cell list."""
import math

import numpy as np
import pytest

from sph import kernel
from sph.interpolation import build_cell_list, interpolate_to_points

# the interpolation kernel compiles once: one xdist worker, not a copy on each
pytestmark = pytest.mark.xdist_group("interpolation")

R0 = 0.01
H = 1.3 * R0


def lattice(nx, ny, r0=R0):
    xs = (np.arange(nx) + 0.5) * r0
    ys = (np.arange(ny) + 0.5) * r0
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    pos = np.stack([X.ravel(), Y.ravel()], axis=1)
    rho = np.full(len(pos), 1000.0)
    return pos, rho * r0**2, rho


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_local_kernel_is_normalised(dim):
    """integral of W over its support is 1 with sigma_1 = 1, sigma_2 = 15/(7 pi), sigma_3 = 3/(2 pi)."""
    q = np.linspace(0.0, 2.0, 4001)
    w = np.array([kernel.value(x, 1.0, kernel.sigma(dim, kernel.CUBIC_SPLINE), dim, kernel.CUBIC_SPLINE) for x in q])
    shell = {1: 2.0, 2: 2.0 * math.pi * q, 3: 4.0 * math.pi * q**2}[dim]
    assert np.trapezoid(w * shell, q) == pytest.approx(1.0, rel=1e-6)


def test_cell_list_holds_every_particle_once():
    pos = np.random.default_rng(1).uniform(0, 1, (500, 2))
    ncell = np.array([4, 5])
    start, order = build_cell_list(pos, np.zeros(2), 0.25, ncell)
    assert start[-1] == 500
    assert sorted(order) == list(range(500))


def test_linear_field_exact_in_the_interior():
    pos, m, rho = lattice(40, 40)
    f = 2.0 + 3.0 * pos[:, 0] - 1.5 * pos[:, 1]
    pts = np.random.default_rng(0).uniform(0.1, 0.3, (300, 2))
    exact = 2.0 + 3.0 * pts[:, 0] - 1.5 * pts[:, 1]
    linear, ksum, _ = interpolate_to_points(pts, pos, m, rho, f, H, normalisation="linear")
    assert np.max(np.abs(linear[:, 0] - exact)) < 1e-12
    # eq. (18) as printed: exact up to the lattice's kernel-sum error (~0.1% at h = 1.3 r0)
    raw, _, _ = interpolate_to_points(pts, pos, m, rho, f, H, normalisation="none")
    assert np.max(np.abs(raw[:, 0] - exact) / np.abs(exact)) < 3e-3
    assert np.max(np.abs(ksum - 1.0)) < 2e-3


def test_constant_exact_with_shepard_near_a_free_surface():
    pos, m, rho = lattice(40, 20)  # free surface at y = 0.2
    pts = np.column_stack([np.linspace(0.1, 0.3, 50), np.full(50, 0.195)])  # half a spacing below it
    shep, ksum, alpha = interpolate_to_points(pts, pos, m, rho, np.full(len(pos), 7.0), H, normalisation="shepard")
    assert np.allclose(shep[:, 0], 7.0, rtol=1e-13)
    raw, _, _ = interpolate_to_points(pts, pos, m, rho, np.full(len(pos), 7.0), H, normalisation="none")
    assert np.all(raw[:, 0] < 0.9 * 7.0)  # eq. (18) unnormalised falls short there
    # at the surface itself the unnormalised water indicator is ~0.5
    _, _, a_surf = interpolate_to_points(np.array([[0.2, 0.2]]), pos, m, rho, np.zeros(len(pos)), H)
    assert a_surf[0] == pytest.approx(0.5, abs=0.06)


def test_empty_region_is_nan_when_normalised_and_zero_when_not():
    pos, m, rho = lattice(10, 10)
    far = np.array([[5.0, 5.0]])
    shep, _, _ = interpolate_to_points(far, pos, m, rho, np.ones(len(pos)), H, normalisation="shepard")
    raw, _, alpha = interpolate_to_points(far, pos, m, rho, np.ones(len(pos)), H, normalisation="none")
    assert np.isnan(shep[0, 0]) and raw[0, 0] == 0.0 and alpha[0] == 0.0


def test_periodic_axis_sees_across_the_side():
    pos, m, rho = lattice(20, 20)
    pts = np.array([[0.001, 0.1], [0.199, 0.1]])
    _, ks_open, _ = interpolate_to_points(pts, pos, m, rho, np.ones(len(pos)), H, normalisation="none")
    _, ks_per, _ = interpolate_to_points(pts, pos, m, rho, np.ones(len(pos)), H, normalisation="none",
                                         periodic={0: (0.0, 0.2)})
    assert np.all(ks_open < 0.7)
    assert np.allclose(ks_per, 1.0, atol=2e-3)


def test_unknown_normalisation_lists_the_supported_ones():
    pos, m, rho = lattice(4, 4)
    with pytest.raises(ValueError, match="none, shepard, linear"):
        interpolate_to_points(pos, pos, m, rho, np.ones(len(pos)), H, normalisation="mls")
