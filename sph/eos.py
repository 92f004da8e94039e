"""Tait equation of state, the paper's (11), one set of constants per phase.

    p = B ((rho/rho_0)^gamma - 1),   B = rho_0 c0^2 / gamma

gamma = 7 for water (Monaghan 1994); c0 about 10 x the largest expected
speed, so that |rho/rho_0 - 1| stays near 1 % (Monaghan 1992, 2005).

Air (``phases.air.gamma``): 1.4, the adiabatic exponent of a diatomic ideal
gas, as Colagrossi & Landrini (2003, J. Comput. Phys. 191, 448-475, sec. 2)
give their air phase; the scenes' default stays 7 (the paper's one equation
for both phases) unless a scene sets it.

Background pressure (``physics.background_pressure``, Pa): p_b added to every
phase's pressure, p = B((rho/rho_0)^gamma - 1) + p_b, the common form in
multiphase WCSPH (Colagrossi & Landrini 2003; TrixiParticles' and LAMMPS's
multiphase Tait equations carry the same term).  Expanded air behind a
falling jet or in a cavity's low-pressure core then stays in compression
instead of tension (tensile instability); a uniform p_b exerts no force on
a complete neighbourhood, nor at a wall (the mirror support restores it),
but pushes outwards wherever a kernel is cut by a free surface, so it only
suits scenes without one (a closed tank full of water and air).  Snapshots
write the gauge pressure p - p_b (attribute ``background_pressure``).

It is not free here: a uniform p_b exerts no force only where the kernel
sums are exact; their errors (a particle arrangement off the lattice, the
wall support's continuum integral against the discrete sums) times p_b/rho
drive the particles, air most (rho_air ~ 1 kg/m3); a p_b of the order of
real air's B (which would make (11) with gamma = 1.4 the adiabatic law
p_b (rho/rho_0)^1.4) blows up (tests/test_eos.py; the measurements in
docs/findings/solver.md).  The default is 0.
"""

from .jit import jit, jit_parallel, prange


def tait_B(rho0: float, c0: float, gamma: float) -> float:
    """B = rho_0 c0^2 / gamma of (11)."""
    return rho0 * c0 * c0 / gamma


@jit
def tait_pressure(rho, rho0, B, gamma):
    """p(rho) of (11)."""
    return B * ((rho / rho0) ** gamma - 1.0)


@jit
def tait_density(p, rho0, B, gamma):
    """Inverse of (11): the density that gives pressure p."""
    return rho0 * (1.0 + p / B) ** (1.0 / gamma)


@jit_parallel
def pressures(rho, phase, phase_rho0, phase_B, phase_gamma, p_background, p):
    """p_a for every particle from its own phase's constants, plus the background pressure."""
    for i in prange(rho.shape[0]):
        k = phase[i]
        p[i] = tait_pressure(rho[i], phase_rho0[k], phase_B[k], phase_gamma[k]) + p_background
