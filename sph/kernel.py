"""The smoothing kernels: the paper's cubic spline (12)-(13), and Wendland's C2 and C4.

Every kernel here has support 2h: q = |r_a - r_b| / h, W = 0 for q >= 2, so
the link cells, the neighbour lists and h / r0 keep their meaning across
kernels.  ``particles.kernel`` in a scene picks one (``KERNELS``); the
passes receive ``pass_code``: None for the cubic spline, whose branches Numba
then prunes at compile time (the paper's kernel pays nothing for the choice),
else the kernel's code, a run-time number (one compiled set serves both
Wendland kernels, with one predictable branch per pair).

Cubic spline, the paper's (12):

    w(q) = (1/6)[(2-q)^3 - 4(1-q)^3]   0 <= q <= 1
         = (1/6)(2-q)^3                1 <= q <= 2

The shape printed in the paper is 2/3 of the common ``1 - 1.5 q^2 + 0.75
q^3`` form, so sigma_1 = 1, sigma_2 = 15/(7 pi), sigma_3 = 3/(2 pi).

Wendland (1995) C2 and C4, in the form and normalisation of Dehnen & Aly
(2012, MNRAS 425, 1068, table 1), with their support H = 2h, s = q/2:

    C2: w = (1 - s)^4 (1 + 4 s)              sigma_2 = 7/(4 pi), sigma_3 = 21/(16 pi)
    C4: w = (1 - s)^6 (1 + 6 s + 35/3 s^2)   sigma_2 = 9/(4 pi), sigma_3 = 495/(256 pi)

(the 3D functions, positive definite in 1-3 dimensions; sigma_1 = 3/4 and
27/32 by the same integral).  Their Fourier transforms stay positive, so
they do not pair at large h / r0 as the cubic spline does (Dehnen & Aly
section 3); the price is more neighbours at the same h.

The passes need grad_a W_ab = (dW/dr) r_ab / r.  ``gradient_factor`` returns
F with grad_a W_ab = F r_ab, F = sigma_d / h^(d+2) w'(q)/q, where

    cubic:  w'(q)/q = -2 + 1.5 q  (q <= 1),  -(2 - q)^2 / (2 q)  (1 < q <= 2)
    C2:     w'(q)/q = -5 (1 - s)^3
    C4:     w'(q)/q = -(7/3) (1 - s)^5 (2 + 5 q)

all finite at q = 0, so no pair needs a special case.
"""
import math

import numpy as np

from .jit import jit

SUPPORT = 2.0  # kernel support radius in units of h, every kernel

# the scene's ``particles.kernel`` names, and the codes the passes branch on
KERNELS = ("cubic_spline", "wendland_c2", "wendland_c4")
CUBIC_SPLINE, WENDLAND_C2, WENDLAND_C4 = 0, 1, 2

_SIGMA = {
    CUBIC_SPLINE: {1: 1.0, 2: 15.0 / (7.0 * math.pi), 3: 3.0 / (2.0 * math.pi)},
    WENDLAND_C2: {1: 0.75, 2: 7.0 / (4.0 * math.pi), 3: 21.0 / (16.0 * math.pi)},
    WENDLAND_C4: {1: 27.0 / 32.0, 2: 9.0 / (4.0 * math.pi), 3: 495.0 / (256.0 * math.pi)},
}


def code(name: str) -> int:
    """The code of kernel ``name`` (one of ``KERNELS``)."""
    if name not in KERNELS:
        raise ValueError(f"particles.kernel must be one of {', '.join(KERNELS)}, got {name!r}")
    return KERNELS.index(name)


def pass_code(kind: int):
    """What the Numba passes take for kernel ``kind``: None for the cubic spline (pruned), else the code."""
    return None if kind == CUBIC_SPLINE else kind


def sigma(dim: int, kind: int) -> float:
    """Normalisation constant sigma_d of kernel ``kind`` ((12) for the cubic spline)."""
    return _SIGMA[kind][dim]


@jit
def _cubic_shape(q):
    if q < 1.0:
        return ((2.0 - q) ** 3 - 4.0 * (1.0 - q) ** 3) / 6.0
    if q < 2.0:
        return (2.0 - q) ** 3 / 6.0
    return 0.0


@jit
def _cubic_derivative_over_q(q):
    if q < 1.0:
        return -2.0 + 1.5 * q
    if q < 2.0:
        return -0.5 * (2.0 - q) ** 2 / q
    return 0.0


@jit
def shape(q, kind):
    """Unnormalised kernel shape w(q): (12) for the cubic spline (``kind`` None or ``CUBIC_SPLINE``)."""
    if kind is None:
        return _cubic_shape(q)
    if kind == CUBIC_SPLINE:
        return _cubic_shape(q)
    if q >= 2.0:
        return 0.0
    s = 0.5 * q
    if kind == WENDLAND_C2:
        return (1.0 - s) ** 4 * (1.0 + 4.0 * s)
    return (1.0 - s) ** 6 * (1.0 + 6.0 * s + 35.0 / 3.0 * s * s)


@jit
def shape_derivative(q, kind):
    """dw/dq: the radial part of (13) for the cubic spline."""
    return q * shape_derivative_over_q(q, kind)


@jit
def shape_derivative_over_q(q, kind):
    """w'(q)/q, finite at q = 0 (-2, -5, -14/3); ``kind`` None is the cubic spline, as ``shape``."""
    if kind is None:
        return _cubic_derivative_over_q(q)
    if kind == CUBIC_SPLINE:
        return _cubic_derivative_over_q(q)
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    if kind == WENDLAND_C2:
        return -5.0 * t * t * t
    return -7.0 / 3.0 * t ** 5 * (2.0 + 5.0 * q)


def shape_on(q, kind):
    """``shape`` on an array: the wall tables' integrands, in numpy (no compile, no Python loop
    over points; tests/test_kernel.py checks it against the scalar form)."""
    q = np.asarray(q, float)
    inside = q < 2.0
    if kind == CUBIC_SPLINE:
        w = np.where(q < 1.0, ((2.0 - q) ** 3 - 4.0 * (1.0 - q) ** 3) / 6.0, (2.0 - q) ** 3 / 6.0)
    elif kind == WENDLAND_C2:
        s = 0.5 * q
        w = (1.0 - s) ** 4 * (1.0 + 4.0 * s)
    else:
        s = 0.5 * q
        w = (1.0 - s) ** 6 * (1.0 + 6.0 * s + 35.0 / 3.0 * s * s)
    return np.where(inside, w, 0.0)


def shape_derivative_over_q_on(q, kind):
    """``shape_derivative_over_q`` on an array, as ``shape_on``."""
    q = np.asarray(q, float)
    t = 1.0 - 0.5 * q
    if kind == CUBIC_SPLINE:
        with np.errstate(divide="ignore", invalid="ignore"):
            f = np.where(q < 1.0, -2.0 + 1.5 * q, -0.5 * (2.0 - q) ** 2 / q)
    elif kind == WENDLAND_C2:
        f = -5.0 * t**3
    else:
        f = -7.0 / 3.0 * t**5 * (2.0 + 5.0 * q)
    return np.where(q < 2.0, f, 0.0)


def shape_derivative_on(q, kind):
    """``shape_derivative`` on an array, as ``shape_on``."""
    q = np.asarray(q, float)
    return q * shape_derivative_over_q_on(q, kind)


def moment(dim: int, kind: int, power: int) -> float:
    """<q^power> = int q^power W dV (h = 1), by Gauss-Legendre quadrature on each polynomial
    piece of the kernel: exact to round-off."""
    nodes, weights = np.polynomial.legendre.leggauss(24)
    pieces = [(0.0, 1.0), (1.0, 2.0)] if kind == CUBIC_SPLINE else [(0.0, 2.0)]
    total = 0.0
    for a, b in pieces:
        q = 0.5 * (b - a) * nodes + 0.5 * (a + b)
        shell = {1: 2.0 * np.ones_like(q), 2: 2.0 * math.pi * q, 3: 4.0 * math.pi * q**2}[dim]
        total += 0.5 * (b - a) * np.sum(weights * shell * q**power * shape_on(q, kind))
    return float(sigma(dim, kind) * total)


def mean_q(dim: int, kind: int) -> float:
    """<q> = int q W dV (h = 1), which fixes the viscous term's continuum C_mu
    (``viscosity.continuum_constant``): 5/7 and 31/35 for the cubic spline in 2D and 3D."""
    return moment(dim, kind, 1)


def width_ratio(dim: int, kind: int) -> float:
    """The kernel's width against the cubic spline's at the same h: sigma_W / sigma_cubic, sigma^2 =
    <r^2> / d the kernel's variance.  Dehnen & Aly (2012, section 2.2) measure a kernel's resolution
    by sigma, not by its support, which all kernels here share; the time step's length scale is h
    times this (``timestep``), so the paper's cubic spline keeps h and a narrower kernel at the
    same h gets its proportionally smaller step."""
    return math.sqrt(moment(dim, kind, 2) / moment(dim, CUBIC_SPLINE, 2))


@jit
def value(r, h, sigma_d, dim, kind):
    """W(r, h): (12) for the cubic spline."""
    return sigma_d / h**dim * shape(r / h, kind)


@jit
def gradient_factor(r, h, sigma_d, dim, kind):
    """F with grad_a W_ab = F * (r_a - r_b): (13) for the cubic spline."""
    return sigma_d / h ** (dim + 2) * shape_derivative_over_q(r / h, kind)
