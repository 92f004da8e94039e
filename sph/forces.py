"""The neighbour passes as gathers (``numerics.pairs: gather``), and the pair terms.

The default passes visit each pair once (``half_pairs``, with the same pair
terms, in the same order of terms); these gathers stay as the reference
they are checked against (tests/test_half_pairs.py) and for comparison
(``sph bench --pairs gather``).

Every pass here is a gather over link cells (see ``neighbours``): particle i
visits the index ranges of its cell's neighbourhood and accumulates into
its own entries only, so the loop over i runs in parallel (prange) without
atomics.  A pass receives the pair geometry (r_ab, r^2, grad_a W_ab = F r_ab)
once per pair and hands it to the physics terms of the other modules.

- ``continuity_gradient``: continuity (9) and, where needed, the velocity
  gradient (16), from which per particle the Smagorinsky viscosity (15)
  and, inside the wall layer, the tangential divergence that the
  normal-velocity condition needs;
- ``momentum``: (8) with the symmetric pressure term, the Kajtar-Monaghan
  viscosity (7)/(14) and optionally Monaghan's artificial viscosity; for
  density ratios, optionally the interface form of the pressure term
  (Colagrossi & Landrini 2003).

Two passes, because the density must be updated before the pressure that
drives the velocity (see ``integrators``).

Optional terms are arguments of their own: a term's group (a named tuple of
its arrays and constants, defined and built in the term's module: e.g.
``turbulence.LES``, ``boundaries.Layer``) or ``None``.  Numba compiles a
separate specialisation for each combination and prunes ``if arg is not
None`` branches on a function's own arguments at compile time, so a
disabled term costs nothing per pair.  2D is the case ``z is None`` (``z``
passed beside ``P``, whose members Numba cannot prune).  A term's pair
function (e.g. ``density_diffusion.pair``) and finish step live in its
module; adding a term means its module (group, builder, pair function), its
field in ``particles`` or constant in ``integrators.Constants``, the scene
schema, and one call in the pass.

Numba's parallel loops and tuples (numba 0.68, tried here): a loop whose
arrays were unpacked from a tuple (``a, b = group``) loses its writes, and so
does a write to a group's member made in the loop body itself; reads are
fine, and so are writes made inside a function the loop calls.  So the
passes take each array they write by attribute, one per statement, before
the loop, and write a group's arrays through the term's ``store...``
function; the groups themselves are built in Python (``integrators.terms``).
``tests/test_scene.py`` checks that every field a step writes was written.

Pair counting: every ordered pair (i, j) with |r_ij| < 2h visited by a pass
counts once (``pairs[i]`` per particle).
"""
import math
from collections import namedtuple

import numpy as np

from . import boundaries, density_diffusion, kernel, shifting, turbulence, viscosity
from .particles import component
from .jit import jit, jit_parallel, prange


@jit
def pair_offset(xi, yi, zi, j, x, y, z, shx, shy, shz):
    """r_ab = r_a - r_b - s (s: the shift of the periodic image b is seen through) and |r_ab|^2;
    dz = 0 in 2D (``z`` None).  Every pass's pair geometry starts here."""
    dx = xi - x[j] - shx
    dy = yi - y[j] - shy
    r2 = dx * dx + dy * dy
    dz = 0.0
    if z is not None:
        dz = zi - z[j] - shz
        r2 += dz * dz
    return dx, dy, dz, r2


# The link cells of one sort, as the passes read them (``neighbours.cell_ranges``): each
# particle's cell, the cell's first range, the ranges' particle bounds and periodic shifts,
# and the number of chunks the passes with each pair once cut the particles into (one per
# thread: ``half_pairs.chunks``).
Links = namedtuple("Links", "cell first rlo rhi shift chunks", defaults=(1,))


@jit_parallel
def continuity_gradient(P, z, L, C, NL, volume_form, diffusion, les, wall, layer, visc, gradc, mirror):
    """drho/dt (9) into ``P.drho``; grad v (16) where a term needs it, and the terms' sums.

    ``P`` the particle arrays (``particles.Arrays``), ``z`` = ``P.z`` (None in 2D:
    passed on its own so that Numba compiles the 3D branches away), ``L`` the
    link cells (``Links``), ``C`` the constants (``h``, ``sigma_d``), ``NL`` the
    neighbour list (``neighbours.NeighbourList``) this pass records for the
    momentum pass, or None.  Every further argument is a term's group, None
    when the term is off (Numba prunes its branches): their pair functions and
    finish steps live in the term's own module.

    ``volume_form`` None: (9) as printed, sum_b m_b (v_a - v_b).grad_a W_ab.
    True: rho_a sum_b (m_b/rho_b) (v_a - v_b).grad_a W_ab (Colagrossi &
    Landrini 2003), which two phases need: with m_b, an air particle next to
    water would see water masses 20-1000 times its own.

    ``diffusion``: delta-SPH (``density_diffusion.Diffusion``).
    ``les``: Smagorinsky's nu_t (15) from grad v (``turbulence.LES``).
    ``wall``: the wall layer's tangential divergence and the gradient's
    renormalisation next to walls (``boundaries.WallLayer``).
    ``layer``: the wall layer's local depth L_a (``boundaries.Layer``).
    ``visc``: the local correction of the viscous sums (``viscosity.Local``).
    ``gradc``: particle shifting's concentration gradient and div r
    (``shifting.Concentration``); ``mirror``: the same gradient over the
    wall layer's mirror images (``shifting.Mirror``).

    The neighbour list: every candidate closer than sqrt(``NL.reach2``) (2h,
    plus the skin where the positions move between the passes), in the order
    of the scan, at most ``NL.stride`` per particle; ``NL.count[i]`` gets the
    full number.
    """
    # the arrays one per statement, none unpacked from a tuple: see ``walls.geometry``
    x = P.x
    y = P.y
    u = P.u
    v = P.v
    w = P.w
    rho = P.rho
    mass = P.mass
    phase = P.phase
    drho = P.drho
    pairs = P.pairs
    cell = L.cell
    first = L.first
    rlo = L.rlo
    rhi = L.rhi
    shift = L.shift
    h = C.h
    dim = 2 if z is None else 3
    coef = C.sigma_d / h ** (dim + 2)
    kind = C.kernel
    s2 = (kernel.SUPPORT * h) ** 2
    inv_h = 1.0 / h
    n = x.shape[0]
    inv_rho = np.empty(n)             # once per particle, not once per pair
    for i in prange(n):
        inv_rho[i] = 1.0 / rho[i]
    reach2 = 0.0                      # the neighbour list's, in locals: the loop writes its entries
    stride = 0
    if NL is not None:
        index = NL.index
        count = NL.count
        stride = NL.stride
        reach2 = NL.reach2
    for i in prange(n):
        in_layer = False              # inside the wall layer: div_t, L_a
        near = False                  # within 2h of a wall: the renormalised gradient
        if wall is not None:
            in_layer = wall.rn[i] < wall.hb
            near = wall.renormalise != 0 and wall.rn[i] < kernel.SUPPORT * h
        gradient = in_layer
        if les is not None or visc is not None:
            gradient = True
        mirrored = False
        if mirror is not None:
            mirrored = mirror.rn[i] < mirror.hb
        c = cell[i]
        xi = x[i]
        yi = y[i]
        ui = u[i]
        vi = v[i]
        zi = component(z, i)
        wi = component(w, i)
        g00 = g01 = g02 = g10 = g11 = g12 = g20 = g21 = g22 = 0.0
        m00 = m01 = m02 = m11 = m12 = m22 = 0.0
        lsum = 0.0
        cgx = cgy = cgz = cdiv = 0.0
        cmx = cmy = cmz = 0.0
        rhoi = rho[i]
        drhoi = 0.0
        npair = 0
        listed = 0
        for r in range(first[c], first[c + 1]):
            shx = shift[r, 0]
            shy = shift[r, 1]
            shz = shift[r, 2]
            for j in range(rlo[r], rhi[r]):
                dx, dy, dz, r2 = pair_offset(xi, yi, zi, j, x, y, z, shx, shy, shz)
                if NL is not None and r2 < reach2:
                    if listed < stride:
                        index[i * stride + listed] = encode(j, r - first[c])
                    listed += 1
                if r2 >= s2:
                    continue
                npair += 1
                mF = mass[j] * coef * kernel.shape_derivative_over_q(math.sqrt(r2) * inv_h, kind)
                # v_b - v_a; grad_a W_ab = F r_ab
                du = u[j] - ui
                dv = v[j] - vi
                vdotr = du * dx + dv * dy
                if z is not None:
                    vdotr += (w[j] - wi) * dz
                if volume_form is not None:
                    drhoi -= mF * vdotr * rhoi * inv_rho[j]                # (9), volume form
                else:
                    drhoi -= mF * vdotr                                    # (9)
                if diffusion is not None:
                    drhoi += density_diffusion.pair(diffusion, phase, i, j, rhoi, rho[j], mF, dx, dy, dz)
                if layer is not None and in_layer:
                    lsum += boundaries.layer_pair(layer, i, j, dx, dy, dz, r2, mass[j] * inv_rho[j])
                VF = mF * inv_rho[j]
                if gradc is not None:                                      # shifting: grad C, div r
                    cgx += VF * dx
                    cgy += VF * dy
                    cgz += VF * dz
                    cdiv -= VF * r2
                if mirrored:                                               # the mirror images' gradient
                    ex, ey, ez = shifting.mirror_pair(mirror, i, j, dx, dy, dz, r2, mass[j] * inv_rho[j],
                                                      coef, inv_h, s2, kind)
                    cmx += ex
                    cmy += ey
                    cmz += ez
                if not gradient:
                    continue
                F = VF                                                     # (16)
                if near:
                    m00 -= F * dx * dx
                    m01 -= F * dx * dy
                    m11 -= F * dy * dy
                    if z is not None:
                        m02 -= F * dx * dz
                        m12 -= F * dy * dz
                        m22 -= F * dz * dz
                g00 += du * F * dx
                g01 += du * F * dy
                g10 += dv * F * dx
                g11 += dv * F * dy
                if z is not None:
                    dw = w[j] - wi
                    g02 += du * F * dz
                    g12 += dv * F * dz
                    g20 += dw * F * dx
                    g21 += dw * F * dy
                    g22 += dw * F * dz
        pairs[i] += npair
        drho[i] = drhoi
        # a group's arrays are written through calls only: Numba's parallel loop drops a
        # write to a tuple's member made in the loop body itself (tests/test_scene.py checks the fields)
        if NL is not None:
            count[i] = listed
        if layer is not None:
            boundaries.store_layer_depth(layer, i, lsum)
        if gradc is not None:
            shifting.store(gradc, z, i, cgx, cgy, cgz, cdiv)
        if mirror is not None:
            shifting.store_mirror(mirror, z, i, cmx, cmy, cmz)
        raw = (g00, g01, g02, g10, g11, g12, g20, g21, g22)              # (16) as printed
        G = raw
        if near and gradient:
            if z is None:
                m22 = 1.0
            G = renormalised(raw, (m00, m01, m02, m11, m12, m22))
        if les is not None:
            turbulence.store_nu_t(les, i, G, h, dim)
        if visc is not None:
            T, T_iso = _viscous_moments(i, xi, yi, zi, x, y, z, mass, rho, L, NL, (h, coef, s2, inv_h, kind), G)
            viscosity.store_local(visc, i, T, T_iso, dim, G)
        if wall is not None:
            boundaries.store_tangential_divergence(wall, z, i, in_layer, raw, G)


@jit
def renormalised(G, M):
    """G M^-1 (M symmetric, given as its upper triangle m00 m01 m02 m11 m12 m22): the
    velocity gradient (16) renormalised by the moment M = -sum_b V_b F_ab r_ab (x) r_ab, the
    moment the sum delivers for a linear field v = G r (interior lattice: M = I), so exact
    for linear fields next to any wall and arrangement (``walls.gradient_correction``;
    Randles & Libersky 1996, Comput. Methods Appl. Mech. Eng. 139, 375-408; Bonet & Lok
    1999, ibid. 180, 97-115).  On the lattice's first row (r0/2, h = 1.3 r0) the sum alone
    gives about half of du/dy; the flat-wall tables of the pressure correction (``walls``,
    continuum integrals), tried first, fall short there because the discrete row sums
    differ from the continuum's (docs/findings/turbulent_channel.md).  G unchanged where
    M is singular (a neighbourhood that does not span the space)."""
    g00, g01, g02, g10, g11, g12, g20, g21, g22 = G
    m00, m01, m02, m11, m12, m22 = M
    c00 = m11 * m22 - m12 * m12
    c01 = m02 * m12 - m01 * m22
    c02 = m01 * m12 - m02 * m11
    det = m00 * c00 + m01 * c01 + m02 * c02
    if not det > 1e-6:
        return G
    c11 = m00 * m22 - m02 * m02
    c12 = m01 * m02 - m00 * m12
    c22 = m00 * m11 - m01 * m01
    inv = 1.0 / det
    i00, i01, i02, i11, i12, i22 = c00 * inv, c01 * inv, c02 * inv, c11 * inv, c12 * inv, c22 * inv
    return (g00 * i00 + g01 * i01 + g02 * i02, g00 * i01 + g01 * i11 + g02 * i12, g00 * i02 + g01 * i12 + g02 * i22,
            g10 * i00 + g11 * i01 + g12 * i02, g10 * i01 + g11 * i11 + g12 * i12, g10 * i02 + g11 * i12 + g12 * i22,
            g20 * i00 + g21 * i01 + g22 * i02, g20 * i01 + g21 * i11 + g22 * i12, g20 * i02 + g21 * i12 + g22 * i22)


@jit
def _moment_pair(xi, yi, zi, j, r, x, y, z, mass, rho, shift, K, G):
    """Neighbour j's share of ``_viscous_moments`` (j seen through link-cell range r); 0 beyond 2h.
    ``K`` = (h, coef, s2, inv_h, eps, kind)."""
    h, coef, s2, inv_h, eps, kind = K
    dx, dy, dz, r2 = pair_offset(xi, yi, zi, j, x, y, z, shift[r, 0], shift[r, 1], shift[r, 2])
    if r2 >= s2:
        return 0.0, 0.0
    g00, g01, g02, g10, g11, g12, g20, g21, g22 = G
    wF = -mass[j] / rho[j] * coef * kernel.shape_derivative_over_q(math.sqrt(r2) * inv_h, kind) / (
        h * math.sqrt(r2 + eps))
    rGr = dx * (g00 * dx + g01 * dy + g02 * dz) + dy * (g10 * dx + g11 * dy + g12 * dz) + \
        dz * (g20 * dx + g21 * dy + g22 * dz)
    return wF * rGr * rGr, wF * r2 * r2


@jit
def _viscous_moments(i, xi, yi, zi, x, y, z, mass, rho, L, NL, K, G):
    """The sums of ``viscosity.local_ratio`` over particle i's neighbours (its list, else its cells):
    (sum_b V_b (-F) (r.G.r)^2 / (h s), sum_b V_b (-F) r^4 / (h s)), s = sqrt(r^2 + 0.01 h^2).
    The particle itself adds nothing (r = 0).  ``K`` = (h, coef, s2, inv_h, kind)."""
    T = 0.0
    T_iso = 0.0
    h, coef, s2, inv_h, kind = K
    K = (h, coef, s2, inv_h, viscosity.REGULARISER * h * h, kind)
    c = L.cell[i]
    shift = L.shift
    if NL is not None and NL.count[i] <= NL.stride:
        for m in range(NL.count[i]):
            j, rr = decode(NL.index[i * NL.stride + m])
            a, b = _moment_pair(xi, yi, zi, j, L.first[c] + rr, x, y, z, mass, rho, shift, K, G)
            T += a
            T_iso += b
        return T, T_iso
    for r in range(L.first[c], L.first[c + 1]):
        for j in range(L.rlo[r], L.rhi[r]):
            a, b = _moment_pair(xi, yi, zi, j, r, x, y, z, mass, rho, shift, K, G)
            T += a
            T_iso += b
    return T, T_iso


# ``interface_form`` codes of the pressure term (None: (8) as printed)
INTERFACE, DIFFERENCE, RKGC = 1, 2, 3

# neighbour-list entries: the particle index in the low bits, the index of
# its link-cell range among the cell's ranges (< 81 for k <= 4 in 3D) above
INDEX_BITS = 24
MAX_LISTED_PARTICLES = 1 << INDEX_BITS
_INDEX_MASK = MAX_LISTED_PARTICLES - 1


@jit
def encode(j, local_range):
    return np.int32(j | (local_range << INDEX_BITS))


@jit
def decode(code):
    return code & _INDEX_MASK, code >> INDEX_BITS


@jit
def _momentum_pair(a, j, B, w, d, K, av_alpha, interface_form):
    """One pair of (8): (the factor of r_ab in a_a, the pressure part of it).

    ``a`` = (u, v, w, rho, p, p/rho^2, mu_eff) of particle a; ``B`` the arrays (u, v, rho, p,
    p/rho^2, mass, mu_eff) of the neighbours, ``w`` theirs (None in 2D); ``d`` = (r_ab, |r_ab|^2);
    ``K`` = (coef, inv_h, h, C_mu, c_ab, kind), c_ab the sound speed of the artificial viscosity,
    kind the kernel's code (``kernel.KERNELS``)."""
    ui, vi, wi, rhoi, pi, pi_rho2, mui = a
    u, v, rho, p, p_rho2, mass, mu_eff = B
    dx, dy, dz, r2 = d
    coef, inv_h, h, C_mu, c_ab, kind = K
    F = coef * kernel.shape_derivative_over_q(math.sqrt(r2) * inv_h, kind)
    vdotr = (ui - u[j]) * dx + (vi - v[j]) * dy
    if w is not None:
        vdotr += (wi - w[j]) * dz
    mj = mass[j]
    rhoj = rho[j]
    Pi = viscosity.kajtar_monaghan(mui, mu_eff[j], rhoi, rhoj, vdotr, r2, h, C_mu)
    if av_alpha is not None:
        Pi += viscosity.monaghan_artificial(av_alpha, c_ab, 0.5 * (rhoi + rhoj), vdotr, r2, h)
    if interface_form is not None:
        if interface_form == DIFFERENCE:
            pp = (p[j] - pi) * pi_rho2 * p_rho2[j]            # zeroth-order consistent (see ``momentum``)
        elif interface_form == RKGC:
            pp = 0.0                                           # a vector of its own: ``rkgc_pair``
        else:
            pp = (pi + p[j]) * pi_rho2 * p_rho2[j]            # Colagrossi & Landrini (2003)
    else:
        pp = pi_rho2 + p_rho2[j]                               # (8)
    return -mj * (pp + Pi) * F, -mj * pp * F                   # (8)


@jit
def rkgc_pair(bxx, bxy, bxz, byy, byz, bzz, i, j, pi, pj, dx, dy, dz, F):
    """q_ab = F (p_a B_b + p_b B_a) r_ab, the pair's vector of the reverse kernel-gradient corrected
    pressure term (``momentum``, RKGC): a_a += -V_b q_ab / rho_a, a_b += V_a q_ab / rho_b.
    ``bxx ... bzz``: the particles' correction matrices (``correction_matrices``; the z entries
    None in 2D, arguments of their own so that Numba prunes them)."""
    cxx = pi * bxx[j] + pj * bxx[i]
    cxy = pi * bxy[j] + pj * bxy[i]
    cyy = pi * byy[j] + pj * byy[i]
    qx = cxx * dx + cxy * dy
    qy = cxy * dx + cyy * dy
    qz = 0.0
    if bzz is not None:
        cxz = pi * bxz[j] + pj * bxz[i]
        cyz = pi * byz[j] + pj * byz[i]
        czz = pi * bzz[j] + pj * bzz[i]
        qx += cxz * dz
        qy += cyz * dz
        qz = cxz * dx + cyz * dy + czz * dz
    return F * qx, F * qy, F * qz


@jit
def rkgc_scaled(Bc, i, j, p, p_rho2, d, K):
    """``rkgc_pair`` over rho_a rho_b (``p_rho2`` = 1/rho in the forms other than (8)), its kernel
    factor from ``d`` = (r_ab, |r_ab|^2) and ``K`` as in ``_momentum_pair``: the pair's pressure
    acceleration is -m_b times this on a, m_a times it on b."""
    dx, dy, dz, r2 = d
    coef, inv_h, h, C_mu, c_ab, kind = K
    F = coef * kernel.shape_derivative_over_q(math.sqrt(r2) * inv_h, kind) * p_rho2[i] * p_rho2[j]
    bxx, bxy, bxz, byy, byz, bzz = Bc
    return rkgc_pair(bxx, bxy, bxz, byy, byz, bzz, i, j, p[i], p[j], dx, dy, dz, F)


@jit_parallel
def correction_matrices(P, z, L, C, bxx, rn):
    """The kernel-gradient correction B_a = M_a^-1, M_a = -sum_b V_b F_ab r_ab (x) r_ab (the moment of
    ``renormalised``; Bonet & Lok 1999), into ``P.bxx ... P.bzz`` for the pressure term's RKGC form
    (``momentum``; ``bxx`` = ``P.bxx``, passed on its own so that Numba compiles this pass only where
    the scene asks for it).  B_a is the identity where M_a is singular and, with walls (``rn`` not
    None), within 2h of a wall: there the fluid's sum lacks the wall's side, whose pressure the wall
    treatment supplies from the uncorrected sum (``boundaries.wall_forces``), and M^-1 would
    amplify the missing side.  A gather over the link cells, from the positions the momentum pass
    uses; its pairs count in ``P.pairs`` as every pass's do."""
    x = P.x                           # one per statement: see ``walls.geometry``
    y = P.y
    rho = P.rho
    mass = P.mass
    bxy = P.bxy
    byy = P.byy
    bxz = P.bxz
    byz = P.byz
    bzz = P.bzz
    pairs = P.pairs
    cell = L.cell
    first = L.first
    rlo = L.rlo
    rhi = L.rhi
    shift = L.shift
    h = C.h
    dim = 2 if z is None else 3
    coef = C.sigma_d / h ** (dim + 2)
    kind = C.kernel
    s2 = (kernel.SUPPORT * h) ** 2
    inv_h = 1.0 / h
    identity = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    for i in prange(x.shape[0]):
        B = identity
        if rn is None or rn[i] >= kernel.SUPPORT * h:
            xi = x[i]
            yi = y[i]
            zi = component(z, i)
            c = cell[i]
            m00 = m01 = m02 = m11 = m12 = m22 = 0.0
            npair = 0
            for r in range(first[c], first[c + 1]):
                for j in range(rlo[r], rhi[r]):
                    dx, dy, dz, r2 = pair_offset(xi, yi, zi, j, x, y, z, shift[r, 0], shift[r, 1], shift[r, 2])
                    if r2 >= s2:
                        continue
                    npair += 1                # counted as every pass counts (the module's docstring)
                    if r2 == 0.0:
                        continue
                    VF = mass[j] / rho[j] * coef * kernel.shape_derivative_over_q(math.sqrt(r2) * inv_h, kind)
                    m00 -= VF * dx * dx
                    m01 -= VF * dx * dy
                    m11 -= VF * dy * dy
                    if z is not None:
                        m02 -= VF * dx * dz
                        m12 -= VF * dy * dz
                        m22 -= VF * dz * dz
            pairs[i] += npair
            if z is None:
                m22 = 1.0
            B = renormalised(identity, (m00, m01, m02, m11, m12, m22))      # I M^-1
        bxx[i] = B[0]
        bxy[i] = B[1]
        byy[i] = B[4]
        if z is not None:
            bxz[i] = B[2]
            byz[i] = B[5]
            bzz[i] = B[8]


@jit_parallel
def momentum(P, z, L, C, NL, av_alpha, interface_form, apx, kgc):
    """(8) without body forces into ``P.ax, P.ay, (P.az)`` for every particle.

    ``P``, ``z``, ``L``, ``C``, ``NL``: as in ``continuity_gradient``; with a
    neighbour list, a particle whose list fits in its stride visits its listed
    candidates only, in the order of the scan, the others scan.  (With
    fastmath's reassociation the compiled list and scan loops may still round
    their sums differently: the list run differs from the scan run at
    round-off, ~1e-16 relative per step.)

    ``interface_form`` None: the pressure term of (8) as printed,
    m_b (p_a/rho_a^2 + p_b/rho_b^2).  True: m_b (p_a + p_b)/(rho_a rho_b)
    (Colagrossi & Landrini 2003, J. Comput. Phys. 191, 448-475, eq. (2.9);
    also Grenier et al. 2009, J. Comput. Phys. 228, 8380-8393), i.e.
    -(1/rho_a) sum_b V_b (p_a + p_b) grad_a W_ab with V_b = m_b/rho_b.  With
    two phases of equal particle volume but masses 20-1000 apart, (8) weighs
    a particle's own pressure p_a/rho_a^2 with its neighbours' masses: at a
    water face next to air, sum_b m_b grad W_ab no longer vanishes and the
    water's own pressure pushes it into the air (by ~ p_a/(rho_a h)); the
    volume form weighs with V_b, whose sum of gradients vanishes across the
    interface as it does inside one phase.  Pairs stay antisymmetric
    (m_a m_b (p_a+p_b)/(rho_a rho_b)), so momentum is still conserved.  For
    one phase of uniform density the two forms agree to O((rho_a - rho_b)^2).

    ``interface_form`` DIFFERENCE (``physics.pressure_gradient: difference``):
    m_b (p_b - p_a)/(rho_a rho_b), i.e. -(1/rho_a) sum_b V_b (p_b - p_a) grad_a W_ab,
    the gradient estimate that a uniform pressure leaves without force on any
    arrangement (zeroth-order consistent; e.g. Monaghan 2005, Rep. Prog. Phys.
    68, 1703, sec. 2.2; Price 2012, J. Comput. Phys. 231, 759), at the price of
    momentum conservation (pairs are not antisymmetric).  The symmetric form's
    force from a uniform p on disordered particles, p/rho^2 sum_b m_b grad W,
    is what turns the absolute pressure into lattice rigidity: it is what
    flattens the free-surface channel's profile, which a uniform pressure
    added to the lid channel reproduces and this form undoes.
    The walls' mirror support of the constant part is then zero
    (``boundaries.wall_forces``, ``support``).  Not for free surfaces: the
    truncated sum there misses the p = 0 outside, which the symmetric form
    supplies.  Nor, as it stands, for long runs: the symmetric form's pairwise
    repulsion, which it drops, is what keeps particles apart, and without it
    the particle noise grows.  Measured: docs/findings/turbulent_channel.md.

    ``interface_form`` RKGC (``physics.pressure_gradient: rkgc``): the reverse
    kernel-gradient correction of Zhang, Adams & Hu (2024, arXiv 2406.02576,
    "Towards high-order consistency and convergence of conservative SPH
    approximations"), -(1/rho_a) sum_b V_b (p_a B_b + p_b B_a) grad_a W_ab with
    B the correction matrices (``correction_matrices``, Bonet & Lok 1999):
    the interface form with each particle's pressure weighed by its
    neighbour's matrix; pairs antisymmetric (momentum conserved), and the
    gradient of a linear pressure exact where the neighbourhood's matrices
    agree (a lattice: the (8)'s sum is off there by M - I, 1 % at h = 1.3 r0).
    Its uniform-pressure force -(p/rho_a) sum_b V_b (B_a + B_b) grad_a W_ab
    vanishes only on arrangements relaxed for it (the authors relax the
    particles first); on a disordered one it is not smaller than (8)'s
    (docs/findings/turbulent_channel.md).  ``kgc``: None, or ``P.bxx`` (the
    matrices' arrays live in ``P``) with this form.

    ``apx``: None, or ``P.apx``: then ``P.apx, P.apy, (P.apz)`` receive the
    pressure part of the acceleration alone (the wall treatment corrects it
    near walls).

    ``av_alpha``: None, or the alpha of Monaghan's artificial viscosity with
    ``C.c_max`` the sound speed it uses.
    """
    x = P.x                        # one per statement: see ``walls.geometry``
    y = P.y
    u = P.u
    v = P.v
    w = P.w
    rho = P.rho
    p = P.p
    mass = P.mass
    mu_eff = P.mu_eff
    ax = P.ax
    ay = P.ay
    az = P.az
    apy = P.apy
    apz = P.apz
    pairs = P.pairs
    cell = L.cell
    first = L.first
    rlo = L.rlo
    rhi = L.rhi
    shift = L.shift
    h = C.h
    dim = 2 if z is None else 3
    coef = C.sigma_d / h ** (dim + 2)
    s2 = (kernel.SUPPORT * h) ** 2
    K = (coef, 1.0 / h, h, C.C_mu, C.c_max, C.kernel)
    n = x.shape[0]
    bxy = P.bxy                       # the correction matrices (RKGC), read in the loop through ``Bc``
    byy = P.byy
    bxz = P.bxz
    byz = P.byz
    bzz = P.bzz
    p_rho2 = np.empty(n)              # p/rho^2 (or 1/rho, interface form) once per particle, not once per pair
    for i in prange(n):
        if interface_form is not None:
            p_rho2[i] = 1.0 / rho[i]
        else:
            p_rho2[i] = p[i] / (rho[i] * rho[i])
    for i in prange(n):
        c = cell[i]
        xi = x[i]
        yi = y[i]
        zi = component(z, i)
        a = (u[i], v[i], component(w, i), rho[i], p[i], p_rho2[i], mu_eff[i])
        B = (u, v, rho, p, p_rho2, mass, mu_eff)     # built here: the loop takes no tuple of arrays
        accx = accy = accz = 0.0
        pax = pay = paz = 0.0
        npair = 0
        use_list = False
        if NL is not None:
            use_list = NL.count[i] <= NL.stride
        if use_list:
            for m in range(NL.count[i]):
                j, rr = decode(NL.index[i * NL.stride + m])
                r = first[c] + rr
                dx, dy, dz, r2 = pair_offset(xi, yi, zi, j, x, y, z, shift[r, 0], shift[r, 1], shift[r, 2])
                if r2 >= s2:
                    continue
                npair += 1
                fac, fp = _momentum_pair(a, j, B, w, (dx, dy, dz, r2), K, av_alpha, interface_form)
                accx += fac * dx
                accy += fac * dy
                pax += fp * dx
                pay += fp * dy
                if z is not None:
                    accz += fac * dz
                    paz += fp * dz
                if kgc is not None:
                    qx, qy, qz = rkgc_scaled((kgc, bxy, bxz, byy, byz, bzz), i, j, p, p_rho2, (dx, dy, dz, r2), K)
                    accx -= mass[j] * qx
                    accy -= mass[j] * qy
                    accz -= mass[j] * qz
                    pax -= mass[j] * qx
                    pay -= mass[j] * qy
                    paz -= mass[j] * qz
        else:
            for r in range(first[c], first[c + 1]):
                shx = shift[r, 0]
                shy = shift[r, 1]
                shz = shift[r, 2]
                for j in range(rlo[r], rhi[r]):
                    dx, dy, dz, r2 = pair_offset(xi, yi, zi, j, x, y, z, shx, shy, shz)
                    if r2 >= s2:
                        continue
                    npair += 1
                    fac, fp = _momentum_pair(a, j, B, w, (dx, dy, dz, r2), K, av_alpha, interface_form)
                    accx += fac * dx
                    accy += fac * dy
                    pax += fp * dx
                    pay += fp * dy
                    if z is not None:
                        accz += fac * dz
                        paz += fp * dz
                    if kgc is not None:
                        qx, qy, qz = rkgc_scaled((kgc, bxy, bxz, byy, byz, bzz), i, j, p, p_rho2, (dx, dy, dz, r2),
                                                 K)
                        accx -= mass[j] * qx
                        accy -= mass[j] * qy
                        accz -= mass[j] * qz
                        pax -= mass[j] * qx
                        pay -= mass[j] * qy
                        paz -= mass[j] * qz
        ax[i] = accx
        ay[i] = accy
        if z is not None:
            az[i] = accz
        if apx is not None:   # the pressure part alone (the wall treatment corrects it)
            apx[i] = pax
            apy[i] = pay
            if z is not None:
                apz[i] = paz
        pairs[i] += npair
