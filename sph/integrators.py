"""Time integration: the two halves of the right-hand side, and the two schemes.

The right-hand side of (8)-(10) is evaluated in two halves, each one
neighbour pass:

``rates_density`` (pass A, at positions x and velocities v)
    periodic wrap, link-cell sort, wall geometry, continuity (9) with the
    wall's share, and the velocity gradient (16) where LES (15) or the wall
    layer needs it;
``rates_velocity`` (pass B, at x, v and the *updated* density)
    pressures (11), effective viscosities (14), momentum (7)-(8), the wall
    terms (17) and gravity.

The density is advanced before the pressure that accelerates the velocity.
Updating both from the same old state (forward Euler on the acoustic pair
rho-v) amplifies every sound wave by sqrt(1 + (omega dt)^2) per step and
blows up an inviscid tank at rest within a few hundred steps; the staggered
order is the symplectic Euler of the acoustic system and is neutrally
stable for omega dt < 2.

Schemes (``numerics.integrator``):

``euler``  (the paper's first-order explicit Euler, in its symplectic form)
    rho^{n+1} = rho^n + dt D(x^n, v^n)
    v^{n+1}   = v^n + dt a(x^n, v^n, rho^{n+1})
    x^{n+1}   = x^n + dt v^{n+1}
``symplectic``  (second order: velocity Verlet, kick-drift-kick, two passes per step)
    v' = v^n + dt/2 a^n;  x^{n+1/2} = x^n + dt/2 v';  rho^{n+1} = rho^n + dt D(x^{n+1/2}, v')
    x^{n+1} = x^{n+1/2} + dt/2 v';  v^{n+1} = v' + dt/2 a(x^{n+1}, v', rho^{n+1})
    The link cells of pass A serve pass B half a drift later, so they are
    built with a skin of 0.25 h dt_factor (the farthest a pair can close in
    half a step under the CFL limit); no pair is lost.

Time step, times ``dt_factor``, from the state at the start of the step
(the accelerations of the step before for the force limit):

    dt = min( C_CFL h / (c0_max + |v|_max),   C_CFL = 0.25   Monaghan (1992); Morris et al. (1997)
              C_VISC h^2 / nu_max,           C_VISC = 0.125 Morris, Fox & Zhu (1997)
              C_FORCE sqrt(h / |a|_max) )    C_FORCE = 0.25 Monaghan (1992)

All of it runs in Numba: ``advance`` takes up to ``max_steps`` steps or
stops exactly on ``t_stop``, so Python only sees chunks of steps.
"""
import math

import numpy as np

from . import boundaries, density_diffusion, eos, forces, neighbours, walls
from .jit import jit

EULER, SYMPLECTIC = 0, 1
INTEGRATORS = {"euler": EULER, "symplectic": SYMPLECTIC}
SKIN = {"euler": 0.0, "symplectic": 0.25}  # link-cell skin in units of h * dt_factor

C_CFL = 0.25
C_VISC = 0.125
C_FORCE = 0.25
DT_COLLAPSE = 1e-3  # a step below this fraction of the first step counts as collapsed

# status codes returned by ``advance``
RUNNING, REACHED, NON_FINITE, DENSITY, INSIDE_WALL, DT_COLLAPSED = 0, 1, 2, 3, 4, 5


@jit
def _sort(x, y, z, u, v, w, rho, mass, phase, pid, ax, ay, az, tmpf, tmpi, lo, width, n):
    order, start = neighbours.bin_and_sort(x, y, z, lo, width, n)
    for a in (x, y, u, v, rho, mass, ax, ay):
        neighbours.permute(a, order, tmpf)
    if z is not None:
        neighbours.permute(z, order, tmpf)
        neighbours.permute(w, order, tmpf)
        neighbours.permute(az, order, tmpf)
    neighbours.permute(phase, order, tmpi)
    neighbours.permute(pid, order, tmpi)
    return start


@jit
def _geometry(x, y, z, segments, planes, boxes, h, table, rn, nxw, nyw, nzw, sx, sy, sz, signed):
    """Wall geometry; returns the index of a particle inside a wall, or -1."""
    if segments.shape[0] + planes.shape[0] + boxes.shape[0] == 0:
        return -1
    walls.geometry(x, y, z, segments, planes, boxes, h, table, rn, nxw, nyw, nzw, sx, sy, sz, signed)
    for i in range(x.shape[0]):
        if signed[i] < 0.0:
            return i
    return -1


@jit
def rates_density(x, y, z, u, v, w, rho, mass, phase, pid, ax, ay, az, drho, nu_t, rn, nxw, nyw, nzw,
                  sx, sy, sz, signed, div_t, pairs, tmpf, tmpi, lo, width, n, periodic, length, k_cells,
                  treatment, segments, planes, boxes, table, hb, h, sigma_d, C_S, volume_form,
                  diffusion, phase_c0, phase_rho0_over_c02, gravity):
    """Pass A.  Returns (cell, first, rlo, rhi, shift, inside)."""
    dim = 2 if z is None else 3
    if periodic[0]:
        boundaries.wrap_periodic(x, lo[0], length[0])
    if periodic[1]:
        boundaries.wrap_periodic(y, lo[1], length[1])
    if z is not None and periodic[2]:
        boundaries.wrap_periodic(z, lo[2], length[2])
    start = _sort(x, y, z, u, v, w, rho, mass, phase, pid, ax, ay, az, tmpf, tmpi, lo, width, n)
    cell = neighbours.sorted_cells(start)
    first, rlo, rhi, shift = neighbours.cell_ranges(start, n, periodic, length, dim, k_cells)
    inside = _geometry(x, y, z, segments, planes, boxes, h, table, rn, nxw, nyw, nzw, sx, sy, sz, signed)
    forces.continuity_gradient(x, y, z, u, v, w, rho, mass, cell, first, rlo, rhi, shift, h, sigma_d,
                               C_S, nu_t, rn, hb, nxw, nyw, nzw, div_t, volume_form, drho, pairs,
                               phase, diffusion, phase_c0, phase_rho0_over_c02, gravity)
    if segments.shape[0] + planes.shape[0] + boxes.shape[0] > 0:
        boundaries.wall_continuity(treatment, u, v, w, rho, sx, sy, sz, drho)
    return cell, first, rlo, rhi, shift, inside


@jit
def rates_velocity(x, y, z, u, v, w, rho, p, mass, phase, mu_eff, nu_t, ax, ay, az, rn, nxw, nyw, nzw,
                   sx, sy, sz, pairs, cell, first, rlo, rhi, shift,
                   treatment, hb, r0, D_repulsive, h, sigma_d, C_mu, av_alpha, c_av, gravity,
                   phase_rho0, phase_B, phase_gamma, phase_mu, phase_nu, has_walls, apx, apy, apz, psi_n, psi_t,
                   interface_form):
    """Pass B: accelerations from (7), (8), (11), (14), (17) and gravity.

    ``interface_form``: None, or True for the Colagrossi-Landrini pressure term (see ``forces.momentum``).
    """
    eos.pressures(rho, phase, phase_rho0, phase_B, phase_gamma, p)
    for i in range(x.shape[0]):
        mu_eff[i] = phase_mu[phase[i]]
        if nu_t is not None:
            mu_eff[i] += rho[i] * nu_t[i]
    forces.momentum(x, y, z, u, v, w, rho, p, mass, mu_eff, cell, first, rlo, rhi, shift,
                    h, sigma_d, C_mu, av_alpha, c_av, ax, ay, az, apx, apy, apz, pairs, interface_form)
    if has_walls:
        boundaries.wall_forces(treatment, u, v, w, rho, p, phase, phase_nu, rn, nxw, nyw, nzw,
                               sx, sy, sz, hb, r0, D_repulsive, ax, ay, az, apx, apy, apz, h, psi_n, psi_t)
    for i in range(x.shape[0]):
        ax[i] += gravity[0]
        ay[i] += gravity[1]
        if z is not None:
            az[i] += gravity[2]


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
def _step_by(a, b, c, da, db, dc, dt):
    """(a, b[, c]) += dt (da, db[, dc]): a kick (velocities by accelerations) or a
    drift (positions by velocities); c is None in 2D."""
    for i in range(a.shape[0]):
        a[i] += dt * da[i]
        b[i] += dt * db[i]
        if c is not None:
            c[i] += dt * dc[i]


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
def advance(x, y, z, u, v, w, rho, mass, phase, pid,
            ax, ay, az, drho, p, mu_eff, nu_t, rn, nxw, nyw, nzw, sx, sy, sz, signed, div_t,
            pairs, tmpf, tmpi,
            lo, width, n, periodic, length, k_cells,
            treatment, segments, planes, boxes, table, hb, r0, D_repulsive,
            h, sigma_d, C_mu, av_alpha, c_av, C_S, gravity,
            phase_rho0, phase_B, phase_gamma, phase_mu, phase_nu,
            diffusion, phase_c0, phase_rho0_over_c02, density_floor,
            integrator, c_max, dt_factor, density_band, dt_ref,
            t, t_stop, max_steps, initialise, volume_form, apx, apy, apz, psi_n, psi_t, interface_form):
    """Take up to ``max_steps`` steps, landing exactly on ``t_stop``.

    ``initialise``: compute the accelerations of the initial state first
    (the symplectic scheme's first kick needs them); a fresh run only.
    Returns (t, steps, status, particle, dt_ref): status is REACHED when
    t_stop was reached, RUNNING when max_steps ran out first, else the
    failure code with the offending particle's current index.
    """
    has_walls = segments.shape[0] + planes.shape[0] + boxes.shape[0] > 0
    # the wall geometry is a pure function of the positions: recompute it so
    # that a resumed run starts from exactly the state an uninterrupted one had
    bad = _geometry(x, y, z, segments, planes, boxes, h, table, rn, nxw, nyw, nzw, sx, sy, sz, signed)
    if bad >= 0:
        return t, 0, INSIDE_WALL, bad, dt_ref
    if initialise:
        cell, first, rlo, rhi, shift, bad = rates_density(
            x, y, z, u, v, w, rho, mass, phase, pid, ax, ay, az, drho, nu_t, rn, nxw, nyw, nzw,
            sx, sy, sz, signed, div_t, pairs, tmpf, tmpi, lo, width, n, periodic, length, k_cells,
            treatment, segments, planes, boxes, table, hb, h, sigma_d, C_S, volume_form,
                diffusion, phase_c0, phase_rho0_over_c02, gravity)
        rates_velocity(x, y, z, u, v, w, rho, p, mass, phase, mu_eff, nu_t, ax, ay, az, rn, nxw, nyw, nzw,
                       sx, sy, sz, pairs, cell, first, rlo, rhi, shift,
                       treatment, hb, r0, D_repulsive, h, sigma_d, C_mu, av_alpha, c_av, gravity,
                       phase_rho0, phase_B, phase_gamma, phase_mu, phase_nu, has_walls, apx, apy, apz, psi_n, psi_t,
                       interface_form)
    steps = 0
    while steps < max_steps:
        if integrator == EULER:
            cell, first, rlo, rhi, shift, bad = rates_density(
                x, y, z, u, v, w, rho, mass, phase, pid, ax, ay, az, drho, nu_t, rn, nxw, nyw, nzw,
                sx, sy, sz, signed, div_t, pairs, tmpf, tmpi, lo, width, n, periodic, length, k_cells,
                treatment, segments, planes, boxes, table, hb, h, sigma_d, C_S, volume_form,
                diffusion, phase_c0, phase_rho0_over_c02, gravity)
            if bad >= 0:
                return t, steps, INSIDE_WALL, bad, dt_ref
            for i in range(x.shape[0]):  # nu_t may have changed: the viscous limit sees it
                mu_eff[i] = phase_mu[phase[i]]
                if nu_t is not None:
                    mu_eff[i] += rho[i] * nu_t[i]
        dt = time_step(u, v, w, ax, ay, az, rho, mu_eff, h, c_max, dt_factor)
        if dt_ref <= 0.0:
            dt_ref = dt
        if not dt > DT_COLLAPSE * dt_ref:
            return t, steps, DT_COLLAPSED, -1, dt_ref
        last = t + dt >= t_stop * (1.0 - 1e-12)
        if last:
            dt = t_stop - t
        if integrator == EULER:
            for i in range(x.shape[0]):
                rho[i] += dt * drho[i]
            if density_floor is not None:
                density_diffusion.apply_floor(rho, phase, phase_rho0)
            rates_velocity(x, y, z, u, v, w, rho, p, mass, phase, mu_eff, nu_t, ax, ay, az, rn, nxw, nyw, nzw,
                           sx, sy, sz, pairs, cell, first, rlo, rhi, shift,
                           treatment, hb, r0, D_repulsive, h, sigma_d, C_mu, av_alpha, c_av, gravity,
                           phase_rho0, phase_B, phase_gamma, phase_mu, phase_nu, has_walls, apx, apy, apz, psi_n, psi_t,
                           interface_form)
            _step_by(u, v, w, ax, ay, az, dt)
            if div_t is not None:  # the wall layer is on (None otherwise)
                boundaries.wall_layer_velocity(u, v, w, rn, nxw, nyw, nzw, div_t, hb)
            _step_by(x, y, z, u, v, w, dt)
        else:
            if div_t is not None:  # the wall layer is on (None otherwise)
                boundaries.remove_normal_acceleration(ax, ay, az, rn, nxw, nyw, nzw, hb)
            _step_by(u, v, w, ax, ay, az, 0.5 * dt)
            _step_by(x, y, z, u, v, w, 0.5 * dt)
            cell, first, rlo, rhi, shift, bad = rates_density(
                x, y, z, u, v, w, rho, mass, phase, pid, ax, ay, az, drho, nu_t, rn, nxw, nyw, nzw,
                sx, sy, sz, signed, div_t, pairs, tmpf, tmpi, lo, width, n, periodic, length, k_cells,
                treatment, segments, planes, boxes, table, hb, h, sigma_d, C_S, volume_form,
                diffusion, phase_c0, phase_rho0_over_c02, gravity)
            if bad >= 0:
                return t, steps, INSIDE_WALL, bad, dt_ref
            for i in range(x.shape[0]):
                rho[i] += dt * drho[i]
            if density_floor is not None:
                density_diffusion.apply_floor(rho, phase, phase_rho0)
            _step_by(x, y, z, u, v, w, 0.5 * dt)
            bad = _geometry(x, y, z, segments, planes, boxes, h, table, rn, nxw, nyw, nzw, sx, sy, sz, signed)
            if bad >= 0:
                return t, steps, INSIDE_WALL, bad, dt_ref
            rates_velocity(x, y, z, u, v, w, rho, p, mass, phase, mu_eff, nu_t, ax, ay, az, rn, nxw, nyw, nzw,
                           sx, sy, sz, pairs, cell, first, rlo, rhi, shift,
                           treatment, hb, r0, D_repulsive, h, sigma_d, C_mu, av_alpha, c_av, gravity,
                           phase_rho0, phase_B, phase_gamma, phase_mu, phase_nu, has_walls, apx, apy, apz, psi_n, psi_t,
                           interface_form)
            _step_by(u, v, w, ax, ay, az, 0.5 * dt)
            if div_t is not None:  # the wall layer is on (None otherwise)
                boundaries.wall_layer_velocity(u, v, w, rn, nxw, nyw, nzw, div_t, hb)
        steps += 1
        t = t_stop if last else t + dt
        status, bad = _check(x, y, z, u, v, w, rho, phase, phase_rho0, density_band)
        if status != RUNNING:
            return t, steps, status, bad, dt_ref
        if last:
            return t, steps, REACHED, -1, dt_ref
    return t, steps, RUNNING, -1, dt_ref
