"""Time integration: one evaluation of all rates, and the two schemes.

``evaluate`` is the whole right-hand side of (8)-(10) for the current
state: periodic wrap, link-cell sort, wall geometry, pressures (11), the
velocity-gradient pass (16) when LES (15) or the wall layer needs it, the
momentum/continuity pass (7)-(9), the wall terms (17) and gravity.

Schemes (``numerics.integrator``):

``euler``  (the paper's first-order scheme)
    v^{n+1} = v^n + dt a^n,  r^{n+1} = r^n + dt v^{n+1},  rho^{n+1} = rho^n + dt Drho^n
    (the symplectic form of explicit Euler: positions move with the new velocity).
``predictor_corrector``  (second order, two evaluations per step)
    midpoint rule: the rates at t + dt/2 from a half Euler step advance the
    state from t (the "symplectic" scheme of DualSPHysics in kick-drift form).

Time step, recomputed every step from the current state, times ``dt_factor``:

    dt = min( C_CFL h / (c0_max + |v|_max),   C_CFL = 0.25   Monaghan (1992); Morris et al. (1997)
              C_VISC h^2 / nu_max,           C_VISC = 0.125 Morris, Fox & Zhu (1997)
              C_FORCE sqrt(h / |a|_max) )    C_FORCE = 0.25 Monaghan (1992)

All of it runs in Numba: ``advance`` takes up to ``max_steps`` steps or
stops exactly on ``t_stop``, so Python only sees chunks of steps.
"""
import math

import numpy as np

from . import boundaries, eos, forces, neighbours, walls
from .jit import jit

EULER, PREDICTOR_CORRECTOR = 0, 1
INTEGRATORS = {"euler": EULER, "predictor_corrector": PREDICTOR_CORRECTOR}

C_CFL = 0.25
C_VISC = 0.125
C_FORCE = 0.25
DT_COLLAPSE = 1e-3  # a step below this fraction of the first step counts as collapsed

# status codes returned by ``advance``
RUNNING, REACHED, NON_FINITE, DENSITY, INSIDE_WALL, DT_COLLAPSED = 0, 1, 2, 3, 4, 5


@jit
def _sort(x, y, z, u, v, w, rho, mass, phase, pid, extra, tmpf, tmpi, lo, width, n):
    order, start = neighbours.bin_and_sort(x, y, z, lo, width, n)
    for a in (x, y, u, v, rho, mass):
        neighbours.permute(a, order, tmpf)
    if z is not None:
        neighbours.permute(z, order, tmpf)
        neighbours.permute(w, order, tmpf)
    for r in range(extra.shape[0]):
        neighbours.permute(extra[r], order, tmpf)
    neighbours.permute(phase, order, tmpi)
    neighbours.permute(pid, order, tmpi)
    return start


@jit
def evaluate(x, y, z, u, v, w, rho, mass, phase, pid, extra,
             ax, ay, az, drho, p, mu_eff, nu_t, rn, nxw, nyw, nzw, sx, sy, sz, signed, div_t,
             pairs, tmpf, tmpi,
             lo, width, n, periodic, length, max_ranges,
             treatment, segments, planes, boxes, table, hb, r0, D_repulsive,
             h, sigma_d, C_mu, av_alpha, c_av, C_S, gravity,
             phase_rho0, phase_B, phase_gamma, phase_mu, phase_nu):
    """All rates for the current state; returns the index of a particle inside a wall or -1."""
    dim = 2 if z is None else 3
    for a, pos in enumerate((x, y)):
        if periodic[a]:
            boundaries.wrap_periodic(pos, lo[a], length[a])
    if z is not None and periodic[2]:
        boundaries.wrap_periodic(z, lo[2], length[2])
    start = _sort(x, y, z, u, v, w, rho, mass, phase, pid, extra, tmpf, tmpi, lo, width, n)
    cell = neighbours.sorted_cells(start)
    ranges, shifts, count = neighbours.cell_ranges(start, n, periodic, length, dim, max_ranges)

    has_walls = segments.shape[0] + planes.shape[0] + boxes.shape[0] > 0
    inside = -1
    if has_walls:
        walls.geometry(x, y, z, segments, planes, boxes, h, table, rn, nxw, nyw, nzw, sx, sy, sz, signed)
        for i in range(x.shape[0]):
            if signed[i] < 0.0:
                inside = i
                break
    eos.pressures(rho, phase, phase_rho0, phase_B, phase_gamma, p)

    if nu_t is not None or div_t is not None:
        forces.velocity_gradient(x, y, z, u, v, w, rho, mass, cell, ranges, shifts, count, h, sigma_d,
                                 C_S, nu_t, rn, hb, nxw, nyw, nzw, div_t, pairs)
    for i in range(x.shape[0]):
        mu_eff[i] = phase_mu[phase[i]]
        if nu_t is not None:
            mu_eff[i] += rho[i] * nu_t[i]
    forces.momentum_continuity(x, y, z, u, v, w, rho, p, mass, mu_eff, cell, ranges, shifts, count,
                               h, sigma_d, C_mu, av_alpha, c_av, ax, ay, az, drho, pairs)
    if has_walls:
        boundaries.wall_forces(treatment, u, v, w, rho, p, phase, phase_nu, rn, nxw, nyw, nzw,
                               sx, sy, sz, hb, r0, D_repulsive, ax, ay, az, drho)
    for i in range(x.shape[0]):
        ax[i] += gravity[0]
        ay[i] += gravity[1]
        if z is not None:
            az[i] += gravity[2]
    return inside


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


@jit
def _kick(u, v, w, ax, ay, az, dt):
    for i in range(u.shape[0]):
        u[i] += dt * ax[i]
        v[i] += dt * ay[i]
        if w is not None:
            w[i] += dt * az[i]


@jit
def _save(x, y, z, u, v, w, rho, extra):
    """Copy the state into ``extra``: rows x y u v rho (2D) or x y z u v w rho (3D)."""
    if z is None:
        extra[0, :] = x
        extra[1, :] = y
        extra[2, :] = u
        extra[3, :] = v
        extra[4, :] = rho
    else:
        extra[0, :] = x
        extra[1, :] = y
        extra[2, :] = z
        extra[3, :] = u
        extra[4, :] = v
        extra[5, :] = w
        extra[6, :] = rho


@jit
def _check(x, y, z, u, v, w, rho, phase, phase_rho0, density_band):
    """(status, particle) of the first non-finite value or density outside the band."""
    for i in range(x.shape[0]):
        ok = (np.isfinite(x[i]) and np.isfinite(y[i]) and np.isfinite(u[i]) and np.isfinite(v[i])
              and np.isfinite(rho[i]))
        if z is not None:
            ok = ok and np.isfinite(z[i]) and np.isfinite(w[i])
        if not ok:
            return NON_FINITE, i
        if abs(rho[i] / phase_rho0[phase[i]] - 1.0) > density_band:
            return DENSITY, i
    return RUNNING, -1


@jit
def advance(x, y, z, u, v, w, rho, mass, phase, pid, extra,
            ax, ay, az, drho, p, mu_eff, nu_t, rn, nxw, nyw, nzw, sx, sy, sz, signed, div_t,
            pairs, tmpf, tmpi,
            lo, width, n, periodic, length, max_ranges,
            treatment, segments, planes, boxes, table, hb, r0, D_repulsive,
            h, sigma_d, C_mu, av_alpha, c_av, C_S, gravity,
            phase_rho0, phase_B, phase_gamma, phase_mu, phase_nu,
            integrator, c_max, dt_factor, density_band, dt_ref,
            t, t_stop, max_steps):
    """Take up to ``max_steps`` steps, landing exactly on ``t_stop``.

    Returns (t, steps, status, particle, dt_ref): status is REACHED when
    t_stop was reached, RUNNING when max_steps ran out first, else the
    failure code with the offending particle's current index.
    """
    layer = treatment == boundaries.WALL_LAYER or treatment == boundaries.FREE_SLIP
    steps = 0
    while steps < max_steps:
        bad = evaluate(x, y, z, u, v, w, rho, mass, phase, pid, extra,
                       ax, ay, az, drho, p, mu_eff, nu_t, rn, nxw, nyw, nzw, sx, sy, sz, signed, div_t,
                       pairs, tmpf, tmpi, lo, width, n, periodic, length, max_ranges,
                       treatment, segments, planes, boxes, table, hb, r0, D_repulsive,
                       h, sigma_d, C_mu, av_alpha, c_av, C_S, gravity,
                       phase_rho0, phase_B, phase_gamma, phase_mu, phase_nu)
        if bad >= 0:
            return t, steps, INSIDE_WALL, bad, dt_ref
        dt = time_step(u, v, w, ax, ay, az, rho, mu_eff, h, c_max, dt_factor)
        if dt_ref <= 0.0:
            dt_ref = dt
        if not dt > DT_COLLAPSE * dt_ref:
            return t, steps, DT_COLLAPSED, -1, dt_ref
        last = t + dt >= t_stop * (1.0 - 1e-12)
        if last:
            dt = t_stop - t
        if integrator == EULER:
            _kick(u, v, w, ax, ay, az, dt)
            if layer and div_t is not None:
                boundaries.wall_layer_velocity(u, v, w, rn, nxw, nyw, nzw, div_t, hb)
            for i in range(x.shape[0]):
                x[i] += dt * u[i]
                y[i] += dt * v[i]
                if z is not None:
                    z[i] += dt * w[i]
                rho[i] += dt * drho[i]
        else:
            _save(x, y, z, u, v, w, rho, extra)
            _kick(u, v, w, ax, ay, az, 0.5 * dt)
            if layer and div_t is not None:
                boundaries.wall_layer_velocity(u, v, w, rn, nxw, nyw, nzw, div_t, hb)
            for i in range(x.shape[0]):
                x[i] += 0.5 * dt * extra[2 if z is None else 3, i]
                y[i] += 0.5 * dt * extra[3 if z is None else 4, i]
                if z is not None:
                    z[i] += 0.5 * dt * extra[5, i]
                rho[i] += 0.5 * dt * drho[i]
            bad = evaluate(x, y, z, u, v, w, rho, mass, phase, pid, extra,
                           ax, ay, az, drho, p, mu_eff, nu_t, rn, nxw, nyw, nzw, sx, sy, sz, signed, div_t,
                           pairs, tmpf, tmpi, lo, width, n, periodic, length, max_ranges,
                           treatment, segments, planes, boxes, table, hb, r0, D_repulsive,
                           h, sigma_d, C_mu, av_alpha, c_av, C_S, gravity,
                           phase_rho0, phase_B, phase_gamma, phase_mu, phase_nu)
            if bad >= 0:
                return t, steps, INSIDE_WALL, bad, dt_ref
            if z is None:
                x0, y0, u0, v0, rho0 = extra[0], extra[1], extra[2], extra[3], extra[4]
            else:
                x0, y0, u0, v0, rho0 = extra[0], extra[1], extra[3], extra[4], extra[6]
            for i in range(x.shape[0]):
                u[i] = u0[i] + dt * ax[i]
                v[i] = v0[i] + dt * ay[i]
                if z is not None:
                    w[i] = extra[5, i] + dt * az[i]
            if layer and div_t is not None:
                boundaries.wall_layer_velocity(u, v, w, rn, nxw, nyw, nzw, div_t, hb)
            for i in range(x.shape[0]):
                x[i] = x0[i] + 0.5 * dt * (u0[i] + u[i])
                y[i] = y0[i] + 0.5 * dt * (v0[i] + v[i])
                if z is not None:
                    z[i] = extra[2, i] + 0.5 * dt * (extra[5, i] + w[i])
                rho[i] = rho0[i] + dt * drho[i]
        steps += 1
        t = t_stop if last else t + dt
        status, bad = _check(x, y, z, u, v, w, rho, phase, phase_rho0, density_band)
        if status != RUNNING:
            return t, steps, status, bad, dt_ref
        if last:
            return t, steps, REACHED, -1, dt_ref
    return t, steps, RUNNING, -1, dt_ref
