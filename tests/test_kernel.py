"""Kernel (12)-(13): normalisation, first moment, gradient."""
import math

import numpy as np
import pytest

from sph import kernel


def radial_integral(dim, f, n=20001):
    """Integral of f(q) over the support in dim dimensions, h = 1."""
    q = np.linspace(0.0, 2.0, n)
    shell = {1: 2.0, 2: 2.0 * math.pi * q, 3: 4.0 * math.pi * q**2}[dim]
    return np.trapezoid(shell * f(q), q)


W = np.vectorize(kernel.shape)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_normalised(dim):
    assert radial_integral(dim, lambda q: kernel.sigma(dim) * W(q)) == pytest.approx(1.0, abs=1e-7)


@pytest.mark.parametrize("dim, mean_q", [(2, 5 / 7), (3, 31 / 35)])
def test_first_moment(dim, mean_q):
    """<q> = int q W dV, which fixes C_mu (method.md)."""
    assert radial_integral(dim, lambda q: q * kernel.sigma(dim) * W(q)) == pytest.approx(mean_q, abs=1e-7)


def test_shape_is_two_thirds_of_the_common_form():
    q = np.linspace(0, 2, 41)
    common = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, 0.25 * (2 - q) ** 3)
    assert np.allclose(W(q), 2.0 / 3.0 * common)


@pytest.mark.parametrize("dim", [2, 3])
def test_gradient_matches_finite_difference_and_is_antisymmetric(dim):
    h, sig = 0.7, kernel.sigma(dim)
    rng = np.random.default_rng(3)
    for _ in range(20):
        r_ab = rng.uniform(-1.3, 1.3, dim)
        r = np.linalg.norm(r_ab)
        grad = kernel.gradient_factor(r, h, sig, dim) * r_ab
        eps = 1e-6
        fd = np.array([(kernel.value(np.linalg.norm(r_ab + eps * e), h, sig, dim)
                        - kernel.value(np.linalg.norm(r_ab - eps * e), h, sig, dim)) / (2 * eps)
                       for e in np.eye(dim)])
        assert np.allclose(grad, fd, atol=1e-6 * max(1.0, np.abs(fd).max()))
        grad_ba = kernel.gradient_factor(r, h, sig, dim) * (-r_ab)
        assert np.array_equal(grad, -grad_ba)


def test_gradient_factor_is_finite_at_zero_and_vanishes_at_support():
    assert kernel.shape_derivative_over_q(0.0) == -2.0
    assert kernel.shape_derivative_over_q(2.0) == 0.0
    assert kernel.shape(2.0) == 0.0


def test_array_forms_match_the_scalar_kernel():
    """The wall tables integrate ``shape_on`` and ``shape_derivative_on``: the same (12) as the
    pair passes' scalar functions, across both branches, the knot and beyond the support (to
    round-off: the compiled ones may fuse a multiply and an add)."""
    q = np.linspace(0.0, 2.5, 1001)
    np.testing.assert_allclose(kernel.shape_on(q), [kernel.shape(v) for v in q], rtol=0, atol=1e-15)
    np.testing.assert_allclose(kernel.shape_derivative_on(q), [kernel.shape_derivative(v) for v in q], rtol=0,
                               atol=1e-15)
