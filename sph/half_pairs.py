"""The neighbour passes with each pair once (``numerics.pairs: half``, the default).

The gather passes of ``forces`` visit every pair from both sides: particle a
sums over b, and later b over a, computing the same distance, kernel
gradient and most of the same products twice.  Here particle i visits only
the neighbours j > i (in the sorted order, through the same link-cell ranges)
and adds the pair's share to both: grad_a W_ab = F_ab r_ab and grad_b W_ba =
-F_ab r_ab, so each term is one evaluation of the pair geometry and the
kernel, and two cheap products (the masses, volumes and per-particle flags
swapped).  Newton's third law per pair, as molecular-dynamics codes apply it
(e.g. Allen & Tildesley 1987, Computer Simulation of Liquids, sec. 5.3; the
half stencil of DualSPHysics' CPU code, Crespo et al. 2015, Comput. Phys.
Commun. 187, 204-216).

Race-free on any thread count: the particles are cut into one contiguous
chunk per thread (``chunks``), and every chunk adds into its own row of a
scratch array ``acc[chunk, particle, field]`` (per-thread buffers), the i-side
sums once per particle, the j-side once per pair; a parallel loop over the
particles then adds the rows and finishes each particle as the gather pass
does.  The rows cost (threads x particles x fields) doubles for the length of
a pass (``scratch_fields``); cell colouring would avoid them at the price of
load balance over few slabs, and is not built.

The sums run in another order than the gather's, so the two agree at
round-off, not bit for bit; for one thread count a run is still
deterministic (resume is bit for bit).  Pair counting: the totals of
``forces`` (every ordered pair with |r_ab| < 2h, the particle itself
included, once per pass), each pair's two counted at the particle that
visits it (``pairs[i]`` += 1 + 2 per pair with j > i).

What each side gets (a the particle, b its neighbour, r = r_ab):

- continuity (9): -m_b F v_ab.r, and b: -m_a F v_ab.r (v_ba.r_ba = v_ab.r_ab),
  in the volume form rho_a/rho_b and rho_b/rho_a;
- delta-SPH, the layer depth, the mirror images' gradient: the term's pair
  function called for (a, b, r) and (b, a, -r);
- the velocity gradient (16) and its moment: V_b F (v_b - v_a) (x) r and
  V_a F (v_b - v_a) (x) r (both factors change sign for b);
- the concentration gradient: V_b F r and -V_a F r; div r: -V F r^2 for both;
- the viscous moments (``forces._viscous_moments``): a third pass, once the
  velocity gradients of all particles are known;
- momentum (8): the pressure products pp_ab (symmetric, or antisymmetric in
  the difference form) and Pi_ab (symmetric), a_a += -m_b (pp_ab + Pi) F r,
  a_b += m_a (pp_ba + Pi) F r; the RKGC form's pressure vector q_ab
  (``forces.rkgc_pair``, not along r): a_a += -m_b q_ab, a_b += m_a q_ab.

With the neighbour list on, the continuity pass lists the candidates j > i,
and the momentum pass visits those.
"""
import math

import numpy as np

from . import boundaries, density_diffusion, forces, kernel, shifting, turbulence, viscosity
from .forces import encode, decode, pair_offset, renormalised
from .jit import jit, jit_parallel, prange
from .particles import component

# the fields of the continuity pass's scratch rows: drho, then each term's own
# (``continuity``: grad v 9, its moment 6, L_a 1, grad C and div r 4, the images' grad C 3)
_DRHO, _BASE = 0, 1
# the momentum pass's: a (3), the pressure part (3)
_AX, _APX = 0, 3


def scratch_fields(dim: int, gradient: bool, moment: bool, layer: bool, concentration: bool,
                   mirror: bool, pressure_part: bool) -> tuple[int, int]:
    """(continuity, momentum) scratch fields per particle and thread (doubles), as the passes
    allocate them: what the per-thread buffers cost."""
    cont = _BASE + 9 * gradient + 6 * moment + layer + 4 * concentration + 3 * mirror
    return cont, _APX + 3 * pressure_part


@jit
def chunks(n, threads):
    """(number of chunks, their bounds): one contiguous chunk of the sorted particles per thread
    (``threads``: ``Links.chunks``, Numba's thread count when the step was called; read in
    Python, since a cached kernel cannot call ``numba.get_num_threads``)."""
    nt = max(1, min(threads, n))
    bounds = np.empty(nt + 1, np.int64)
    for t in range(nt + 1):
        bounds[t] = t * n // nt
    return nt, bounds


@jit
def continuity(P, z, L, C, NL, volume_form, diffusion, les, wall, layer, visc, gradc, mirror):
    """``forces.continuity_gradient`` with each pair once: the same arguments, the same results."""
    gradient = les is not None or visc is not None or wall is not None
    moment = wall is not None and wall.renormalise != 0
    o_g = _BASE
    o_m = o_g + 9 * gradient
    o_l = o_m + 6 * moment
    o_c = o_l + (layer is not None)
    o_i = o_c + 4 * (gradc is not None)
    nf = o_i + 3 * (mirror is not None)
    n = P.x.shape[0]
    nt, bounds = chunks(n, L.chunks)
    acc = np.zeros((nt, n, nf))
    # 1/rho once per particle, not once per pair (a serial loop: a second parallel loop in the pass
    # would cost more to compile than it saves)
    _continuity_pairs(P, z, L, C, NL, acc, bounds, (o_g, o_m, o_l, o_c, o_i), 1.0 / P.rho, volume_form, diffusion,
                      les, wall, layer, gradc, mirror, visc)
    G9 = np.empty((n, 9)) if visc is not None else np.empty((0, 9))
    _continuity_finish(P, z, C, NL, acc, (o_g, o_m, o_l, o_c, o_i), les, wall, layer, visc, gradc, mirror, G9)
    if visc is not None:
        _moments(P, z, L, C, NL, G9, visc)


@jit
def _flags(i, h, les, wall, visc, mirror):
    """Particle i's (inside the wall layer, within 2h of a wall with renormalisation, needs grad v,
    has mirror images): as ``forces.continuity_gradient`` decides them."""
    in_layer = False
    near = False
    if wall is not None:
        in_layer = wall.rn[i] < wall.hb
        near = wall.renormalise != 0 and wall.rn[i] < kernel.SUPPORT * h
    gradient = in_layer or les is not None or visc is not None
    mirrored = False
    if mirror is not None:
        mirrored = mirror.rn[i] < mirror.hb
    return in_layer, near, gradient, mirrored


@jit_parallel
def _continuity_pairs(P, z, L, C, NL, acc, bounds, O, inv_rho, volume_form, diffusion, les, wall, layer, gradc,
                      mirror, visc):
    """Each chunk's pairs into its row of ``acc`` (see the module docstring); ``O`` the offsets of
    the terms' fields (grad v, its moment, L_a, grad C, the images' grad C); ``inv_rho`` 1/rho."""
    x = P.x                           # one per statement, none unpacked from a tuple: see ``forces``
    y = P.y
    u = P.u
    v = P.v
    w = P.w
    rho = P.rho
    mass = P.mass
    phase = P.phase
    pairs = P.pairs
    cell = L.cell
    first = L.first
    rlo = L.rlo
    rhi = L.rhi
    shift = L.shift
    o_g, o_m, o_l, o_c, o_i = O
    h = C.h
    dim = 2 if z is None else 3
    coef = C.sigma_d / h ** (dim + 2)
    kind = C.kernel
    s2 = (kernel.SUPPORT * h) ** 2
    inv_h = 1.0 / h
    reach2 = 0.0
    stride = 0
    if NL is not None:
        index = NL.index
        count = NL.count
        stride = NL.stride
        reach2 = NL.reach2
    # the flags' arrays and constants in locals: a group's member read per pair inside the
    # parallel loop costs a reference count each time (the wall-model step ran 1.5 x slower)
    always = les is not None or visc is not None
    w_hb = 0.0
    w_near = -1.0
    if wall is not None:
        w_rn = wall.rn
        w_hb = wall.hb
        if wall.renormalise != 0:
            w_near = kernel.SUPPORT * h
    m_hb = 0.0
    if mirror is not None:
        m_rn = mirror.rn
        m_hb = mirror.hb
    nt = bounds.shape[0] - 1
    for t in prange(nt):
        for i in range(bounds[t], bounds[t + 1]):
            in_layer, near, gradient, mirrored = _flags(i, h, les, wall, visc, mirror)
            c = cell[i]
            xi = x[i]
            yi = y[i]
            ui = u[i]
            vi = v[i]
            zi = component(z, i)
            wi = component(w, i)
            rhoi = rho[i]
            Vi = mass[i] * inv_rho[i]
            g00 = g01 = g02 = g10 = g11 = g12 = g20 = g21 = g22 = 0.0
            m00 = m01 = m02 = m11 = m12 = m22 = 0.0
            lsum = 0.0
            cgx = cgy = cgz = cdiv = 0.0
            cmx = cmy = cmz = 0.0
            drhoi = 0.0
            npair = 1                  # the particle itself; of its terms only L_a and the images' see it
            if layer is not None and in_layer:
                lsum += boundaries.layer_pair(layer, i, i, 0.0, 0.0, 0.0, 0.0, Vi)
            if mirror is not None and mirrored:
                ex, ey, ez = shifting.mirror_pair(mirror, i, i, 0.0, 0.0, 0.0, 0.0, Vi, coef, inv_h, s2, kind)
                cmx += ex
                cmy += ey
                cmz += ez
            listed = 0
            for r in range(first[c], first[c + 1]):
                shx = shift[r, 0]
                shy = shift[r, 1]
                shz = shift[r, 2]
                for j in range(max(rlo[r], i + 1), rhi[r]):
                    dx, dy, dz, r2 = pair_offset(xi, yi, zi, j, x, y, z, shx, shy, shz)
                    if NL is not None and r2 < reach2:
                        if listed < stride:
                            index[i * stride + listed] = encode(j, r - first[c])
                        listed += 1
                    if r2 >= s2:
                        continue
                    npair += 1
                    F = coef * kernel.shape_derivative_over_q(math.sqrt(r2) * inv_h, kind)
                    mFj = mass[j] * F
                    mFi = mass[i] * F
                    du = u[j] - ui                     # v_b - v_a, grad_a W_ab = F r_ab
                    dv = v[j] - vi
                    dw = 0.0
                    vdotr = du * dx + dv * dy
                    if z is not None:
                        dw = w[j] - wi
                        vdotr += dw * dz
                    if volume_form is not None:                       # (9), volume form
                        drhoi -= mFj * vdotr * rhoi * inv_rho[j]
                        acc[t, j, _DRHO] -= mFi * vdotr * rho[j] * inv_rho[i]
                    else:                                             # (9)
                        drhoi -= mFj * vdotr
                        acc[t, j, _DRHO] -= mFi * vdotr
                    if diffusion is not None:
                        drhoi += density_diffusion.pair(diffusion, phase, i, j, rhoi, rho[j], mFj, dx, dy, dz)
                        acc[t, j, _DRHO] += density_diffusion.pair(diffusion, phase, j, i, rho[j], rhoi, mFi,
                                                                   -dx, -dy, -dz)
                    in_layer_j = False                 # j's flags, as ``_flags``
                    near_j = False
                    if wall is not None:
                        in_layer_j = w_rn[j] < w_hb
                        near_j = w_rn[j] < w_near
                    gradient_j = in_layer_j or always
                    mirrored_j = False
                    if mirror is not None:
                        mirrored_j = m_rn[j] < m_hb
                    Vj = mass[j] * inv_rho[j]
                    if layer is not None:
                        if in_layer:
                            lsum += boundaries.layer_pair(layer, i, j, dx, dy, dz, r2, Vj)
                        if in_layer_j:
                            acc[t, j, o_l] += boundaries.layer_pair(layer, j, i, -dx, -dy, -dz, r2, Vi)
                    VFj = Vj * F
                    VFi = Vi * F
                    if gradc is not None:                             # shifting: grad C, div r
                        cgx += VFj * dx
                        cgy += VFj * dy
                        cgz += VFj * dz
                        cdiv -= VFj * r2
                        acc[t, j, o_c] -= VFi * dx
                        acc[t, j, o_c + 1] -= VFi * dy
                        acc[t, j, o_c + 2] -= VFi * dz
                        acc[t, j, o_c + 3] -= VFi * r2
                    if mirror is not None:                            # the mirror images' gradient
                        if mirrored:
                            ex, ey, ez = shifting.mirror_pair(mirror, i, j, dx, dy, dz, r2, Vj, coef, inv_h, s2,
                                                              kind)
                            cmx += ex
                            cmy += ey
                            cmz += ez
                        if mirrored_j:
                            ex, ey, ez = shifting.mirror_pair(mirror, j, i, -dx, -dy, -dz, r2, Vi, coef, inv_h,
                                                              s2, kind)
                            acc[t, j, o_i] += ex
                            acc[t, j, o_i + 1] += ey
                            acc[t, j, o_i + 2] += ez
                    if gradient:                                      # (16), a's side
                        if near:
                            m00 -= VFj * dx * dx
                            m01 -= VFj * dx * dy
                            m11 -= VFj * dy * dy
                            if z is not None:
                                m02 -= VFj * dx * dz
                                m12 -= VFj * dy * dz
                                m22 -= VFj * dz * dz
                        g00 += du * VFj * dx
                        g01 += du * VFj * dy
                        g10 += dv * VFj * dx
                        g11 += dv * VFj * dy
                        if z is not None:
                            g02 += du * VFj * dz
                            g12 += dv * VFj * dz
                            g20 += dw * VFj * dx
                            g21 += dw * VFj * dy
                            g22 += dw * VFj * dz
                    if gradient_j:                                    # b's side: (v_a - v_b) (x) (-r)
                        # written here, not through a helper: a helper's writes to ``acc`` made
                        # the moments pass three times slower (docs/findings/solver.md)
                        if near_j:
                            acc[t, j, o_m] -= VFi * dx * dx
                            acc[t, j, o_m + 1] -= VFi * dx * dy
                            acc[t, j, o_m + 3] -= VFi * dy * dy
                            if z is not None:
                                acc[t, j, o_m + 2] -= VFi * dx * dz
                                acc[t, j, o_m + 4] -= VFi * dy * dz
                                acc[t, j, o_m + 5] -= VFi * dz * dz
                        acc[t, j, o_g] += du * VFi * dx
                        acc[t, j, o_g + 1] += du * VFi * dy
                        acc[t, j, o_g + 3] += dv * VFi * dx
                        acc[t, j, o_g + 4] += dv * VFi * dy
                        if z is not None:
                            acc[t, j, o_g + 2] += du * VFi * dz
                            acc[t, j, o_g + 5] += dv * VFi * dz
                            acc[t, j, o_g + 6] += dw * VFi * dx
                            acc[t, j, o_g + 7] += dw * VFi * dy
                            acc[t, j, o_g + 8] += dw * VFi * dz
            if NL is not None:
                count[i] = listed
            acc[t, i, _DRHO] += drhoi
            pairs[i] += 2 * npair - 1
            if gradient:
                _add_sums(acc, t, i, o_g, (g00, g01, g02, g10, g11, g12, g20, g21, g22))
                if near:
                    _add_sums(acc, t, i, o_m, (m00, m01, m02, m11, m12, m22))
            if layer is not None:
                acc[t, i, o_l] += lsum
            if gradc is not None:
                _add_sums(acc, t, i, o_c, (cgx, cgy, cgz, cdiv))
            if mirror is not None:
                _add_sums(acc, t, i, o_i, (cmx, cmy, cmz))


@jit
def _add_sums(acc, t, i, o, values):
    for k in range(len(values)):
        acc[t, i, o + k] += values[k]


@jit
def _add_rows(acc, i):
    """Particle i's rows added into the first, which then holds its sums (one loop over the
    fields instead of one per field read: the finishing passes compile in less time)."""
    for f in range(acc.shape[2]):
        s = acc[0, i, f]
        for t in range(1, acc.shape[0]):
            s += acc[t, i, f]
        acc[0, i, f] = s


@jit
def _sums9(row, o):
    return (row[o], row[o + 1], row[o + 2], row[o + 3], row[o + 4], row[o + 5], row[o + 6], row[o + 7], row[o + 8])


@jit_parallel
def _continuity_finish(P, z, C, NL, acc, O, les, wall, layer, visc, gradc, mirror, G9):
    """The rows added, and every particle finished as ``forces.continuity_gradient`` finishes it."""
    drho = P.drho                     # one per statement: see ``forces``
    o_g, o_m, o_l, o_c, o_i = O
    h = C.h
    dim = 2 if z is None else 3
    for i in prange(P.x.shape[0]):
        in_layer, near, gradient, mirrored = _flags(i, h, les, wall, visc, mirror)
        _add_rows(acc, i)
        row = acc[0, i]
        drho[i] = row[_DRHO]
        # a group's arrays are written through calls only (see ``forces``)
        if layer is not None:
            boundaries.store_layer_depth(layer, i, row[o_l])
        if gradc is not None:
            shifting.store(gradc, z, i, row[o_c], row[o_c + 1], row[o_c + 2], row[o_c + 3])
        if mirror is not None:
            shifting.store_mirror(mirror, z, i, row[o_i], row[o_i + 1], row[o_i + 2])
        raw = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        if gradient:
            raw = _sums9(row, o_g)
        G = raw
        if near and gradient:
            m22 = 1.0 if z is None else row[o_m + 5]
            G = renormalised(raw, (row[o_m], row[o_m + 1], row[o_m + 2], row[o_m + 3], row[o_m + 4], m22))
        if les is not None:
            turbulence.store_nu_t(les, i, G, h, dim)
        if visc is not None:
            _store_row(G9, i, G)
        if wall is not None:
            boundaries.store_tangential_divergence(wall, z, i, in_layer, raw, G)


@jit
def _store_row(G9, i, G):
    for k in range(9):
        G9[i, k] = G[k]


@jit
def _gradient_of(G9, i):
    return (G9[i, 0], G9[i, 1], G9[i, 2], G9[i, 3], G9[i, 4], G9[i, 5], G9[i, 6], G9[i, 7], G9[i, 8])


@jit
def _rGr(G9, i, dx, dy, dz):
    """r.G_i.r for particle i's velocity gradient."""
    return (dx * (G9[i, 0] * dx + G9[i, 1] * dy + G9[i, 2] * dz) + dy * (G9[i, 3] * dx + G9[i, 4] * dy + G9[i, 5] * dz)
            + dz * (G9[i, 6] * dx + G9[i, 7] * dy + G9[i, 8] * dz))


@jit
def _moments(P, z, L, C, NL, G9, visc):
    """``forces._viscous_moments`` for every particle with each pair once, then its ratio stored."""
    n = P.x.shape[0]
    nt, bounds = chunks(n, L.chunks)
    acc = np.zeros((nt, n, 2))
    _moment_pairs(P, z, L, C, NL, G9, acc, bounds)
    _moment_finish(z, acc, G9, visc)


@jit_parallel
def _moment_pairs(P, z, L, C, NL, G9, acc, bounds):
    x = P.x                           # one per statement: see ``forces``
    y = P.y
    rho = P.rho
    mass = P.mass
    cell = L.cell
    first = L.first
    rlo = L.rlo
    rhi = L.rhi
    shift = L.shift
    h = C.h
    dim = 2 if z is None else 3
    coef = C.sigma_d / h ** (dim + 2)
    s2 = (kernel.SUPPORT * h) ** 2
    K = (h, coef, s2, 1.0 / h, viscosity.REGULARISER * h * h, C.kernel)
    stride = 0
    if NL is not None:                # the list's arrays in locals, as in ``continuity``
        index = NL.index
        count = NL.count
        stride = NL.stride
    nt = bounds.shape[0] - 1
    for t in prange(nt):
        for i in range(bounds[t], bounds[t + 1]):
            c = cell[i]
            xi = x[i]
            yi = y[i]
            zi = component(z, i)
            Vi = mass[i] / rho[i]
            Gi = _gradient_of(G9, i)
            Ti = 0.0
            Ti_iso = 0.0
            use_list = False
            if NL is not None:
                use_list = count[i] <= stride
            if use_list:
                for m in range(count[i]):
                    j, rr = decode(index[i * stride + m])
                    r = first[c] + rr
                    dx, dy, dz, r2 = pair_offset(xi, yi, zi, j, x, y, z, shift[r, 0], shift[r, 1], shift[r, 2])
                    if r2 >= s2:
                        continue
                    a, b, aj, bj = _moment_pair(Gi, G9, j, dx, dy, dz, r2, Vi, mass[j] / rho[j], K)
                    Ti += a
                    Ti_iso += b
                    acc[t, j, 0] += aj
                    acc[t, j, 1] += bj
            else:
                for r in range(first[c], first[c + 1]):
                    shx = shift[r, 0]
                    shy = shift[r, 1]
                    shz = shift[r, 2]
                    for j in range(max(rlo[r], i + 1), rhi[r]):
                        dx, dy, dz, r2 = pair_offset(xi, yi, zi, j, x, y, z, shx, shy, shz)
                        if r2 >= s2:
                            continue
                        a, b, aj, bj = _moment_pair(Gi, G9, j, dx, dy, dz, r2, Vi, mass[j] / rho[j], K)
                        Ti += a
                        Ti_iso += b
                        acc[t, j, 0] += aj
                        acc[t, j, 1] += bj
            acc[t, i, 0] += Ti
            acc[t, i, 1] += Ti_iso


@jit
def _moment_pair(Gi, G9, j, dx, dy, dz, r2, Vi, Vj, K):
    """The pair (i, j)'s shares of both particles' viscous moments (``forces._moment_pair``):
    (i's two, j's two); ``Gi`` particle i's velocity gradient, ``K`` = (h, coef, s2, inv_h, eps)."""
    h, coef, s2, inv_h, eps, kind = K
    g00, g01, g02, g10, g11, g12, g20, g21, g22 = Gi
    wF = -coef * kernel.shape_derivative_over_q(math.sqrt(r2) * inv_h, kind) / (h * math.sqrt(r2 + eps))
    r4 = r2 * r2
    gi = dx * (g00 * dx + g01 * dy + g02 * dz) + dy * (g10 * dx + g11 * dy + g12 * dz) + \
        dz * (g20 * dx + g21 * dy + g22 * dz)
    gj = _rGr(G9, j, dx, dy, dz)                 # r_ba.G_b.r_ba = r_ab.G_b.r_ab
    return Vj * wF * gi * gi, Vj * wF * r4, Vi * wF * gj * gj, Vi * wF * r4


@jit_parallel
def _moment_finish(z, acc, G9, visc):
    dim = 2 if z is None else 3
    for i in prange(G9.shape[0]):
        _add_rows(acc, i)
        viscosity.store_local(visc, i, acc[0, i, 0], acc[0, i, 1], dim, _gradient_of(G9, i))


@jit
def momentum(P, z, L, C, NL, av_alpha, interface_form, apx, kgc):
    """``forces.momentum`` with each pair once: the same arguments, the same results."""
    n = P.x.shape[0]
    nt, bounds = chunks(n, L.chunks)
    acc = np.zeros((nt, n, _APX + 3 * (apx is not None)))
    # p/rho^2 (or 1/rho, the interface form) once per particle, serial as 1/rho in ``continuity``
    if interface_form is not None:
        p_rho2 = 1.0 / P.rho
    else:
        p_rho2 = P.p / (P.rho * P.rho)
    _momentum_pairs(P, z, L, C, NL, av_alpha, interface_form, apx, kgc, acc, bounds, p_rho2)
    _momentum_finish(P, z, apx, acc)


@jit
def _momentum_both(ai, j, B, w, d, K, av_alpha, interface_form):
    """Pair (a = i, b = j) of (8), both sides: (the factor of r_ab in a_a, its pressure part, the
    factor of r_ab in a_b, its pressure part).  Arguments as ``forces._momentum_pair``, ``ai``
    with a's mass last."""
    ui, vi, wi, rhoi, pi, pi_rho2, mui, mi = ai
    u, v, rho, p, p_rho2, mass, mu_eff = B
    dx, dy, dz, r2 = d
    coef, inv_h, h, C_mu, c_ab, kind = K
    F = coef * kernel.shape_derivative_over_q(math.sqrt(r2) * inv_h, kind)
    vdotr = (ui - u[j]) * dx + (vi - v[j]) * dy
    if w is not None:
        vdotr += (wi - w[j]) * dz
    mj = mass[j]
    rhoj = rho[j]
    Pi = viscosity.kajtar_monaghan(mui, mu_eff[j], rhoi, rhoj, vdotr, r2, h, C_mu)   # symmetric in a, b
    if av_alpha is not None:
        Pi += viscosity.monaghan_artificial(av_alpha, c_ab, 0.5 * (rhoi + rhoj), vdotr, r2, h)
    if interface_form is not None:
        if interface_form == forces.DIFFERENCE:
            pp = (p[j] - pi) * pi_rho2 * p_rho2[j]            # antisymmetric: pp_ba = -pp_ab
            ppb = -pp
        elif interface_form == forces.RKGC:
            pp = 0.0                                           # a vector of its own: ``forces.rkgc_pair``
            ppb = 0.0
        else:
            pp = (pi + p[j]) * pi_rho2 * p_rho2[j]            # Colagrossi & Landrini (2003)
            ppb = pp
    else:
        pp = pi_rho2 + p_rho2[j]                               # (8)
        ppb = pp
    # a_b gets m_a (pp_ba + Pi) F r_ab: grad_b W_ba = -F r_ab
    return -mj * (pp + Pi) * F, -mj * pp * F, mi * (ppb + Pi) * F, mi * ppb * F


@jit_parallel
def _momentum_pairs(P, z, L, C, NL, av_alpha, interface_form, apx, kgc, acc, bounds, p_rho2):
    x = P.x                        # one per statement: see ``forces``
    y = P.y
    u = P.u
    v = P.v
    w = P.w
    rho = P.rho
    p = P.p
    mass = P.mass
    mu_eff = P.mu_eff
    pairs = P.pairs
    bxy = P.bxy                    # the correction matrices (RKGC: ``forces.rkgc_pair``)
    byy = P.byy
    bxz = P.bxz
    byz = P.byz
    bzz = P.bzz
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
    stride = 0
    if NL is not None:                # the list's arrays in locals, as in ``continuity``
        index = NL.index
        count = NL.count
        stride = NL.stride
    nt = bounds.shape[0] - 1
    for t in prange(nt):
        for i in range(bounds[t], bounds[t + 1]):
            c = cell[i]
            xi = x[i]
            yi = y[i]
            zi = component(z, i)
            a = (u[i], v[i], component(w, i), rho[i], p[i], p_rho2[i], mu_eff[i], mass[i])
            B = (u, v, rho, p, p_rho2, mass, mu_eff)
            accx = accy = accz = 0.0
            pax = pay = paz = 0.0
            npair = 1                  # the particle itself (r = 0: no force)
            use_list = False
            if NL is not None:
                use_list = count[i] <= stride
            if use_list:
                for m in range(count[i]):
                    j, rr = decode(index[i * stride + m])
                    r = first[c] + rr
                    dx, dy, dz, r2 = pair_offset(xi, yi, zi, j, x, y, z, shift[r, 0], shift[r, 1], shift[r, 2])
                    if r2 >= s2:
                        continue
                    npair += 1
                    fi, pi_, fj, pj = _momentum_both(a, j, B, w, (dx, dy, dz, r2), K, av_alpha, interface_form)
                    accx += fi * dx
                    accy += fi * dy
                    pax += pi_ * dx
                    pay += pi_ * dy
                    if z is not None:
                        accz += fi * dz
                        paz += pi_ * dz
                    _add_momentum(acc, t, j, z, apx, fj, pj, dx, dy, dz)
                    if kgc is not None:
                        qx, qy, qz = forces.rkgc_scaled((kgc, bxy, bxz, byy, byz, bzz), i, j, p, p_rho2, (dx, dy, dz, r2), K)
                        accx -= mass[j] * qx
                        accy -= mass[j] * qy
                        accz -= mass[j] * qz
                        pax -= mass[j] * qx
                        pay -= mass[j] * qy
                        paz -= mass[j] * qz
                        _add_vector(acc, t, j, z, apx, mass[i] * qx, mass[i] * qy, mass[i] * qz)
            else:
                for r in range(first[c], first[c + 1]):
                    shx = shift[r, 0]
                    shy = shift[r, 1]
                    shz = shift[r, 2]
                    for j in range(max(rlo[r], i + 1), rhi[r]):
                        dx, dy, dz, r2 = pair_offset(xi, yi, zi, j, x, y, z, shx, shy, shz)
                        if r2 >= s2:
                            continue
                        npair += 1
                        fi, pi_, fj, pj = _momentum_both(a, j, B, w, (dx, dy, dz, r2), K, av_alpha, interface_form)
                        accx += fi * dx
                        accy += fi * dy
                        pax += pi_ * dx
                        pay += pi_ * dy
                        if z is not None:
                            accz += fi * dz
                            paz += pi_ * dz
                        _add_momentum(acc, t, j, z, apx, fj, pj, dx, dy, dz)
                        if kgc is not None:
                            qx, qy, qz = forces.rkgc_scaled((kgc, bxy, bxz, byy, byz, bzz), i, j, p, p_rho2, (dx, dy, dz, r2), K)
                            accx -= mass[j] * qx
                            accy -= mass[j] * qy
                            accz -= mass[j] * qz
                            pax -= mass[j] * qx
                            pay -= mass[j] * qy
                            paz -= mass[j] * qz
                            _add_vector(acc, t, j, z, apx, mass[i] * qx, mass[i] * qy, mass[i] * qz)
            acc[t, i, _AX] += accx
            acc[t, i, _AX + 1] += accy
            acc[t, i, _AX + 2] += accz
            pairs[i] += 2 * npair - 1
            if apx is not None:
                acc[t, i, _APX] += pax
                acc[t, i, _APX + 1] += pay
                acc[t, i, _APX + 2] += paz


@jit
def _add_momentum(acc, t, j, z, apx, fj, pj, dx, dy, dz):
    acc[t, j, _AX] += fj * dx
    acc[t, j, _AX + 1] += fj * dy
    if z is not None:
        acc[t, j, _AX + 2] += fj * dz
    if apx is not None:
        acc[t, j, _APX] += pj * dx
        acc[t, j, _APX + 1] += pj * dy
        if z is not None:
            acc[t, j, _APX + 2] += pj * dz


@jit
def _add_vector(acc, t, j, z, apx, qx, qy, qz):
    """Particle j's share of a pair's acceleration that is not along r_ab (RKGC), to a and to its
    pressure part."""
    acc[t, j, _AX] += qx
    acc[t, j, _AX + 1] += qy
    if z is not None:
        acc[t, j, _AX + 2] += qz
    if apx is not None:
        acc[t, j, _APX] += qx
        acc[t, j, _APX + 1] += qy
        if z is not None:
            acc[t, j, _APX + 2] += qz


@jit_parallel
def _momentum_finish(P, z, apx, acc):
    ax = P.ax                      # one per statement: see ``forces``
    ay = P.ay
    az = P.az
    apy = P.apy
    apz = P.apz
    for i in prange(P.x.shape[0]):
        _add_rows(acc, i)
        ax[i] = acc[0, i, _AX]
        ay[i] = acc[0, i, _AX + 1]
        if z is not None:
            az[i] = acc[0, i, _AX + 2]
        if apx is not None:
            apx[i] = acc[0, i, _APX]
            apy[i] = acc[0, i, _APX + 1]
            if z is not None:
                apz[i] = acc[0, i, _APX + 2]
