"""The neighbour passes: the only loops over particle pairs.

Every pass is a gather over link cells (see ``neighbours``): particle i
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

Optional terms are arguments that are either an array/number or ``None``;
Numba compiles a separate specialisation for each combination and prunes
``if arg is not None`` branches at compile time, so a disabled term costs
nothing per pair.  2D is the case ``z is None``.

Pair counting: every ordered pair (i, j) with |r_ij| < 2h visited by a pass
counts once (``pairs[i]`` per particle).
"""
import math

import numpy as np

from . import density_diffusion, kernel, turbulence, viscosity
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


@jit_parallel
def continuity_gradient(x, y, z, u, v, w, rho, mass, cell, first, rlo, rhi, shift, h, sigma_d,
                        C_S, nu_t, rn, hb, nxw, nyw, nzw, div_t, volume_form, drho, pairs,
                        phase, diffusion, phase_c0, phase_rho0_over_c02, gravity,
                        neighbours, count, stride, reach2, visc_c, visc_fallback,
                        renormalise, layer, layer_h, layer_norm, gcx, gcy, gcz, divr, raw_div_t=None,
                        gmx=None, gmy=None, gmz=None):
    """drho/dt (9); grad v (16) -> nu_t (15) where ``nu_t`` is given, div_t where r_n < h_b
    and ``div_t`` is given.

    ``renormalise``: None, (16) as printed; True (``walls.gradient_correction:
    true``): within 2h of a wall the gradient is renormalised, G = g M^-1 with
    M = -sum_b V_b F_ab r_ab (x) r_ab, the moment the sum (16) delivers for a
    linear field v = G r (interior lattice: M = I), so it is exact for linear
    fields next to any wall and arrangement (Randles & Libersky 1996, Comput.
    Methods Appl. Mech. Eng. 139, 375-408; Bonet & Lok 1999, ibid. 180,
    97-115), before nu_t, div_t and the local viscous correction use it.  On
    the lattice's first row (r0/2, h = 1.3 r0) the sum alone gives about half
    of du/dy; the flat-wall tables of the pressure correction (``walls``,
    continuum integrals), tried first, fall short there because the discrete
    row sums differ from the continuum's (tests/test_turbulent_channel.py;
    docs/findings/turbulent_channel.md).  Particles farther than 2h from every
    wall keep (16) as printed.

    ``raw_div_t``: None, div_t from the gradient above (renormalised where
    ``renormalise``); True (``walls.divergence_correction: false``): div_t from
    the sum (16) as printed, while nu_t and the rest keep the renormalised
    gradient.  Why: in turbulent_channel with the renormalised div_t the bed's
    wall layer fills (the layer's normal velocity -r_n div_t walks particles
    towards the bed), with the printed one it holds.  A reading: M^-1's
    off-diagonal terms on a disordered layer carry the bed's shear du/dy into
    du/dx + dw/dz.  Not a remedy for the channel's profile: the mean density
    creeps up, and the absolute pressure on the symmetric pressure term then
    carries the shear between the rows (a plug flow).  Measured:
    docs/findings/turbulent_channel.md.

    ``layer``: None, or the array that receives, for each wall-layer particle,
    the fluid volume of the wall layer per unit wall area around it (m),
    L_a = sum_{b in layer} V_b w(|r_ab,t| / ``layer_h``) / ``layer_norm``,
    a kernel sum along the wall over the layer's particles (r_ab,t: the part
    of r_ab along the wall, from a's normal; w the shape of (12)), normalised
    by its value on the lattice, ``layer_norm`` = r0^(d-1) sum_k w(|k| r0 /
    ``layer_h``) over the (d-1)-dimensional lattice, so L_a = r0 on the
    initial lattice's one row (see ``boundaries.layer_kernel``); the wall
    stress per unit mass is then u*^2/L_a (``walls.wall_stress: layer``).

    ``visc_c``: None, or the array that receives each particle's local
    correction of the viscous sums (``viscosity.local_ratio``; the moments
    come from a second visit of the particle's neighbours, once its velocity
    gradient is known), ``visc_fallback`` where the neighbourhood is cut.

    ``neighbours``: None, or the neighbour list this pass records for the
    momentum pass (see ``momentum``): every candidate closer than
    sqrt(``reach2``) (2h, plus the skin where the positions move between the
    passes), in the order of the scan, at most ``stride`` per particle;
    ``count[i]`` gets the full number.

    ``diffusion``: None, or 2 delta h of the delta-SPH term (see
    ``density_diffusion``), applied between particles of the same phase with
    that phase's c0 and hydrostatic part rho_0/c0^2 (g . r_ab) (zeros in
    ``phase_rho0_over_c02``: no hydrostatic correction).

    ``gcx``: None, or the arrays ``gcx, gcy, gcz, divr`` that receive the fluid
    part of particle shifting's concentration gradient sum_b V_b grad_a W_ab
    and of div r = -sum_b V_b r_ab . grad_a W_ab (``shifting``), over the
    neighbours of every phase.  ``gmx``: None, or the arrays ``gmx, gmy, gmz``
    that receive, for every particle of a wall layer (r_n < h_b), the same
    gradient over the mirror images of its neighbours in the nearest wall
    (itself included): sum_b V_b F(|r_a - r_b*|) (r_a - r_b*), r_b* the image
    of b across the plane, r_a - r_b* = r_ab + (r_n,a + r_n,b - r_ab.n) n, for
    the neighbours whose nearest wall has the same normal n (a plane wall: the
    image of b is |r_a - r_b*| >= |r_ab| away, so the 2h loop holds every
    image within reach).  The fluid's and the images' sums together vanish
    on a lattice whose rows sit at r0/2 + k r0 (the images continue it),
    which the continuum support S does not do at h = 1.3-1.8 r0
    (``shifting``, region ``wall_layer``).

    ``volume_form`` None: (9) as printed, sum_b m_b (v_a - v_b).grad_a W_ab.
    ``volume_form`` True: rho_a sum_b (m_b/rho_b) (v_a - v_b).grad_a W_ab
    (Colagrossi & Landrini 2003), which two phases need: with m_b, an air
    particle next to water would see water masses 20-1000 times its own.
    """
    dim = 2 if z is None else 3
    coef = sigma_d / h ** (dim + 2)
    s2 = (kernel.SUPPORT * h) ** 2
    inv_h = 1.0 / h
    n = x.shape[0]
    inv_rho = np.empty(n)             # once per particle, not once per pair
    for i in prange(n):
        inv_rho[i] = 1.0 / rho[i]
    for i in prange(n):
        in_layer = False
        if div_t is not None:
            in_layer = rn[i] < hb
            div_t[i] = 0.0
        gradient = in_layer
        if nu_t is not None or visc_c is not None:
            gradient = True
        c = cell[i]
        xi = x[i]
        yi = y[i]
        ui = u[i]
        vi = v[i]
        zi = 0.0
        wi = 0.0
        if z is not None:
            zi = z[i]
            wi = w[i]
        g00 = g01 = g02 = g10 = g11 = g12 = g20 = g21 = g22 = 0.0
        m00 = m01 = m02 = m11 = m12 = m22 = 0.0
        near = False
        if renormalise is not None:
            near = rn[i] < kernel.SUPPORT * h
        lsum = 0.0
        cgx = cgy = cgz = cdiv = 0.0
        mirror = False
        if gmx is not None:
            mirror = rn[i] < hb
            gmx[i] = 0.0
            gmy[i] = 0.0
            if z is not None:
                gmz[i] = 0.0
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
                if neighbours is not None and r2 < reach2:
                    if listed < stride:
                        neighbours[i * stride + listed] = encode(j, r - first[c])
                    listed += 1
                if r2 >= s2:
                    continue
                npair += 1
                mF = mass[j] * coef * kernel.shape_derivative_over_q(math.sqrt(r2) * inv_h)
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
                    k = phase[i]
                    if phase[j] == k:
                        gr = gravity[0] * dx + gravity[1] * dy
                        if z is not None:
                            gr += gravity[2] * dz
                        drhoi += density_diffusion.diffusion_pair(diffusion * phase_c0[k], rhoi, rho[j], mF / rho[j],
                                                                  phase_rho0_over_c02[k], gr)
                if layer is not None:
                    if in_layer and rn[j] < hb:                            # wall-layer depth L_a
                        dn = dx * nxw[i] + dy * nyw[i]
                        if z is not None:
                            dn += dz * nzw[i]
                        qt = math.sqrt(max(r2 - dn * dn, 0.0)) / layer_h
                        if qt < kernel.SUPPORT:
                            lsum += mass[j] * inv_rho[j] * kernel.shape(qt)
                if gcx is not None:                                        # shifting: grad C, div r
                    VF = mF * inv_rho[j]
                    cgx += VF * dx
                    cgy += VF * dy
                    cgz += VF * dz
                    cdiv -= VF * r2
                if mirror:                                                 # the mirror images' gradient
                    same = nxw[i] * nxw[j] + nyw[i] * nyw[j]
                    dn = dx * nxw[i] + dy * nyw[i]
                    if z is not None:
                        same += nzw[i] * nzw[j]
                        dn += dz * nzw[i]
                    if same > 0.99:
                        sn = rn[i] + rn[j]
                        r2m = max(r2 - dn * dn, 0.0) + sn * sn
                        if r2m < s2:
                            VF = mass[j] * inv_rho[j] * coef * kernel.shape_derivative_over_q(math.sqrt(r2m) * inv_h)
                            lift = sn - dn                                 # r_a - r_b* = r_ab + lift n
                            cmx += VF * (dx + lift * nxw[i])
                            cmy += VF * (dy + lift * nyw[i])
                            if z is not None:
                                cmz += VF * (dz + lift * nzw[i])
                if not gradient:
                    continue
                F = mF * inv_rho[j]                                        # (16)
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
        if neighbours is not None:
            count[i] = listed
        if layer is not None:
            layer[i] = lsum / layer_norm
        if gcx is not None:
            gcx[i] = cgx
            gcy[i] = cgy
            if z is not None:
                gcz[i] = cgz
            divr[i] = cdiv
        if mirror:
            gmx[i] = cmx
            gmy[i] = cmy
            if z is not None:
                gmz[i] = cmz
        # the gradient the tangential divergence takes: the printed sum with raw_div_t, else G below
        # (assigned on every path, then again after G: Numba's prange reduction analysis fails on a
        # variable assigned only under a pruned branch, "unexpected cycle in lookup()")
        t00, t01, t02, t10, t11, t12, t20, t21, t22 = g00, g01, g02, g10, g11, g12, g20, g21, g22
        if near and gradient:               # G = g M^-1 (M symmetric)
            if z is None:
                m22 = 1.0
            c00 = m11 * m22 - m12 * m12
            c01 = m02 * m12 - m01 * m22
            c02 = m01 * m12 - m02 * m11
            det = m00 * c00 + m01 * c01 + m02 * c02
            if det > 1e-6:                  # a neighbourhood that spans the space
                c11 = m00 * m22 - m02 * m02
                c12 = m01 * m02 - m00 * m12
                c22 = m00 * m11 - m01 * m01
                inv = 1.0 / det
                i00, i01, i02, i11, i12, i22 = c00 * inv, c01 * inv, c02 * inv, c11 * inv, c12 * inv, c22 * inv
                g00, g01, g02 = (g00 * i00 + g01 * i01 + g02 * i02, g00 * i01 + g01 * i11 + g02 * i12,
                                 g00 * i02 + g01 * i12 + g02 * i22)
                g10, g11, g12 = (g10 * i00 + g11 * i01 + g12 * i02, g10 * i01 + g11 * i11 + g12 * i12,
                                 g10 * i02 + g11 * i12 + g12 * i22)
                g20, g21, g22 = (g20 * i00 + g21 * i01 + g22 * i02, g20 * i01 + g21 * i11 + g22 * i12,
                                 g20 * i02 + g21 * i12 + g22 * i22)
        if raw_div_t is None:
            t00, t01, t02, t10, t11, t12, t20, t21, t22 = g00, g01, g02, g10, g11, g12, g20, g21, g22
        if nu_t is not None:
            if z is None:
                S = turbulence.strain_rate_norm_2d(g00, g01, g10, g11)
            else:
                S = turbulence.strain_rate_norm_3d(g00, g01, g02, g10, g11, g12, g20, g21, g22)
            nu_t[i] = turbulence.smagorinsky_nu_t(C_S, h, S)
        if visc_c is not None:
            T, T_iso = _viscous_moments(i, xi, yi, zi, x, y, z, rho, mass, c, first, rlo, rhi, shift,
                                        neighbours, count, stride, h, coef, s2, inv_h,
                                        g00, g01, g02, g10, g11, g12, g20, g21, g22)
            visc_c[i] = viscosity.local_ratio(T, T_iso, dim, g00, g01, g02, g10, g11, g12, g20, g21, g22,
                                              visc_fallback)
        if in_layer:
            # tangential divergence = div v - n.(grad v).n
            n0 = nxw[i]
            n1 = nyw[i]
            if z is None:
                nGn = n0 * (t00 * n0 + t01 * n1) + n1 * (t10 * n0 + t11 * n1)
                div_t[i] = t00 + t11 - nGn
            else:
                n2 = nzw[i]
                nGn = (n0 * (t00 * n0 + t01 * n1 + t02 * n2) + n1 * (t10 * n0 + t11 * n1 + t12 * n2)
                       + n2 * (t20 * n0 + t21 * n1 + t22 * n2))
                div_t[i] = t00 + t11 + t22 - nGn


@jit
def _moment_pair(xi, yi, zi, j, r, x, y, z, shift, s2, rho, mass, h, coef, inv_h, eps,
                 g00, g01, g02, g10, g11, g12, g20, g21, g22):
    """Neighbour j's share of ``_viscous_moments`` (j seen through link-cell range r); 0 beyond 2h."""
    dx, dy, dz, r2 = pair_offset(xi, yi, zi, j, x, y, z, shift[r, 0], shift[r, 1], shift[r, 2])
    if r2 >= s2:
        return 0.0, 0.0
    wF = -mass[j] / rho[j] * coef * kernel.shape_derivative_over_q(math.sqrt(r2) * inv_h) / (
        h * math.sqrt(r2 + eps))
    rGr = dx * (g00 * dx + g01 * dy + g02 * dz) + dy * (g10 * dx + g11 * dy + g12 * dz) + \
        dz * (g20 * dx + g21 * dy + g22 * dz)
    return wF * rGr * rGr, wF * r2 * r2


@jit
def _viscous_moments(i, xi, yi, zi, x, y, z, rho, mass, c, first, rlo, rhi, shift, neighbours, count, stride,
                     h, coef, s2, inv_h, g00, g01, g02, g10, g11, g12, g20, g21, g22):
    """The sums of ``viscosity.local_ratio`` over particle i's neighbours (its list, else its cells):
    (sum_b V_b (-F) (r.G.r)^2 / (h s), sum_b V_b (-F) r^4 / (h s)), s = sqrt(r^2 + 0.01 h^2).
    The particle itself adds nothing (r = 0)."""
    T = 0.0
    T_iso = 0.0
    eps = viscosity.REGULARISER * h * h
    if neighbours is not None and count[i] <= stride:
        for m in range(count[i]):
            j, rr = decode(neighbours[i * stride + m])
            a, b = _moment_pair(xi, yi, zi, j, first[c] + rr, x, y, z, shift, s2, rho, mass, h, coef, inv_h, eps,
                                g00, g01, g02, g10, g11, g12, g20, g21, g22)
            T += a
            T_iso += b
        return T, T_iso
    for r in range(first[c], first[c + 1]):
        for j in range(rlo[r], rhi[r]):
            a, b = _moment_pair(xi, yi, zi, j, r, x, y, z, shift, s2, rho, mass, h, coef, inv_h, eps,
                                g00, g01, g02, g10, g11, g12, g20, g21, g22)
            T += a
            T_iso += b
    return T, T_iso


# ``interface_form`` codes of the pressure term (None: (8) as printed)
INTERFACE, DIFFERENCE = 1, 2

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
def _momentum_pair(ui, vi, wi, rhoi, pi, pi_rho2, mui, j, u, v, w, rho, p, p_rho2, mass, mu_eff,
                   dx, dy, dz, r2, coef, inv_h, h, C_mu, av_alpha, c_ab, interface_form):
    """One pair of (8): (the factor of r_ab in a_a, the pressure part of it)."""
    F = coef * kernel.shape_derivative_over_q(math.sqrt(r2) * inv_h)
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
        else:
            pp = (pi + p[j]) * pi_rho2 * p_rho2[j]            # Colagrossi & Landrini (2003)
    else:
        pp = pi_rho2 + p_rho2[j]                               # (8)
    return -mj * (pp + Pi) * F, -mj * pp * F                   # (8)


@jit_parallel
def momentum(x, y, z, u, v, w, rho, p, mass, mu_eff, cell, first, rlo, rhi, shift,
             h, sigma_d, C_mu, av_alpha, c_ab, ax, ay, az, apx, apy, apz, pairs, interface_form,
             neighbours, count, stride):
    """(8) without body forces: ax, ay, (az) for every particle.

    ``neighbours``: None (scan the link cells), or the list the continuity
    pass recorded at these cells: a particle whose list fits in ``stride``
    visits its listed candidates only, in the order of the scan, the others
    scan.  (With fastmath's reassociation the compiled list and scan loops
    may still round their sums differently: the list run differs from the
    scan run at round-off, ~1e-16 relative per step.)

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

    ``apx, apy, apz``: None, or arrays that receive the pressure part of the
    acceleration alone (the wall treatment corrects it near walls).

    ``av_alpha``: None, or the alpha of Monaghan's artificial viscosity with
    ``c_ab`` the sound speed it uses.
    """
    dim = 2 if z is None else 3
    coef = sigma_d / h ** (dim + 2)
    s2 = (kernel.SUPPORT * h) ** 2
    inv_h = 1.0 / h
    n = x.shape[0]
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
        ui = u[i]
        vi = v[i]
        zi = 0.0
        wi = 0.0
        if z is not None:
            zi = z[i]
            wi = w[i]
        rhoi = rho[i]
        pi_rho2 = p_rho2[i]
        pi = p[i]
        mui = mu_eff[i]
        accx = 0.0
        accy = 0.0
        accz = 0.0
        pax = 0.0
        pay = 0.0
        paz = 0.0
        npair = 0
        use_list = False
        if neighbours is not None:
            use_list = count[i] <= stride
        if use_list:
            for m in range(count[i]):
                j, rr = decode(neighbours[i * stride + m])
                r = first[c] + rr
                dx, dy, dz, r2 = pair_offset(xi, yi, zi, j, x, y, z, shift[r, 0], shift[r, 1], shift[r, 2])
                if r2 >= s2:
                    continue
                npair += 1
                fac, fp = _momentum_pair(ui, vi, wi, rhoi, pi, pi_rho2, mui, j, u, v, w, rho, p, p_rho2, mass,
                                         mu_eff, dx, dy, dz, r2, coef, inv_h, h, C_mu, av_alpha, c_ab,
                                         interface_form)
                accx += fac * dx
                accy += fac * dy
                pax += fp * dx
                pay += fp * dy
                if z is not None:
                    accz += fac * dz
                    paz += fp * dz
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
                    fac, fp = _momentum_pair(ui, vi, wi, rhoi, pi, pi_rho2, mui, j, u, v, w, rho, p, p_rho2,
                                             mass, mu_eff, dx, dy, dz, r2, coef, inv_h, h, C_mu, av_alpha,
                                             c_ab, interface_form)
                    accx += fac * dx
                    accy += fac * dy
                    pax += fp * dx
                    pay += fp * dy
                    if z is not None:
                        accz += fac * dz
                        paz += fp * dz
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
