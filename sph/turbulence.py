"""Smagorinsky sub-filter viscosity, the paper's (15) and (16).

    mu_t,a / rho_a = C_S h^2 |S_a|,   S_a = (grad v_a + grad v_a^T) / 2       (15)
    grad v_a = sum_b m_b (v_b - v_a) / rho_b  (x)  grad_a W_ab                (16)

Sign convention of (16): (grad v)_ij = d v_i / d x_j is
sum_b V_b (v_b - v_a)_i (grad_a W_ab)_j.  With grad_a W_ab = F (r_a - r_b)
and F < 0 this is exact for a linear field in the interior of a lattice
(tests/test_forces.py).

Norm: |S| = sqrt(2 S_ij S_ij), the usual Smagorinsky norm.  C_S multiplies
h^2 directly, so it plays the role of (C_s Delta / h)^2 of the classical
model: C_s = 0.1 with a filter width Delta = h gives C_S = 0.01, the default
(Deardorff 1970's C_s ~ 0.1 for channel flow).
"""
import math
from collections import namedtuple

from .jit import jit

DEFAULT_C_S = 0.01


# The term's group for the continuity pass (``forces.continuity_gradient``): nu_t per particle
# (written) and C_S; None without LES.
LES = namedtuple("LES", "nu_t C_S")


def les_group(nu_t, C_S):
    """``LES`` from the particle field nu_t, or None where the scene has no LES (nu_t None)."""
    if nu_t is None:
        return None
    return LES(nu_t, C_S)


@jit
def store_nu_t(les, i, G, h, dim):
    """Particle i's nu_t (15) from its velocity gradient G (``strain_rate_norm``)."""
    les.nu_t[i] = smagorinsky_nu_t(les.C_S, h, strain_rate_norm(G, dim))


@jit
def strain_rate_norm(G, dim):
    """|S| of the velocity gradient G = (g00, g01, g02, g10, ..., g22) (2D: the 2 x 2 block)."""
    if dim == 2:
        return strain_rate_norm_2d(G[0], G[1], G[3], G[4])
    return strain_rate_norm_3d(G[0], G[1], G[2], G[3], G[4], G[5], G[6], G[7], G[8])


@jit
def strain_rate_norm_2d(g00, g01, g10, g11):
    """|S| = sqrt(2 S:S) from the 2D velocity gradient."""
    s01 = 0.5 * (g01 + g10)
    return math.sqrt(2.0 * (g00 * g00 + g11 * g11 + 2.0 * s01 * s01))


@jit
def strain_rate_norm_3d(g00, g01, g02, g10, g11, g12, g20, g21, g22):
    """|S| = sqrt(2 S:S) from the 3D velocity gradient."""
    s01 = 0.5 * (g01 + g10)
    s02 = 0.5 * (g02 + g20)
    s12 = 0.5 * (g12 + g21)
    return math.sqrt(2.0 * (g00 * g00 + g11 * g11 + g22 * g22 + 2.0 * (s01 * s01 + s02 * s02 + s12 * s12)))


@jit
def smagorinsky_nu_t(C_S, h, strain_norm):
    """nu_t = mu_t / rho of (15)."""
    return C_S * h * h * strain_norm
