"""Stability options for the density field: delta-SPH diffusion and the density floor.

Both are off by default (the paper has neither); a scene switches them on
under ``physics`` and the dam-break stability study measures what they do.

delta-SPH density diffusion (``physics.density_diffusion: {delta, hydrostatic}``)
    Molteni & Colagrossi (2009), Comput. Phys. Commun. 180, 861-872: a
    diffusive term added to the continuity equation (9),

        drho_a/dt += delta h c0 sum_b psi_ab . grad_a W_ab  V_b,
        psi_ab = 2 (rho_a - rho_b) r_ab / |r_ab|^2,   V_b = m_b / rho_b,

    i.e. delta h c0 times Brookshaw's Laplacian of rho.  delta = 0.1 is the
    value Molteni & Colagrossi (2009) and Antuono et al. (2010, 2012)
    recommend (``DELTA``).  It damps the high-frequency density noise of
    weakly compressible SPH; it is O(h^2) in the interior.
    Near the free surface and walls the truncated sum does not vanish on a
    hydrostatic column: it diffuses the hydrostatic density gradient itself
    and the column creeps.  ``hydrostatic: true`` removes that part
    (Fourtakas, Dominguez, Vacondio & Rogers 2019, Comput. Fluids 190,
    346-361): psi uses rho_ab - rho_ab^H with

        rho_ab^H = rho_0 ((1 + rho_0 (g . r_ab) / B)^(1/gamma) - 1)
                 ~ rho_0 (g . r_ab) / c0^2

    (gamma B = rho_0 c0^2).  The linear form is used: the two differ by
    O((rho_0 g 2h / B)^2) ~ 1e-6 for c0 = 10 x the largest speed, and the
    linear form needs no power per pair.  Antuono et al. (2012)'s
    renormalised-gradient correction would need an extra neighbour pass and
    is not implemented.
    Two phases: only pairs of the same phase diffuse (the density jump at
    the interface is physical), with that phase's rho_0 and c0.

density floor (``physics.density_floor: true``)
    After every density update rho_a = max(rho_a, rho_0), so p_a >= 0
    from (11).  This is the correction Hughes & Graham (2010), J. Hydraul.
    Res. 48 (sup1), 105-117 apply to boundary particles, applied here to the
    fluid: in a stretching free-surface jet the continuity equation with a
    truncated kernel lowers the density (the missing half of the support
    undercounts div v normal to the surface), so the Tait pressure goes
    negative, the jet pulls itself into clumps (tensile instability) and the
    density leaves the band.  A free surface is at p = 0 (atmospheric), so
    the floor removes tension that the free-surface fluid cannot have; the
    price is that the bulk cannot carry tension either (no rarefaction below
    p = 0).  Mass is untouched: only the density, hence the volume m/rho,
    of under-dense particles changes.
    ``density_floor: [water]`` floors the listed phases only: trapped air
    must expand back after a compression, which a floor at rho_0 forbids
    (it only ratchets up, until the trapped air leaves its density band:
    validation/benchmarks/dam_break_stability, docs/findings/dam_break_obstacle.md).
"""
from collections import namedtuple

import numpy as np

from .jit import jit, jit_parallel, prange

DELTA = 0.1  # Molteni & Colagrossi (2009); Antuono et al. (2010), Comput. Phys. Commun. 181, 532-549


# The term's group for the continuity pass (``forces.continuity_gradient``; None when off):
# ``coefficient`` 2 delta h; per phase its c0 and hydrostatic part rho_0/c0^2 (zeros: no
# hydrostatic correction); ``gravity`` as a 3-vector (z = 0 in 2D).
Diffusion = namedtuple("Diffusion", "coefficient phase_c0 rho0_over_c02 gravity")


def group(coefficient, phase_c0, rho0_over_c02, gravity) -> Diffusion | None:
    """The ``Diffusion`` group, or None when ``coefficient`` is None (delta-SPH off)."""
    if coefficient is None:
        return None
    g = np.zeros(3)
    g[:len(gravity)] = gravity
    return Diffusion(float(coefficient), np.asarray(phase_c0, float), np.asarray(rho0_over_c02, float), g)


@jit
def pair(D, phase, i, j, rho_a, rho_b, mF, dx, dy, dz):
    """Pair (a = i, b = j)'s delta-SPH share of drho_a/dt, between particles of the same phase
    only, with that phase's c0 and hydrostatic part; ``mF`` = m_b F_ab (grad_a W_ab = F_ab r_ab),
    (dx, dy, dz) = r_ab (dz = 0 in 2D)."""
    k = phase[i]
    if phase[j] != k:
        return 0.0
    g_dot_r = D.gravity[0] * dx + D.gravity[1] * dy + D.gravity[2] * dz
    return diffusion_pair(D.coefficient * D.phase_c0[k], rho_a, rho_b, mF / rho_b, D.rho0_over_c02[k], g_dot_r)


@jit
def diffusion_pair(coef, rho_a, rho_b, mF_over_rho_b, rho0_over_c02, g_dot_r):
    """One pair's delta-SPH term: coef (rho_a - rho_b - rho_ab^H) V_b F_ab, coef = 2 delta h c0.

    ``mF_over_rho_b`` = m_b F_ab / rho_b with grad_a W_ab = F_ab r_ab;
    ``rho0_over_c02`` = rho_0 / c0^2 (0 for no hydrostatic correction);
    ``g_dot_r`` = g . r_ab.
    """
    return coef * (rho_a - rho_b - rho0_over_c02 * g_dot_r) * mF_over_rho_b


@jit
def apply_floor(rho, phase, phase_rho0, floor):
    """rho_a = max(rho_a, rho_0 of its phase) for the phases where ``floor`` (one flag per phase)
    is true: p >= 0 from (11); ``floor`` None: off."""
    if floor is not None:
        _floor(rho, phase, phase_rho0, floor)


@jit_parallel
def _floor(rho, phase, phase_rho0, floor):
    for i in prange(rho.shape[0]):
        k = phase[i]
        if floor[k] and rho[i] < phase_rho0[k]:
            rho[i] = phase_rho0[k]
