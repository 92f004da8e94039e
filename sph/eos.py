"""Tait equation of state, the paper's (11), one set of constants per phase.

    p = B ((rho/rho_0)^gamma - 1),   B = rho_0 c0^2 / gamma

gamma = 7 for water (Monaghan 1994); c0 about 10 x the largest expected
speed, so that |rho/rho_0 - 1| stays near 1 % (Monaghan 1992, 2005).
"""
import numpy as np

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
def pressures(rho, phase, phase_rho0, phase_B, phase_gamma, p):
    """p_a for every particle from its own phase's constants."""
    for i in prange(rho.shape[0]):
        k = phase[i]
        p[i] = tait_pressure(rho[i], phase_rho0[k], phase_B[k], phase_gamma[k])
