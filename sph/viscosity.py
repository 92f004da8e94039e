"""Kajtar-Monaghan viscosity, the paper's (7), with sub-filter viscosity (14).

    Pi_ab = - C_mu  mu_ab / (rho_a rho_b)
            * (v_a - v_b).(r_a - r_b) / (h sqrt(|r_a - r_b|^2 + 0.01 h^2))

Convention settled here: mu_ab is the *harmonic mean* of the effective
viscosities, mu_ab = 2 mu_a mu_b / (mu_a + mu_b) with mu = mu_molecular +
mu_t (14), which equals mu for one fluid.  (The paper prints
mu_a mu_b / (mu_a + mu_b), half of this, which would double every C_mu.)

C_mu from the continuum limit (second-order Taylor expansion of v, isotropic
fourth moment of the kernel gradient, divergence-free v):

    C_mu = 2 d (d + 2) / ((d + 1) <q>),   <q> = integral of q W over the support

For the cubic spline <q> = 5/7 (2D) and 31/35 (3D): C_mu = 112/15 in 2D (the
value Kajtar & Monaghan 2008 quote) and 525/62 ~ 8.47 in 3D.

Discrete correction (``physics.lattice_correction``).  The particle sums
fall short of the continuum integral, by an amount that depends on how the
particles are arranged.  For the shear field u = y^2 with the continuum C_mu
at h = 1.3 r0 (2D / 3D):

- ``lattice``: a regular square/cubic lattice, 0.962 / 0.954 of nu lap v;
- ``sheared``: the same lattice with every row parallel to the wall slid by
  an arbitrary amount along the flow, which is what a wall-bounded shear flow
  does to it within a fraction of a viscous time: averaging over the slide
  turns the sum along the flow into an integral (the particle's own row
  stays discrete): 0.971 / 0.975;
- ``none``: the continuum constant; right in expectation for disordered
  particles (random positions give the integral), 0.995 with the regulariser;
- ``local``: per particle, the ratio its own neighbours deliver for its own
  flow (``local_ratio``: the fourth moment of the neighbourhood along the
  particle's velocity gradient (16), over the continuum's), so whatever the
  arrangement is now; a pair then uses 2 mu / (c_a + c_b), symmetric, so
  momentum is still conserved.  Exact for shear on any point-symmetric
  arrangement (tests/test_viscous_local.py: rows slid by r0/2).  Cost: the
  velocity gradient in the continuity pass and a second visit of each
  particle's listed neighbours.

``constant`` divides C_mu by the ratio of the chosen arrangement, computed
from the discrete sums at the scene's own h/r0 (not fitted to any
benchmark); ``local`` uses the continuum constant and its per-particle
ratio.  The default is ``lattice``.  Why ``lattice`` misses in 3D: in a run
the rows slide past each other by different fractions of r0, so the moment
x^2 y^2 of a row's neighbourhood is not the lattice's, and ``local`` follows
it; the laminar channel's errors with each choice, and why the 2D scene keeps
``lattice``: docs/findings/laminar_channel.md.
tests/test_forces.py checks each ratio against the Numba pass itself.
"""
from __future__ import annotations

import functools
import math
from collections import namedtuple

import numpy as np

from . import kernel
from .jit import jit

REGULARISER = 0.01  # the + 0.01 h^2 of (7): avoids the singularity at r_a = r_b


def continuum_constant(dim: int, kind: int) -> float:
    """C_mu of the continuum limit, for the harmonic-mean convention: 2 d (d+2) / ((d+1) <q>),
    <q> = int q W dV of kernel ``kind`` (``kernel.mean_q``; 5/7 and 31/35 for the cubic spline)."""
    if dim not in (2, 3):
        raise ValueError(f"dimension must be 2 or 3, got {dim}")
    return 2.0 * dim * (dim + 2) / ((dim + 1) * kernel.mean_q(dim, kind))


def lattice_offsets(dim: int, h_over_r0: float) -> np.ndarray:
    """Lattice points (units of r0) within the kernel support of the origin."""
    n = int(math.ceil(kernel.SUPPORT * h_over_r0)) + 1
    axes = [np.arange(-n, n + 1, dtype=float)] * dim
    pts = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)
    r = np.linalg.norm(pts, axis=1)
    return pts[(r < kernel.SUPPORT * h_over_r0) & (r > 0)]


def operator_on_lattice(dim: int, h_over_r0: float, C_mu: float, kind: int, nu: float = 1.0) -> np.ndarray:
    """The viscous acceleration of (7)/(8) at a lattice particle for u_x = y^2.

    Unit spacing, unit density, m_b/rho_b = 1.  The exact answer is
    nu laplacian(v) = (2 nu, 0[, 0]).
    """
    h = h_over_r0
    rb = lattice_offsets(dim, h_over_r0)
    r_ab = -rb                                   # r_a - r_b with a at the origin
    v_ab = np.zeros_like(rb)
    v_ab[:, 0] = -rb[:, 1] ** 2                  # v_a - v_b, v_a = 0
    r2 = np.sum(r_ab**2, axis=1)
    F = gradient_factors(dim, h, np.sqrt(r2), kind)
    vdotr = np.sum(v_ab * r_ab, axis=1)
    Pi = -C_mu * nu * vdotr / (h * np.sqrt(r2 + REGULARISER * h * h))
    return -np.sum((Pi * F)[:, None] * r_ab, axis=0)


@functools.lru_cache(maxsize=None)
def lattice_ratio(dim: int, h_over_r0: float, kind: int) -> float:
    """What fraction of nu laplacian(v) the discrete sums deliver with the continuum C_mu (kernel ``kind``)."""
    a = operator_on_lattice(dim, h_over_r0, continuum_constant(dim, kind), kind)
    return float(a[0] / 2.0)


@functools.lru_cache(maxsize=None)
def sheared_lattice_ratio(dim: int, h_over_r0: float, kind: int, points_per_spacing: int = 400) -> float:
    """The lattice ratio averaged over arbitrary slides of the rows along x.

    Rows at y != 0 (and every z row in 3D) are integrated along x (midpoint
    rule, ``points_per_spacing`` per r0); the particle's own row y = 0 slides
    with it and stays discrete.
    """
    h = h_over_r0
    C = continuum_constant(dim, kind)
    reach = kernel.SUPPORT * h
    n = int(math.ceil(reach)) + 1
    rows = np.arange(-n, n + 1, dtype=float)
    xs = (np.arange(-n * points_per_spacing, n * points_per_spacing) + 0.5) / points_per_spacing
    total = 0.0
    zs = rows if dim == 3 else np.zeros(1)
    for yb in rows:
        for zb in zs:
            if yb == 0.0:
                x = rows[rows != 0.0] if zb == 0.0 else rows
                weight = 1.0
            else:
                x = xs
                weight = 1.0 / points_per_spacing
            r2 = x * x + yb * yb + zb * zb
            keep = r2 < reach * reach
            x, r2 = x[keep], r2[keep]
            if x.size == 0:
                continue
            F = gradient_factors(dim, h, np.sqrt(r2), kind)
            # as in operator_on_lattice: v_ab = (-yb^2, 0, 0), r_ab = -(x, yb, zb)
            vdotr = yb * yb * x
            Pi = -C * vdotr / (h * np.sqrt(r2 + REGULARISER * h * h))
            total += weight * np.sum(-Pi * F * (-x))
    return float(total / 2.0)


def gradient_factors(dim, h, r, kind):
    """F(r) with grad_a W_ab = F r_ab, for an array of distances, kernel ``kind`` (in numpy, as
    ``kernel.gradient_factor``)."""
    q = np.atleast_1d(np.asarray(r, float)) / h
    return kernel.sigma(dim, kind) / h ** (dim + 2) * kernel.shape_derivative_over_q_on(q, kind)


ARRANGEMENTS = ("sheared", "lattice", "none", "local")


def constant(dim: int, h_over_r0: float, lattice_correction: str, kind: int) -> float:
    """The C_mu a scene uses: the continuum value divided by the discrete ratio of the arrangement."""
    C = continuum_constant(dim, kind)
    if lattice_correction == "lattice":
        return C / lattice_ratio(dim, h_over_r0, kind)
    if lattice_correction == "sheared":
        return C / sheared_lattice_ratio(dim, h_over_r0, kind)
    if lattice_correction in ("none", "local"):   # local: per particle, see local_ratio
        return C
    raise ValueError(f"lattice_correction {lattice_correction!r} unknown; supported: {', '.join(ARRANGEMENTS)}")


# local correction: how cut a neighbourhood may be (its isotropic fourth moment
# over the continuum's) and still be corrected by its own moments; a project
# choice between the interior (0.99-1.02 at h = 1.3 r0, lattice or sheared)
# and the first row at a wall or free surface (~0.5); the second row, 1.5 r0
# from a wall, has ~0.93 and counts as interior.  Between the two the ratio
# blends linearly into the lattice value.
COMPLETE = 0.9
CUT = 0.8
# weight of the isotropic moment in the local ratio, so that a flow without
# strain (rigid rotation: (r.G.r) = 0) has a defined ratio; 1 % moves the
# ratio of a shear flow by 1 % of the lattice's anisotropy (< 0.1 %)
ISOTROPIC_SHARE = 0.01


@jit
def local_ratio(T, T_iso, dim, g00, g01, g02, g10, g11, g12, g20, g21, g22, fallback, C_mu):
    """The fraction of nu lap v that particle a's own neighbours deliver for its flow (``local``).

    The second-order Taylor term of (7) at a particle is, for a field whose
    second derivatives are aligned with its gradient G (any unidirectional
    shear, u(y) in a channel), the fourth moment of its neighbours along G:

        T_G = (C_mu/2) sum_b V_b (-F) (r_ab.G.r_ab)^2 / (h s_ab),

    which in the continuum is (tr G)^2 + 2 |sym G|^2 (the isotropic fourth
    moment).  Their ratio is the correction for the arrangement actually
    present; the lattice option is its value on a square/cubic lattice with
    G = (du/dy) e_x e_y.  ``T``, ``T_iso``: the sums without C_mu/2, with
    (r.G.r)^2 and r^4.  Where the isotropic moment shows a cut neighbourhood
    (a wall, whose shear the wall layer supplies, or a free surface) the
    ratio falls back to ``fallback`` (the lattice value), through a linear
    blend between ``CUT`` and ``COMPLETE``.  ``C_mu`` the kernel's continuum constant
    (``continuum_constant``, the scene's C_mu under ``local``).
    """
    half_C = 0.5 * C_mu
    m4 = half_C * T_iso / (dim * (dim + 2))
    g2 = (g00 * g00 + g01 * g01 + g02 * g02 + g10 * g10 + g11 * g11 + g12 * g12
          + g20 * g20 + g21 * g21 + g22 * g22)
    if g2 > 0.0:
        tr = g00 + g11 + g22
        s2 = (g00 * g00 + g11 * g11 + g22 * g22 + 0.5 * ((g01 + g10) ** 2 + (g02 + g20) ** 2 + (g12 + g21) ** 2))
        b = ISOTROPIC_SHARE * g2
        local = (half_C * T + b * m4) / (tr * tr + 2.0 * s2 + b)
    else:
        local = fallback
    if m4 >= COMPLETE:
        return local
    if m4 <= CUT:
        return fallback
    lam = (m4 - CUT) / (COMPLETE - CUT)
    return lam * local + (1.0 - lam) * fallback


# The ``local`` correction's group for the continuity pass (``forces.continuity_gradient``):
# each particle's ratio ``c`` (written), the lattice value where the neighbourhood is cut, and
# the kernel's continuum C_mu (``continuum_constant``).
Local = namedtuple("Local", "c fallback C_mu")


def local_group(visc_c, fallback, C_mu):
    """``Local`` from the particle field visc_c, or None where the correction is off; ``C_mu``
    the continuum constant (the run's C_mu: ``constant`` returns it under ``local``)."""
    if visc_c is None:
        return None
    return Local(visc_c, fallback, C_mu)


@jit
def store_local(visc, i, T, T_iso, dim, G):
    """Particle i's ratio ``local_ratio`` from its moments and velocity gradient G (9-tuple)."""
    visc.c[i] = local_ratio(T, T_iso, dim, G[0], G[1], G[2], G[3], G[4], G[5], G[6], G[7], G[8], visc.fallback,
                              visc.C_mu)


@jit
def kajtar_monaghan(mu_a, mu_b, rho_a, rho_b, vdotr, r2, h, C_mu):
    """Pi_ab of (7)/(14) for effective viscosities mu_a, mu_b (molecular + sub-filter)."""
    # the harmonic mean written out, so that a pair costs one division
    return -C_mu * 2.0 * mu_a * mu_b * vdotr / (
        (mu_a + mu_b) * rho_a * rho_b * h * math.sqrt(r2 + REGULARISER * h * h)
    )


@jit
def monaghan_artificial(alpha, c_ab, rho_ab, vdotr, r2, h):
    """Monaghan (1992) artificial viscosity, alpha term only, for approaching pairs.

    Used only by the free-slip comparison variant of the dam break, where the
    paper contrasts its wall model with 'large artificial viscosity'.
    """
    if vdotr >= 0.0:
        return 0.0
    mu_ab = h * vdotr / (r2 + REGULARISER * h * h)
    return -alpha * c_ab * mu_ab / rho_ab
