"""Cubic-spline kernel, the paper's equations (12) and (13).

    W(q) = sigma_d / h^d * { (1/6)[(2-q)^3 - 4(1-q)^3]   0 <= q <= 1
                            { (1/6)(2-q)^3                1 <= q <= 2
                            { 0                           q > 2

with q = |r_a - r_b| / h and support 2h.  The shape printed in the paper is
2/3 of the common ``1 - 1.5 q^2 + 0.75 q^3`` form, so the normalisation is
sigma_1 = 1, sigma_2 = 15/(7 pi), sigma_3 = 3/(2 pi) (checked by quadrature
in tests/test_kernel.py).

The neighbour passes need grad_a W_ab = (dW/dr) r_ab / r.  ``gradient_factor``
returns F(q) with grad_a W_ab = F(q) * r_ab, where

    F(q) = sigma_d / h^(d+2) * w'(q)/q,
    w'(q)/q = -2 + 1.5 q              (q <= 1)
            = -(2 - q)^2 / (2 q)      (1 < q <= 2)

which is smooth at q = 0, so no pair needs a special case.
"""
import math

import numpy as np

from .jit import jit

SUPPORT = 2.0  # kernel support radius in units of h


def sigma(dim: int) -> float:
    """Normalisation constant sigma_d of the cubic spline (12)."""
    return {1: 1.0, 2: 15.0 / (7.0 * math.pi), 3: 3.0 / (2.0 * math.pi)}[dim]


@jit
def shape(q):
    """Unnormalised kernel shape w(q) of (12)."""
    if q < 1.0:
        return ((2.0 - q) ** 3 - 4.0 * (1.0 - q) ** 3) / 6.0
    if q < 2.0:
        return (2.0 - q) ** 3 / 6.0
    return 0.0


@jit
def shape_derivative(q):
    """dw/dq of (12), i.e. the radial part of (13)."""
    if q < 1.0:
        return -2.0 * q + 1.5 * q * q
    if q < 2.0:
        return -0.5 * (2.0 - q) ** 2
    return 0.0


def shape_on(q):
    """``shape`` on an array: the wall tables' integrands, in numpy (no compile, no Python loop
    over points; tests/test_kernel.py checks it against the scalar form)."""
    q = np.asarray(q, float)
    return np.where(q < 1.0, ((2.0 - q) ** 3 - 4.0 * (1.0 - q) ** 3) / 6.0,
                    np.where(q < 2.0, (2.0 - q) ** 3 / 6.0, 0.0))


def shape_derivative_on(q):
    """``shape_derivative`` on an array, as ``shape_on``."""
    q = np.asarray(q, float)
    return np.where(q < 1.0, -2.0 * q + 1.5 * q * q, np.where(q < 2.0, -0.5 * (2.0 - q) ** 2, 0.0))


@jit
def shape_derivative_over_q(q):
    """w'(q)/q, finite at q = 0 (= -2)."""
    if q < 1.0:
        return -2.0 + 1.5 * q
    if q < 2.0:
        return -0.5 * (2.0 - q) ** 2 / q
    return 0.0


@jit
def value(r, h, sigma_d, dim):
    """W(r, h) of (12)."""
    return sigma_d / h**dim * shape(r / h)


@jit
def gradient_factor(r, h, sigma_d, dim):
    """F with grad_a W_ab = F * (r_a - r_b), from (13)."""
    return sigma_d / h ** (dim + 2) * shape_derivative_over_q(r / h)
