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

Each pass visits each pair once (``half_pairs``; ``numerics.pairs: gather``
the gathers of ``forces``).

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

Particle shifting (``physics.shifting``, ``shifting``), when on, moves the
positions once more at the end of either scheme's step, x += dr, from the
concentration gradient of the step's continuity pass: after pass B, so its
link cells never see the shift, and before the open boundaries' transfer.

The time step (``timestep.time_step``: CFL, viscous and force limits) is
taken from the state at the start of the step.

All of it runs in Numba: ``advance`` takes up to ``max_steps`` steps or
stops exactly on ``t_stop``, so Python only sees chunks of steps.

The Numba layer takes grouped arguments: the particle arrays (one named
tuple built from the registry of ``particles``), the constants, the walls,
the link cells and the open boundaries.  Numba does not prune ``is None``
branches on the members of a tuple, only on a function's own arguments.
So a leaf kernel (a pair pass, a wall term) takes the particle arrays ``P``
whole, ``P.z`` once more as its own argument (None in 2D: the 3D branches
compile away), and each optional term as a group of its own: constants only
in ``C`` (``C.diffusion``), with particle arrays in ``T`` (``Terms``, built in
Python by ``terms`` from the term modules' builders, ``turbulence.les_group``
...), None when the term is off, so its branches are pruned.  A group's
members are never None except z-components, which a kernel reads under its
own ``z``.  (Numba's parallel loops are fragile with tuples: see
``forces``.)
"""
from collections import namedtuple

import numba
import numpy as np

from . import (boundaries, density_diffusion, eos, forces, half_pairs, neighbours, open_boundaries, shifting,
               turbulence, viscosity, walls)
from .jit import jit
from .timestep import time_step

EULER, SYMPLECTIC = 0, 1
INTEGRATORS = {"euler": EULER, "symplectic": SYMPLECTIC}
SKIN = {"euler": 0.0, "symplectic": 0.25}  # link-cell skin in units of h * dt_factor

DT_COLLAPSE = 1e-3  # a step below this fraction of the first step counts as collapsed

# status codes returned by ``advance``
RUNNING, REACHED, NON_FINITE, DENSITY, INSIDE_WALL, DT_COLLAPSED = 0, 1, 2, 3, 4, 5

# The constants of a run, one group for the Numba layer.  Optional terms are
# None when off (av_alpha, diffusion, density_floor, volume_form,
# interface_form, ...): the leaf kernels receive them as their own arguments,
# where Numba prunes the ``is None`` branches at compile time.  ``diffusion``
# is delta-SPH's own group (``density_diffusion.Diffusion``); ``wall_gradient``
# and ``raw_div_t`` are switches of the wall layer's group (``boundaries.WallLayer``).  ``kernel``:
# ``kernel.pass_code`` (None for the cubic spline, pruned); ``dt_length``: the time step's h (``timestep``).
Constants = namedtuple("Constants", [
    "h", "r0", "hb", "sigma_d", "kernel", "dt_length", "C_mu", "C_S", "av_alpha", "c_max", "gravity",
    "phase_rho0", "phase_B", "phase_gamma", "phase_mu", "phase_nu", "phase_c0", "phase_rho0_over_c02",
    "diffusion", "density_floor", "volume_form", "interface_form",
    "treatment", "D_repulsive", "integrator", "dt_factor", "density_band", "visc_fallback",
    "p_background",
    # wall-layer options (sph/boundaries.py): None when off
    "wall_gradient", "layer_h", "layer_norm", "implicit_friction", "wall_support",
    "wall_tangential", "raw_div_t",
    # particle shifting (sph/shifting.py): coefficient A h None when off
    "shift_coefficient", "shift_largest", "shift_threshold", "shift_moving", "shift_layer", "law_floor",
    # the openings' table where an outflow has density: zero_gradient (sph/open_boundaries.py), else None
    "outflow_table",
    # the neighbour passes: None each pair once (sph/half_pairs.py, the default), True the gather of
    # sph/forces.py.  None for the default: Numba prunes an ``is not None`` branch on an argument that
    # is None, not the other branch where it is not (both passes then compile, twice the time)
    "gather_pairs",
])


# The optional terms of the continuity pass that carry particle arrays, each its own group
# (None when the term is off), built from the particle arrays by ``terms`` for each call
# into the Numba layer.  (Built here in Python, not inside Numba: groups of arrays built
# in nopython code and written by a parallel loop lost their writes in one specialisation.)
# ``chunks``: Numba's thread count at the call, the chunks of the passes with each pair once
# (``half_pairs.chunks``; a cached kernel cannot ask Numba for it).
Terms = namedtuple("Terms", "les wall layer visc gradc mirror chunks")


def terms(P, C) -> Terms:
    """The ``Terms`` of the particle arrays ``P`` (``particles.Arrays``) and constants ``C``:
    the one registration of a continuity-pass term."""
    return Terms(turbulence.les_group(P.nu_t, C.C_S), boundaries.wall_layer_group(P.div_t, P, C),
                 boundaries.layer_group(P.layer_depth, P, C),
                 viscosity.local_group(P.visc_c, C.visc_fallback, C.C_mu),
                 shifting.concentration_group(P.gcx, P), shifting.mirror_group(P.gmx, P, C),
                 numba.get_num_threads())


# The neighbour list the continuity pass records for the momentum pass (see
# forces.continuity_gradient): the encoded entries, each particle's count of
# candidates (``listed``), the entries per particle, reach2 = (2h + skin)^2.
# The group is None when the list is off.
NeighbourList = namedtuple("NeighbourList", "index count stride reach2")


@jit
def _sort(P, G):
    """Link-cell sort: every persistent field (the registry's) permuted by cell."""
    order, start = neighbours.bin_and_sort(P.x, P.y, P.z, G.lo, G.width, G.n)
    for a in P.persistent_float:
        neighbours.permute(a, order, P.tmpf)
    for a in P.persistent_int:
        neighbours.permute(a, order, P.tmpi)
    return start


@jit
def _geometry(P, z, W, h, signed):
    """Wall geometry; returns the index of a particle inside a wall, or -1.  Called as
    ``_geometry(P, P.z, W, C.h, P.signed)``: ``signed`` None, a scene without walls, prunes it all
    (each jitted layer between ``advance`` and a kernel compiles that kernel's code again, so the
    callers pass the members instead of a wrapper doing it).  ``W.put_backs[0]`` counts the
    particles put back."""
    if signed is None:
        return -1
    x = P.x
    y = P.y
    out = walls.Geometry(P.rn, P.nxw, P.nyw, P.nzw, P.sx, P.sy, P.sz, signed)
    walls.geometry(x, y, z, W, h, out)
    moved = False
    for i in range(x.shape[0]):
        if signed[i] < 0.0:
            # round-off at a concave corner, not a crossing: back on the fluid side (walls.WALL_SLACK)
            if z is not None or signed[i] < -walls.WALL_SLACK * h or not walls.put_back(
                    x, y, i, W.segments, W.boxes, walls.WALL_SLACK * h):
                return i
            moved = True
            W.put_backs[0] += 1
    if moved:
        walls.geometry(x, y, z, W, h, out)
        for i in range(x.shape[0]):
            if signed[i] < 0.0:
                return i
    return -1


@jit
def rates_density(P, C, T, W, G, NL):
    """Pass A.  Returns (the link cells ``forces.Links``, the index of a particle inside a wall or -1)."""
    return _rates_density(P, C, T, W, G, NL, C.gather_pairs)


@jit
def rates_velocity(P, C, W, NL, L, dt):
    """Pass B: accelerations from (7), (8), (11), (14), (17) and gravity; ``dt`` the step they
    will be applied over (0 for the initial rates: the implicit wall friction is then explicit)."""
    _rates_velocity(P, C, W, NL, L, dt, C.gather_pairs)


# The passes as ``advance`` calls them: the choice of neighbour passes, ``gather``
# (``C.gather_pairs``), is their own argument, so that Numba compiles only the default where it is
# None; and no jitted layer in between (each layer compiles the code below it again).

@jit
def _rates_density(P, C, T, W, G, NL, gather):
    boundaries.wrap_periodic(P.x, P.y, P.z, G.lo, G.length, G.periodic)
    start = _sort(P, G)
    first, rlo, rhi, shift = neighbours.cell_ranges(start, G.n, G.periodic, G.length, G.dim, G.k)
    L = forces.Links(neighbours.sorted_cells(start), first, rlo, rhi, shift, T.chunks)
    inside = _geometry(P, P.z, W, C.h, P.signed)
    if gather is not None:                   # each pair from both sides (sph/forces.py)
        forces.continuity_gradient(P, P.z, L, C, NL, C.volume_form, C.diffusion, T.les, T.wall, T.layer, T.visc,
                                   T.gradc, T.mirror)
    else:                                    # each pair once (sph/half_pairs.py)
        half_pairs.continuity(P, P.z, L, C, NL, C.volume_form, C.diffusion, T.les, T.wall, T.layer, T.visc,
                              T.gradc, T.mirror)
    boundaries.wall_continuity(C.treatment, P.u, P.v, P.w, P.rho, P.sx, P.sy, P.sz, P.drho)
    open_boundaries.outflow_density(C.outflow_table, P, P.z, L, C)
    return L, inside


@jit
def _rates_velocity(P, C, W, NL, L, dt, gather):
    eos.pressures(P.rho, P.phase, C.phase_rho0, C.phase_B, C.phase_gamma, C.p_background, P.p)
    effective_viscosity(P.mu_eff, P.rho, P.phase, C.phase_mu, P.nu_t, P.visc_c)
    _correction_matrices(P, L, C, P.bxx)
    if gather is not None:
        forces.momentum(P, P.z, L, C, NL, C.av_alpha, C.interface_form, P.apx, P.bxx)
    else:
        half_pairs.momentum(P, P.z, L, C, NL, C.av_alpha, C.interface_form, P.apx, P.bxx)
    boundaries.wall_forces(P, P.z, C, W, P.rn)
    add_gravity(P.ax, P.ay, P.az, C.gravity)
    boundaries.implicit_wall_friction(P, P.z, C, W, P.rn, C.implicit_friction, dt)


@jit
def _correction_matrices(P, L, C, kgc):
    """The pressure term's correction matrices (``physics.pressure_gradient: rkgc``), from the
    positions the momentum pass sees; nothing where the scene has no such form (``kgc`` None)."""
    if kgc is not None:
        forces.correction_matrices(P, P.z, L, C, kgc, P.rn)


@jit
def effective_viscosity(mu_eff, rho, phase, phase_mu, nu_t, visc_c):
    """mu_eff = mu + rho nu_t (14); nu_t None without LES.

    ``visc_c``: None, or the local correction of the viscous sums (see
    ``viscosity``): mu_eff / c_a, so that the harmonic mean of (7) gives a pair
    2 mu / (c_a + c_b), symmetric in a and b (momentum stays conserved).
    """
    for i in range(rho.shape[0]):
        mu_eff[i] = phase_mu[phase[i]]
        if nu_t is not None:
            mu_eff[i] += rho[i] * nu_t[i]
        if visc_c is not None:
            mu_eff[i] /= visc_c[i]


@jit
def add_gravity(ax, ay, az, gravity):
    for i in range(ax.shape[0]):
        ax[i] += gravity[0]
        ay[i] += gravity[1]
        if az is not None:
            az[i] += gravity[2]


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
def _kick(P, dt):
    _step_by(P.u, P.v, P.w, P.ax, P.ay, P.az, dt)


@jit
def _drift(P, dt):
    _step_by(P.x, P.y, P.z, P.u, P.v, P.w, dt)


@jit
def _advance_density(P, C, dt):
    """rho += dt drho, then the density floor where the scene has it."""
    for i in range(P.rho.shape[0]):
        P.rho[i] += dt * P.drho[i]
    density_diffusion.apply_floor(P.rho, P.phase, C.phase_rho0, C.density_floor)


@jit
def _shift(P, C, W, dt):
    """Particle shifting (``shifting``) from the gradient of this step's continuity pass."""
    shifting.shift(C.shift_coefficient, P, P.z, C, W, dt)


@jit
def _hold(P):
    """Buffer particles of the open boundaries keep their prescribed velocity and density."""
    open_boundaries.hold(P.kind, P.u, P.v, P.w, P.rho, P.u_b, P.v_b, P.w_b, P.rho_b)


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
def advance(P, C, T, W, G, NL, O, ledger, t, t_stop, max_steps, initialise, dt_ref):
    """Take up to ``max_steps`` steps, landing exactly on ``t_stop``.

    ``P`` the particle arrays (``particles.Arrays``), ``C`` the constants, ``T`` the
    optional terms' groups (``terms``),
    ``W`` the walls (``walls.Walls``), ``G`` the link cells
    (``neighbours.Cells``), ``NL`` the neighbour list, ``O`` the open boundaries
    (``open_boundaries.Openings``) with ``ledger`` their mass counters.
    ``initialise``: compute the accelerations of the initial state first
    (the symplectic scheme's first kick needs them); a fresh run only.
    Returns (t, steps, status, particle, dt_ref): status is REACHED when
    t_stop was reached, RUNNING when max_steps ran out first, else the
    failure code with the offending particle's current index.
    """
    # the wall geometry is a pure function of the positions (and of t, for
    # moving walls): recompute it so that a resumed run starts from exactly
    # the state an uninterrupted one had
    walls.move_boxes(W.boxes, W.boxes0, W.box_motion, t)
    bad = _geometry(P, P.z, W, C.h, P.signed)
    if bad >= 0:
        return t, 0, INSIDE_WALL, bad, dt_ref
    if initialise:
        L, bad = _rates_density(P, C, T, W, G, NL, C.gather_pairs)
        _rates_velocity(P, C, W, NL, L, 0.0, C.gather_pairs)
    steps = 0
    while steps < max_steps:
        walls.move_boxes(W.boxes, W.boxes0, W.box_motion, t)
        if C.integrator == EULER:
            L, bad = _rates_density(P, C, T, W, G, NL, C.gather_pairs)
            if bad >= 0:
                return t, steps, INSIDE_WALL, bad, dt_ref
            # nu_t may have changed: the viscous limit sees it
            effective_viscosity(P.mu_eff, P.rho, P.phase, C.phase_mu, P.nu_t, P.visc_c)
        dt = time_step(P.u, P.v, P.w, P.ax, P.ay, P.az, P.rho, P.mu_eff, C.dt_length, C.c_max,
                       C.dt_factor)
        if dt_ref <= 0.0:
            dt_ref = dt
        if not dt > DT_COLLAPSE * dt_ref:
            return t, steps, DT_COLLAPSED, -1, dt_ref
        last = t + dt >= t_stop * (1.0 - 1e-12)
        if last:
            dt = t_stop - t
        if C.integrator == EULER:
            _advance_density(P, C, dt)
            _hold(P)
            _rates_velocity(P, C, W, NL, L, dt, C.gather_pairs)
            _kick(P, dt)
            boundaries.wall_layer_velocity(P.u, P.v, P.w, P.rn, P.nxw, P.nyw, P.nzw, P.div_t, C.hb)
            _hold(P)
            _drift(P, dt)
            _shift(P, C, W, dt)
        else:
            boundaries.remove_normal_acceleration(P.ax, P.ay, P.az, P.rn, P.nxw, P.nyw, P.nzw, P.div_t, C.hb)
            _kick(P, 0.5 * dt)
            _hold(P)
            _drift(P, 0.5 * dt)
            walls.move_boxes(W.boxes, W.boxes0, W.box_motion, t + 0.5 * dt)
            L, bad = _rates_density(P, C, T, W, G, NL, C.gather_pairs)
            if bad >= 0:
                return t, steps, INSIDE_WALL, bad, dt_ref
            _advance_density(P, C, dt)
            _hold(P)
            _drift(P, 0.5 * dt)
            walls.move_boxes(W.boxes, W.boxes0, W.box_motion, t + dt)
            bad = _geometry(P, P.z, W, C.h, P.signed)
            if bad >= 0:
                return t, steps, INSIDE_WALL, bad, dt_ref
            _rates_velocity(P, C, W, NL, L, dt, C.gather_pairs)
            _kick(P, 0.5 * dt)
            boundaries.wall_layer_velocity(P.u, P.v, P.w, P.rn, P.nxw, P.nyw, P.nzw, P.div_t, C.hb)
            _hold(P)
            _shift(P, C, W, dt)
        open_boundaries.transfer(P.kind, P, P.z, O.table, ledger)
        steps += 1
        t = t_stop if last else t + dt
        status, bad = _check(P.x, P.y, P.z, P.u, P.v, P.w, P.rho, P.phase, C.phase_rho0, C.density_band)
        if status != RUNNING:
            return t, steps, status, bad, dt_ref
        if last:
            return t, steps, REACHED, -1, dt_ref
    return t, steps, RUNNING, -1, dt_ref
