"""The kernels: the cubic spline (12)-(13), Wendland C2 and C4; normalisation, first moment, gradient."""
import math

import numpy as np
import pytest

from sph import kernel

KINDS = [pytest.param(k, id=name) for k, name in enumerate(kernel.KERNELS)]


def radial_integral(dim, f, n=20001):
    """Integral of f(q) over the support in dim dimensions, h = 1."""
    q = np.linspace(0.0, 2.0, n)
    shell = {1: 2.0, 2: 2.0 * math.pi * q, 3: 4.0 * math.pi * q**2}[dim]
    return np.trapezoid(shell * f(q), q)


def W(q, kind):
    return np.array([kernel.shape(float(s), kind) for s in np.atleast_1d(q)])


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_normalised(dim, kind):
    assert radial_integral(dim, lambda q: kernel.sigma(dim, kind) * W(q, kind)) == pytest.approx(1.0, abs=1e-7)


@pytest.mark.parametrize("dim, mean_q", [(2, 5 / 7), (3, 31 / 35)])
def test_first_moment(dim, mean_q):
    """<q> = int q W dV, which fixes C_mu (method.md): the cubic spline's closed forms, by the
    trapezoid rule and by ``kernel.mean_q``'s Gauss quadrature."""
    cubic = kernel.CUBIC_SPLINE
    assert radial_integral(dim, lambda q: q * kernel.sigma(dim, cubic) * W(q, cubic)) == pytest.approx(mean_q,
                                                                                                       abs=1e-7)
    assert kernel.mean_q(dim, cubic) == pytest.approx(mean_q, rel=1e-13)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_mean_q_is_the_first_moment_of_every_kernel(dim, kind):
    trapezoid = radial_integral(dim, lambda q: q * kernel.sigma(dim, kind) * W(q, kind))
    assert kernel.mean_q(dim, kind) == pytest.approx(trapezoid, abs=1e-7)


def test_shape_is_two_thirds_of_the_common_form():
    q = np.linspace(0, 2, 41)
    common = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, 0.25 * (2 - q) ** 3)
    assert np.allclose(W(q, kernel.CUBIC_SPLINE), 2.0 / 3.0 * common)


def test_wendland_shapes_are_dehnen_and_alys_with_support_2h():
    """Dehnen & Aly (2012) table 1 with r = q/2: C2 (1-r)^4 (1+4r), C4 (1-r)^6 (1+6r+35/3 r^2),
    both 1 at q = 0 and with zero slope there."""
    r = np.linspace(0.0, 1.0, 51)
    np.testing.assert_allclose(W(2 * r, kernel.WENDLAND_C2), (1 - r) ** 4 * (1 + 4 * r), atol=1e-15)
    np.testing.assert_allclose(W(2 * r, kernel.WENDLAND_C4), (1 - r) ** 6 * (1 + 6 * r + 35 / 3 * r * r), atol=1e-15)
    for kind in (kernel.WENDLAND_C2, kernel.WENDLAND_C4):
        assert kernel.shape(0.0, kind) == 1.0 and kernel.shape_derivative(0.0, kind) == 0.0


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("dim", [2, 3])
def test_gradient_matches_finite_difference_and_is_antisymmetric(dim, kind):
    h, sig = 0.7, kernel.sigma(dim, kind)
    rng = np.random.default_rng(3)
    for _ in range(20):
        r_ab = rng.uniform(-1.3, 1.3, dim)
        r = np.linalg.norm(r_ab)
        grad = kernel.gradient_factor(r, h, sig, dim, kind) * r_ab
        eps = 1e-6
        fd = np.array([(kernel.value(np.linalg.norm(r_ab + eps * e), h, sig, dim, kind)
                        - kernel.value(np.linalg.norm(r_ab - eps * e), h, sig, dim, kind)) / (2 * eps)
                       for e in np.eye(dim)])
        assert np.allclose(grad, fd, atol=1e-6 * max(1.0, np.abs(fd).max()))
        grad_ba = kernel.gradient_factor(r, h, sig, dim, kind) * (-r_ab)
        assert np.array_equal(grad, -grad_ba)


@pytest.mark.parametrize("kind, at_zero", [(kernel.CUBIC_SPLINE, -2.0), (kernel.WENDLAND_C2, -5.0),
                                           (kernel.WENDLAND_C4, -14.0 / 3.0)])
def test_gradient_factor_is_finite_at_zero_and_vanishes_at_support(kind, at_zero):
    assert kernel.shape_derivative_over_q(0.0, kind) == pytest.approx(at_zero, rel=1e-15)
    assert kernel.shape_derivative_over_q(2.0, kind) == 0.0
    assert kernel.shape(2.0, kind) == 0.0
    assert kernel.shape(1.999999, kind) > 0.0


@pytest.mark.parametrize("kind", KINDS)
def test_array_forms_match_the_scalar_kernel(kind):
    """The wall tables integrate ``shape_on`` and ``shape_derivative_on``: the same kernel as the
    pair passes' scalar functions, across every branch, the knot and beyond the support (to
    round-off: the compiled ones may fuse a multiply and an add)."""
    q = np.linspace(0.0, 2.5, 1001)
    np.testing.assert_allclose(kernel.shape_on(q, kind), [kernel.shape(v, kind) for v in q], rtol=0, atol=1e-15)
    np.testing.assert_allclose(kernel.shape_derivative_on(q, kind), [kernel.shape_derivative(v, kind) for v in q],
                               rtol=0, atol=1e-14)
    np.testing.assert_allclose(kernel.shape_derivative_over_q_on(q, kind),
                               [kernel.shape_derivative_over_q(v, kind) for v in q], rtol=0, atol=1e-14)


def test_the_passes_code_for_the_cubic_spline_is_none_and_gives_the_same_kernel():
    """``pass_code``: None for the cubic spline (Numba prunes its branches), the code otherwise."""
    assert kernel.pass_code(kernel.CUBIC_SPLINE) is None
    assert kernel.pass_code(kernel.WENDLAND_C2) == kernel.WENDLAND_C2
    for q in np.linspace(0.0, 2.5, 51):
        assert kernel.shape(q, None) == kernel.shape(q, kernel.CUBIC_SPLINE)
        assert kernel.shape_derivative_over_q(q, None) == kernel.shape_derivative_over_q(q, kernel.CUBIC_SPLINE)


def test_an_unknown_kernel_is_named_in_the_error():
    with pytest.raises(ValueError, match="particles.kernel.*quintic"):
        kernel.code("quintic")
