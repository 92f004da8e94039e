"""Per-particle boundary treatments: walls (section 2.3) and periodic sides.

Wall treatments, chosen per scene by name (``walls.treatment``):

``wall_layer`` (the paper's)
    A layer of thickness h_b = h lines every wall.  Inside it the normal
    velocity is not taken from (8) but from incompressible continuity with
    zero normal velocity on the wall, discretised as

        v_n(r_n) = - r_n (div v - n.(grad v).n)            (div of v_t, from (16))

    and the tangential velocity obeys (8) with the wall-law shear as a body
    force (17):  F_a/rho = -C_D v_t |v_a| / r0,  C_D = (u*/|v_a|)^2, i.e.
    -u*^2 v_t/|v_t| / r0 with u* from the three-layer law at r_n (in the
    sublayer this is the laminar shear nu v_t / (r_n r0)).  |v_t| replaces
    |v_a| because the normal part is fixed kinematically.
    Plus the pressure support of ``walls`` (truncated kernel sums restored).
``free_slip``
    The same normal-velocity condition and pressure support, no wall shear
    (the paper's foil: slip walls, paired with large artificial viscosity).
``repulsive``
    Monaghan's (1994) Lennard-Jones wall force per unit mass,
    f = D [(r_c/r_n)^12 - (r_c/r_n)^4] / r_n along n for r_n < r_c, with D of the
    order of the squared largest speed (Monaghan: D = 5 g H).  r_c = r0/2, the
    distance of the first particle row from a wall on the cell-centred lattice,
    so that the fluid starts where the force vanishes (with r_c = r0 a corner
    particle at r0/2 starts with 2^12 D / r0 and is shot through the wall).  No layer, no
    support: water is kept out by the force alone.
"""
import math
from collections import namedtuple

import numpy as np

from . import kernel, wall_law, walls
from .jit import jit, jit_parallel, prange
from .particles import component

NONE, WALL_LAYER, FREE_SLIP, REPULSIVE = 0, 1, 2, 3
TREATMENTS = {"none": NONE, "wall_layer": WALL_LAYER, "free_slip": FREE_SLIP, "repulsive": REPULSIVE}

REPULSIVE_P1 = 12  # Monaghan (1994) exponents
REPULSIVE_P2 = 4

# Options of the wall-layer model (issue 12 item 3), each off by default so
# that the scenes that predate them run as before:
# ``walls.wall_stress``: ``row`` (17) as printed, u*^2/r0 per unit mass on
#     every particle with r_n < h_b; ``layer``: u*^2/L_a with L_a the layer's
#     local fluid volume per unit wall area (``layer_kernel``,
#     ``forces.continuity_gradient``).  On the initial lattice the layer
#     (h_b = 1.3 r0) holds one row, L_a = r0 and both agree; once the particles
#     disorder it holds ~1.3 rows' volume and ``row`` applies ~1.3 tau_w per
#     unit wall area, ``layer`` tau_w.
# ``walls.friction``: ``explicit`` as printed, or ``implicit`` (``implicit_wall_friction``).
# ``walls.gradient_correction``: (16) renormalised within 2h of a wall (``forces.continuity_gradient``).
# ``walls.wall_law_height``: ``particle`` (as printed) solves the wall law at each
#     wall-layer particle's own r_n; ``first_row`` at max(r_n, r0/2), the first
#     row's height on the lattice (``law_floor``, see ``_wall_shear``).
WALL_STRESS = ("row", "layer")
FRICTION = ("explicit", "implicit")
WALL_LAW_HEIGHT = ("particle", "first_row")


def law_floor(wall_law_height: str, r0: float) -> float:
    """The height below which the wall law is not solved (``walls.wall_law_height``, ``_wall_shear``)."""
    return 0.5 * r0 if wall_law_height == "first_row" else 0.0


def layer_kernel(dim: int, h: float, hb: float, r0: float, kind: int) -> tuple[float, float]:
    """(layer_h, layer_norm) of the wall-layer depth sum L_a (``forces.continuity_gradient``).

    layer_h: the smoothing length of the kernel along the wall, sqrt(4 h^2 - h_b^2)/2, so
    that its support 2 layer_h reaches no pair that the 2h neighbour loop misses (two
    particles of the layer are less than h_b apart across it).  layer_norm: r0^(d-1)
    times the sum of w(|k| r0 / layer_h) over the (d-1)-dimensional square lattice of
    spacing r0, which makes L_a = r0 for one row of the initial lattice; w the shape of
    kernel ``kind``.
    """
    layer_h = 0.5 * math.sqrt(4.0 * h * h - hb * hb)
    reach = int(math.ceil(kernel.SUPPORT * layer_h / r0)) + 1
    k = np.arange(-reach, reach + 1)
    if dim == 2:
        dist = np.abs(k) * r0
    else:
        a, b = np.meshgrid(k, k, indexing="ij")
        dist = np.hypot(a, b).ravel() * r0
    total = float(np.sum(kernel.shape_on(dist / layer_h, kind)))
    return layer_h, r0 ** (dim - 1) * total


# The wall layer's group for the continuity pass (``forces.continuity_gradient``; None
# without a wall layer): the wall geometry, the layer's thickness, the tangential
# divergence (written), and two switches (1 on, 0 off: integers, since Numba's prange
# cannot pass booleans inside a tuple) of the velocity gradient next to walls:
# ``renormalise`` (``walls.gradient_correction``, ``forces.renormalised``) and ``raw_div_t``
# (``walls.divergence_correction: false``, see ``tangential_divergence``).
WallLayer = namedtuple("WallLayer", "rn nxw nyw nzw hb div_t renormalise raw_div_t")
# The layer depth L_a's group (``walls.wall_stress: layer``; see ``layer_pair``).
Layer = namedtuple("Layer", "depth rn nxw nyw nzw hb h norm kind")


def wall_layer_group(div_t, P, C):
    """``WallLayer`` of the particle arrays ``P`` and constants ``C``, None where the scene has no
    wall layer (``div_t`` None)."""
    if div_t is None:
        return None
    return WallLayer(P.rn, P.nxw, P.nyw, P.nzw, C.hb, div_t, C.wall_gradient, C.raw_div_t)


def layer_group(depth, P, C):
    """``Layer``, None unless ``walls.wall_stress: layer`` (``depth`` = ``P.layer_depth`` None)."""
    if depth is None:
        return None
    return Layer(depth, P.rn, P.nxw, P.nyw, P.nzw, C.hb, C.layer_h, C.layer_norm, C.kernel)


@jit
def layer_pair(L, i, j, dx, dy, dz, r2, V_b):
    """Neighbour j's share of the wall-layer depth of particle i (inside the layer):

        L_a = sum_{b in layer} V_b w(|r_ab,t| / ``L.h``) / ``L.norm``,

    a kernel sum along the wall over the layer's particles (r_ab,t: the part of r_ab along
    the wall, from a's normal; w the kernel's shape, ``L.kind``), normalised by its value on the lattice,
    ``L.norm`` = r0^(d-1) sum_k w(|k| r0 / ``L.h``) over the (d-1)-dimensional lattice, so
    L_a = r0 on the initial lattice's one row (``layer_kernel``); the wall stress per unit
    mass is then u*^2/L_a (``walls.wall_stress: layer``).  dz = 0 in 2D."""
    if not L.rn[j] < L.hb:
        return 0.0
    dn = dx * L.nxw[i] + dy * L.nyw[i] + dz * component(L.nzw, i)
    qt = math.sqrt(max(r2 - dn * dn, 0.0)) / L.h
    if qt < kernel.SUPPORT:
        return V_b * kernel.shape(qt, L.kind)
    return 0.0


@jit
def store_layer_depth(layer, i, total):
    """Particle i's layer depth L_a from the sum of ``layer_pair`` over its neighbours."""
    layer.depth[i] = total / layer.norm


@jit
def store_tangential_divergence(wall, z, i, in_layer, raw, G):
    """Particle i's div_t (``tangential_divergence``) inside the layer, 0 outside it: from the
    renormalised gradient G, or the sum (16) as printed ``raw`` where ``wall.raw_div_t``."""
    if not in_layer:
        wall.div_t[i] = 0.0
    elif wall.raw_div_t != 0:
        wall.div_t[i] = tangential_divergence(wall, z, i, raw)
    else:
        wall.div_t[i] = tangential_divergence(wall, z, i, G)


@jit
def tangential_divergence(wall, z, i, G):
    """div_t = div v - n.(grad v).n of wall-layer particle i from the velocity gradient G
    (9-tuple, row-major; 2D: its 2 x 2 block).

    The continuity pass hands it the renormalised gradient where ``wall.renormalise``,
    unless ``wall.raw_div_t`` (``walls.divergence_correction: false``): then the sum (16)
    as printed, while nu_t and the rest keep the renormalised gradient.  Why: in
    turbulent_channel with the renormalised div_t the bed's wall layer fills (the layer's
    normal velocity -r_n div_t walks particles towards the bed), with the printed one it
    holds.  A reading: M^-1's off-diagonal terms on a disordered layer carry the bed's
    shear du/dy into du/dx + dw/dz.  Not a remedy for the channel's profile: the mean
    density creeps up, and the absolute pressure on the symmetric pressure term then
    carries the shear between the rows (a plug flow).  Measured:
    docs/findings/turbulent_channel.md."""
    t00, t01, t02, t10, t11, t12, t20, t21, t22 = G
    n0 = wall.nxw[i]
    n1 = wall.nyw[i]
    if z is None:
        nGn = n0 * (t00 * n0 + t01 * n1) + n1 * (t10 * n0 + t11 * n1)
        return t00 + t11 - nGn
    n2 = wall.nzw[i]
    nGn = (n0 * (t00 * n0 + t01 * n1 + t02 * n2) + n1 * (t10 * n0 + t11 * n1 + t12 * n2)
           + n2 * (t20 * n0 + t21 * n1 + t22 * n2))
    return t00 + t11 + t22 - nGn


@jit
def wall_forces(P, z, C, W, rn):
    """Add the wall terms of (8): pressure support, wall shear (17), or the repulsive force.

    ``rn`` = ``P.rn``, None in a scene without walls: nothing to add.  The options
    (``W.slip``, ``P.layer_depth``, ``C.implicit_friction``) reach ``_wall_forces`` as
    its own arguments, so Numba prunes the ones that are off.
    """
    if rn is not None:
        _wall_forces(P, z, C, W, P.apx, W.slip, P.layer_depth, C.implicit_friction)


@jit
def on_slip_plane(px, py, pz, rn, nx, ny, nz, slip):
    """Whether the nearest wall (distance rn, normal n) is one of the free-slip planes ``slip``."""
    for k in range(slip.shape[0]):
        d = (px - slip[k, 0]) * slip[k, 3] + (py - slip[k, 1]) * slip[k, 4] + (pz - slip[k, 2]) * slip[k, 5]
        same = nx * slip[k, 3] + ny * slip[k, 4] + nz * slip[k, 5]
        if same > 0.999 and abs(d - rn) <= 1e-9 * (abs(rn) + 1e-6):
            return True
    return False


@jit
def shear_rate(U, rn, nu, depth, law_floor):
    """g of (17), a_t = -g v_t: u*(U, max(r_n, ``law_floor``))^2 / (U depth); depth r0 as printed,
    or the layer's (see ``_wall_forces``); ``law_floor`` see ``_wall_shear``."""
    us = wall_law.u_star(U, max(rn, law_floor), nu)
    return us * us / (U * depth)


@jit
def _sheared(i, x, y, z, rn, nxw, nyw, nzw, hb, slip):
    """Particle i is in the wall layer of a wall with shear (not a free-slip plane)."""
    if rn[i] >= hb:
        return False
    if slip is not None:
        pz = 0.0
        nz = 0.0
        if z is not None:
            pz = z[i]
            nz = nzw[i]
        if on_slip_plane(x[i], y[i], pz, rn[i], nxw[i], nyw[i], nz, slip):
            return False
    return True


@jit_parallel
def _wall_forces(P, z, C, W, apx, slip, layer, implicit):
    """The terms of ``wall_forces``.

    ``C.wall_tangential``: 1 (the default), or 0 (``walls.tangential_pressure_correction: false``):
    the factor of the tangential part of the gradient-deficit correction below.  That part
    is felt by the particle near the wall alone, no neighbour feels it back, so it adds
    momentum wherever the wall rows feel a mean tangential pressure force: in
    turbulent_channel the rows above drag the bed's rows forward through the pressure
    term, and its correction feeds them (``validation.benchmarks.turbulent_channel.bed_forces``;
    docs/findings/turbulent_channel.md).  Along a flat bed the tangential pressure
    gradient of a channel has no mean, and the correction exists for walls along gravity
    (a tank's side walls: the first row sinks without it), so a channel may switch it off.

    ``C.wall_support``: the factor of the mirror support, 2 for (8) (p_a/rho_a^2 + p_b/rho_b^2 with
    the mirror's p_b = p_a), 0 for the difference form (``forces.momentum``).

    Wall shear (17) with ``implicit`` (``C.implicit_friction``) None (explicit, as printed; else it is
    added by ``implicit_wall_friction`` after gravity).  ``slip``: None, or
    planes without shear (``walls.Walls.slip``).  ``layer``: None (the stress
    u*^2/r0 per unit mass, as printed), or each wall-layer particle's local
    layer depth L_a from ``forces.continuity_gradient``: u*^2/L_a (see
    ``forces`` for why).

    ``apx`` (``P.apx``, ``P.apy``, ``P.apz``): the pressure part of the acceleration from the momentum pass;
    near a wall its normal and tangential components are divided by
    1 - psi_n(r_n/h) and 1 - psi_t(r_n/h) (see ``walls``), after the mirror
    support 2 p/rho S has restored the constant part.
    """
    # the arrays one per statement, none unpacked from a tuple: see ``walls.geometry``
    u = P.u
    v = P.v
    w = P.w
    rho = P.rho
    p = P.p
    phase = P.phase
    rn = P.rn
    nxw = P.nxw
    nyw = P.nyw
    nzw = P.nzw
    ax = P.ax
    ay = P.ay
    az = P.az
    apy = P.apy
    apz = P.apz
    sx = P.sx
    sy = P.sy
    sz = P.sz
    x = P.x
    y = P.y
    treatment = C.treatment
    h = C.h
    hb = C.hb
    r0 = C.r0
    psi_n = W.psi_n
    psi_t = W.psi_t
    support = C.wall_support
    tangential = C.wall_tangential
    D_repulsive = C.D_repulsive
    law_floor = C.law_floor
    phase_nu = C.phase_nu
    for i in prange(u.shape[0]):
        ui = u[i]
        vi = v[i]
        wi = component(w, i)
        n2 = component(nzw, i)
        if treatment == WALL_LAYER or treatment == FREE_SLIP:
            if apx is not None:  # always given with these treatments; None types the others
                f = support * p[i] / rho[i]
                px = apx[i] + f * sx[i]
                py = apy[i] + f * sy[i]
                pz = 0.0
                if z is not None:
                    pz = apz[i] + f * sz[i]
                q = rn[i] / h
                if q < 2.0:
                    pn = px * nxw[i] + py * nyw[i] + pz * n2
                    cn = 1.0 / (1.0 - walls.lookup(q, psi_n)) - 1.0
                    ct = (1.0 / (1.0 - walls.lookup(q, psi_t)) - 1.0) * tangential
                    # corrected = p_t/(1-psi_t) + p_n/(1-psi_n): add the excess over p
                    px += ct * (px - pn * nxw[i]) + cn * pn * nxw[i]
                    py += ct * (py - pn * nyw[i]) + cn * pn * nyw[i]
                    if z is not None:
                        pz += ct * (pz - pn * n2) + cn * pn * n2
                ax[i] += px - apx[i]
                ay[i] += py - apy[i]
                if z is not None:
                    az[i] += pz - apz[i]
            if treatment == WALL_LAYER and implicit is None and _sheared(i, x, y, z, rn, nxw, nyw, nzw, hb, slip):
                depth = r0
                if layer is not None:
                    depth = layer[i]
                tx, ty, tz, g = _wall_shear(ui, vi, wi, nxw[i], nyw[i], n2, rn[i], law_floor,
                                            phase_nu[phase[i]], depth)
                ax[i] -= g * tx
                ay[i] -= g * ty
                if z is not None:
                    az[i] -= g * tz
        elif treatment == REPULSIVE:
            d = rn[i]
            r_c = 0.5 * r0
            if 0.0 < d < r_c:
                s = r_c / d
                f = D_repulsive * (s**REPULSIVE_P1 - s**REPULSIVE_P2) / d
                ax[i] += f * nxw[i]
                ay[i] += f * nyw[i]
                if z is not None:
                    az[i] += f * n2


@jit
def _wall_shear(ui, vi, wi, nx, ny, nz, rn_i, law_floor, nu, depth):
    """The velocity (tx, ty, tz) along the wall of normal (nx, ny, nz) and the rate g of the wall
    law's shear (17) on it, a_t = -g v_t (g = 0 at rest), the law solved at max(``rn_i``, ``law_floor``).

    ``law_floor``: 0 as printed (each particle's own r_n), or r0/2 with
    ``walls.wall_law_height: first_row`` (``law_floor``).  An SPH particle's velocity is a kernel average
    over ~h = 1.3 r0, so a particle at r_n << r0/2 carries about the first row's velocity,
    not the law's u(r_n); solved there the law returns a u* far above the wall's and the
    layer's particles near the bed brake the flow (docs/findings/turbulent_channel.md).  The
    wall-modelled LES's rule is the same: the matching height must lie where the LES field
    resolves the velocity, not in the first cell (Kawai & Larsson 2012, Phys. Fluids 24,
    015105); here no closer than the first row's centre on the lattice, r0/2.
    """
    vn = ui * nx + vi * ny + wi * nz
    tx = ui - vn * nx
    ty = vi - vn * ny
    tz = wi - vn * nz
    U = math.sqrt(tx * tx + ty * ty + tz * tz)
    g = shear_rate(U, rn_i, nu, depth, law_floor) if U > 0.0 else 0.0     # (17)
    return tx, ty, tz, g


@jit
def implicit_wall_friction(P, z, C, W, rn, implicit, dt):
    """The wall shear (17) backward-Euler in the tangential velocity (``walls.friction: implicit``).

    Explicit, a_t = -g v_t^n with g = u*^2/(|v_t| r0) is stable only for
    g dt < 2; in the viscous sublayer g = nu/(r_n r0), which exceeds 2/dt once
    r_n < nu dt/(2 r0) (issue 12; nothing in the time step bounds it).  Here,
    with u* and so g taken at the old state (the law's nonlinearity lagged),
    the shear acts on the new velocity, v_t^{n+1} = v_t^n + dt (a_t - g v_t^{n+1}):

        a_f = -g (v_t^n + dt a_t) / (1 + g dt)

    added to the other accelerations a (gravity included; a_t their tangential
    part).  The friction alone then damps v_t by 1/(1 + g dt) per step, never
    overshooting, for any dt; a steady state (a_t = g v_t) is the explicit
    scheme's.  (The symplectic scheme applies it in its two half kicks with the
    full step's dt: the same fixed point, the same damping bound.)
    ``implicit`` (``C.implicit_friction``) None: the explicit shear of ``_wall_forces`` is used
    instead; ``rn`` (``P.rn``) None: no walls.
    """
    if rn is not None and implicit is not None and C.treatment == WALL_LAYER:
        _implicit_wall_friction(P, z, C, W.slip, P.layer_depth, dt)


@jit_parallel
def _implicit_wall_friction(P, z, C, slip, layer, dt):
    # the arrays one per statement, none unpacked from a tuple: see ``walls.geometry``
    u = P.u
    v = P.v
    w = P.w
    rn = P.rn
    nxw = P.nxw
    nyw = P.nyw
    nzw = P.nzw
    ax = P.ax
    ay = P.ay
    az = P.az
    x = P.x
    y = P.y
    phase = P.phase
    hb = C.hb
    r0 = C.r0
    law_floor = C.law_floor
    phase_nu = C.phase_nu
    for i in prange(u.shape[0]):
        if not _sheared(i, x, y, z, rn, nxw, nyw, nzw, hb, slip):
            continue
        n2 = component(nzw, i)
        azi = component(az, i)
        depth = r0
        if layer is not None:
            depth = layer[i]
        tx, ty, tz, g = _wall_shear(u[i], v[i], component(w, i), nxw[i], nyw[i], n2, rn[i], law_floor,
                                    phase_nu[phase[i]], depth)
        if g > 0.0:
            an = ax[i] * nxw[i] + ay[i] * nyw[i] + azi * n2
            c = g / (1.0 + g * dt)
            ax[i] -= c * (tx + dt * (ax[i] - an * nxw[i]))
            ay[i] -= c * (ty + dt * (ay[i] - an * nyw[i]))
            if z is not None:
                az[i] -= c * (tz + dt * (azi - an * n2))


@jit
def wall_continuity(treatment, u, v, w, rho, sx, sy, sz, drho):
    """The truncated part of (9) at a wall: -rho v.S, the wall at rest (see ``walls``); ``sx`` None: no walls."""
    if sx is not None and (treatment == WALL_LAYER or treatment == FREE_SLIP):
        _wall_continuity(u, v, w, rho, sx, sy, sz, drho)


@jit_parallel
def _wall_continuity(u, v, w, rho, sx, sy, sz, drho):
    for i in prange(u.shape[0]):
        vs = u[i] * sx[i] + v[i] * sy[i]
        if w is not None:
            vs += w[i] * sz[i]
        drho[i] -= rho[i] * vs


@jit
def remove_normal_acceleration(ax, ay, az, rn, nxw, nyw, nzw, div_t, hb):
    """Inside the wall layer the normal velocity is kinematic: drop a_n there.

    ``div_t`` None: no wall layer in this scene, nothing to do."""
    if div_t is not None:
        _remove_normal_acceleration(ax, ay, az, rn, nxw, nyw, nzw, hb)


@jit_parallel
def _remove_normal_acceleration(ax, ay, az, rn, nxw, nyw, nzw, hb):
    for i in prange(ax.shape[0]):
        if rn[i] < hb:
            an = ax[i] * nxw[i] + ay[i] * nyw[i]
            if az is not None:
                an += az[i] * nzw[i]
            ax[i] -= an * nxw[i]
            ay[i] -= an * nyw[i]
            if az is not None:
                az[i] -= an * nzw[i]


@jit
def wall_layer_velocity(u, v, w, rn, nxw, nyw, nzw, div_t, hb):
    """Set v_n = -r_n div_t for every particle inside the wall layer (``div_t`` None: no layer)."""
    if div_t is not None:
        _wall_layer_velocity(u, v, w, rn, nxw, nyw, nzw, div_t, hb)


@jit_parallel
def _wall_layer_velocity(u, v, w, rn, nxw, nyw, nzw, div_t, hb):
    for i in prange(u.shape[0]):
        if rn[i] < hb:
            n2 = 0.0
            wi = 0.0
            if w is not None:
                n2 = nzw[i]
                wi = w[i]
            vn = u[i] * nxw[i] + v[i] * nyw[i] + wi * n2
            dv = -rn[i] * div_t[i] - vn
            u[i] += dv * nxw[i]
            v[i] += dv * nyw[i]
            if w is not None:
                w[i] += dv * n2


@jit_parallel
def _wrap(a, lo, length):
    """Bring coordinates back into [lo, lo + length) along one periodic axis."""
    for i in prange(a.shape[0]):
        s = (a[i] - lo) % length
        a[i] = lo + s


@jit
def wrap_periodic(x, y, z, lo, length, periodic):
    """Wrap the positions along every periodic axis (z None in 2D)."""
    if periodic[0]:
        _wrap(x, lo[0], length[0])
    if periodic[1]:
        _wrap(y, lo[1], length[1])
    if z is not None and periodic[2]:
        _wrap(z, lo[2], length[2])
