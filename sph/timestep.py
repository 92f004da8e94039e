"""The stable time step of explicit weakly compressible SPH.

Times ``dt_factor``, from the state at the start of the step (the
accelerations of the step before for the force limit):

    dt = min( C_CFL h / (c0_max + |v|_max),   C_CFL = 0.25   Monaghan (1992); Morris et al. (1997)
              C_VISC h^2 / nu_max,           C_VISC = 0.125 Morris, Fox & Zhu (1997)
              C_FORCE sqrt(h / |a|_max) )    C_FORCE = 0.25 Monaghan (1992)

h here is the kernel's length for the step, h times ``kernel.width_ratio`` (1 for the
paper's cubic spline; Wendland's kernels are narrower at the same h).

Its own module so that the integrators and the open boundaries (whose
refill schedule needs the CFL bound) both use it without importing each
other.
"""
import math

from .jit import jit

C_CFL = 0.25
C_VISC = 0.125
C_FORCE = 0.25


@jit
def time_step(u, v, w, ax, ay, az, rho, mu_eff, h, c_max, dt_factor):
    """The stable time step of the current state (CFL, viscous and force limits)."""
    vmax2 = 0.0
    amax2 = 0.0
    nu_max = 0.0
    for i in range(u.shape[0]):
        s = u[i] * u[i] + v[i] * v[i]
        a = ax[i] * ax[i] + ay[i] * ay[i]
        if w is not None:
            s += w[i] * w[i]
            a += az[i] * az[i]
        vmax2 = max(vmax2, s)
        amax2 = max(amax2, a)
        nu_max = max(nu_max, mu_eff[i] / rho[i])
    dt = C_CFL * h / (c_max + math.sqrt(vmax2))
    if nu_max > 0.0:
        dt = min(dt, C_VISC * h * h / nu_max)
    if amax2 > 0.0:
        dt = min(dt, C_FORCE * math.sqrt(h / math.sqrt(amax2)))
    return dt * dt_factor
