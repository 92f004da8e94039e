"""Particle shifting (``physics.shifting``): a stability option, off by default (the paper has none).

Fickian shifting (Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231,
1499-1523) moves every particle a little down the gradient of the particle
concentration C, so that particles relax towards a uniform arrangement
instead of clumping or opening voids.  With the diffusion coefficient of
Skillen, Lind, Stansby & Rogers (2013, Comput. Methods Appl. Mech. Eng. 265,
163-173), D = A h |v_a| dt (as DualSPHysics applies it to weakly
compressible SPH), the shift over a step is

    dr_a = -A h |v_a| dt grad C_a,    grad C_a = sum_b V_b grad_a W_ab - S_a,

V_b = m_b/rho_b over every neighbour of any phase (a water-air interface is
not a concentration jump: both phases fill the space), S_a the walls'
support (``walls``: the integral of grad W beyond the wall), so that a
lattice next to a wall sees no gradient and a particle too close to a wall
is moved away from it.  A = 2 by default (``COEFFICIENT``), the value of
Skillen et al. (2013), who found 1-6 to work, and DualSPHysics' default.
The shift is capped at ``MAX_FRACTION`` r0 (0.1, DualSPHysics' recommended
maximum), so the link cells' skin still bounds how far a pair closes.

Only positions move: velocity and density are those of the particle before
its shift (no Taylor correction of the fields, as in DualSPHysics's
``Shifting``), mass is untouched, so the mass ledger stays exact.  Buffer
particles of the open boundaries are held and not shifted.  The gradient
is the continuity pass's (``forces.continuity_gradient``, at the positions
of that pass), the shift is applied at the end of the step.

Free surfaces (``surface_threshold``).  At a free surface grad C points into
the fluid only because the kernel is cut; shifting along it would push the
surface particles out.  With a threshold, particles whose div r = -sum_b
V_b r_ab . grad_a W_ab (dim inside the fluid, about half of it at a free
surface, walls' deficit psi_n + (dim - 1) psi_t added back) is below it do
not move and those between it and dim move by the fraction (div r -
threshold)/(dim - threshold) (DualSPHysics' ``ShiftTFS``: 1.5 in 2D, 2.75 in
3D suggested there).  Without it (null) every particle moves: for scenes
without a free surface (walls, lids, two phases filling the domain).

``phases``: the phases that move (default: all).  Mokos, Rogers, Stansby &
Dominguez (2015, Comput. Phys. Commun. 196, 304-316) shift the air of their
water-air runs to keep it from forming voids and clumps at high density
ratios.

``region``: ``all`` (the default) shifts every particle as above;
``wall_layer`` only the particles of a wall layer (r_n < h_b, ``boundaries``:
``wall_layer`` and ``free_slip``), and against the fluid's mirror images in
the nearest wall instead of the support S (``forces.continuity_gradient``,
``gmx``).  In the layer the normal velocity is kinematic, v_n = -r_n div_t,
and the normal pressure force is dropped, so nothing restores the
arrangement across it: d ln r_n / dt = -div_t is a random walk in ln r_n
that nothing bounds below, and the particles pile up against the wall
(turbulent_channel; docs/findings/turbulent_channel.md).
The shift is the restoring term the dropped pressure force would have been.
The images, not S: on the lattice the fluid and its images give grad C = 0
exactly (the images continue the rows), where the continuum S leaves a
residual: in 3D a particle lowered towards the wall is pushed back up only
from below ~0.4 r0 (h = 1.3 r0), ~0.25 r0 (1.5), ~0.1 r0 (1.8), and further
down above that, so the rows settle there, not at r0/2 (at h = 1.8 r0 it
drove the lid's particles into the lid); with the images a particle lowered
anywhere in (0, r0/2) is pushed back up.  Shifting along the normal alone
sorted the layer into one sharp row at 0.62 r0 with a void above it (the
tangential disorder turned into normal motion); in all directions it does
not.  This use of Lind et
al.'s shift as the wall layer's bound is ours, not the paper's nor the
literature's; its measured effect is in docs/findings/turbulent_channel.md.

What it did elsewhere (tests/test_shifting.py for the behaviour): it keeps
the stepped spillway with real air running (docs/findings/stepped_spillway.md);
in the turbulent channel it moves the particles and leaves their densities,
so the continuity density drifts from the arrangement's, and its scenes
leave it off (docs/findings/turbulent_channel.md).
"""
import math
from collections import namedtuple

from . import kernel, particles, walls
from .jit import jit, jit_parallel, prange
from .particles import component

COEFFICIENT = 2.0     # A of D = A h |v| dt: Skillen et al. (2013); DualSPHysics' default
MAX_FRACTION = 0.1    # largest shift per step / r0: DualSPHysics' recommended maximum
REGIONS = ("all", "wall_layer")   # ``region``: see the module's docstring


# The continuity pass's groups (``forces.continuity_gradient``; None when off): the fluid
# part of grad C and div r (written), and grad C over the wall layer's mirror images
# (written) with the wall geometry it needs.
Concentration = namedtuple("Concentration", "gx gy gz divr")
Mirror = namedtuple("Mirror", "gx gy gz rn nxw nyw nzw hb")


def concentration_group(gcx, P):
    """``Concentration`` of the particle arrays, None without shifting (``gcx`` = ``P.gcx`` None)."""
    if gcx is None:
        return None
    return Concentration(gcx, P.gcy, P.gcz, P.divr)


def mirror_group(gmx, P, C):
    """``Mirror``, None unless ``region: wall_layer`` (``gmx`` = ``P.gmx`` None)."""
    if gmx is None:
        return None
    return Mirror(gmx, P.gmy, P.gmz, P.rn, P.nxw, P.nyw, P.nzw, C.hb)


@jit
def store(S, z, i, gx, gy, gz, divr):
    """Particle i's sums of the continuity pass: sum_b V_b grad_a W_ab and
    div r = -sum_b V_b r_ab . grad_a W_ab, over the neighbours of every phase."""
    S.gx[i] = gx
    S.gy[i] = gy
    if z is not None:
        S.gz[i] = gz
    S.divr[i] = divr


@jit
def store_mirror(M, z, i, gx, gy, gz):
    """Particle i's gradient over the mirror images (0 outside the wall layer)."""
    M.gx[i] = gx
    M.gy[i] = gy
    if z is not None:
        M.gz[i] = gz


@jit
def mirror_pair(M, i, j, dx, dy, dz, r2, V_b, coef, inv_h, s2, kind):
    """Neighbour j's share of wall-layer particle i's gradient over the mirror images of its
    neighbours in the nearest wall (itself included): V_b F(|r_a - r_b*|) (r_a - r_b*), r_b*
    the image of b across the plane, r_a - r_b* = r_ab + (r_n,a + r_n,b - r_ab.n) n, for the
    neighbours whose nearest wall has the same normal n (a plane wall: the image of b is
    |r_a - r_b*| >= |r_ab| away, so the 2h loop holds every image within reach).  The fluid's
    and the images' sums together vanish on a lattice whose rows sit at r0/2 + k r0 (the
    images continue it), which the continuum support S does not do at h = 1.3-1.8 r0
    (``region: wall_layer``).  (dx, dy, dz) = r_ab, dz = 0 in 2D; ``coef`` the kernel
    gradient's factor, ``s2`` = (2h)^2, ``kind`` the kernel's code."""
    nx, ny, nz = M.nxw[i], M.nyw[i], component(M.nzw, i)
    same = nx * M.nxw[j] + ny * M.nyw[j] + nz * component(M.nzw, j)
    if not same > 0.99:
        return 0.0, 0.0, 0.0
    dn = dx * nx + dy * ny + dz * nz
    sn = M.rn[i] + M.rn[j]
    r2m = max(r2 - dn * dn, 0.0) + sn * sn
    if not r2m < s2:
        return 0.0, 0.0, 0.0
    VF = V_b * coef * kernel.shape_derivative_over_q(math.sqrt(r2m) * inv_h, kind)
    lift = sn - dn                                 # r_a - r_b* = r_ab + lift n
    return VF * (dx + lift * nx), VF * (dy + lift * ny), VF * (dz + lift * nz)


@jit
def shift(coefficient, P, z, C, W, dt):
    """Apply dr_a to every particle that moves; ``coefficient`` (``C.shift_coefficient``, A h)
    None: shifting off.

    From ``C``: ``shift_largest`` the cap on |dr|; ``shift_threshold`` None or the div r
    below which a particle is at a free surface; ``shift_moving`` one flag per phase;
    ``shift_layer`` None: everywhere (``region: all``), else the wall layer's thickness
    h_b: only particles with r_n < h_b move, down the gradient of the fluid and its mirror
    images ``P.gmx, P.gmy, P.gmz`` in place of the support (``region: wall_layer``).
    ``P.sx`` None: no walls; ``P.kind`` None: no open boundaries.
    """
    if coefficient is not None:
        _shift(P, z, C, W, P.kind, P.sx, C.shift_threshold, C.shift_layer, coefficient, dt)


@jit_parallel
def _shift(P, z, C, W, kind, sx, threshold, layer, coefficient, dt):
    dim = 2 if z is None else 3
    # the arrays one per statement, none unpacked from a tuple: see ``walls.geometry``
    x = P.x
    y = P.y
    u = P.u
    v = P.v
    w = P.w
    phase = P.phase
    rn = P.rn
    gcx = P.gcx
    gcy = P.gcy
    gcz = P.gcz
    gmx = P.gmx
    gmy = P.gmy
    gmz = P.gmz
    sy = P.sy
    sz = P.sz
    divr = P.divr
    moving = C.shift_moving
    largest = C.shift_largest
    h = C.h
    psi_n = W.psi_n
    psi_t = W.psi_t
    for i in prange(x.shape[0]):
        if not moving[phase[i]]:
            continue
        if kind is not None and kind[i] != particles.FLUID:
            continue
        if layer is not None and not rn[i] < layer:
            continue
        gx = gcx[i]
        gy = gcy[i]
        gz = 0.0
        speed2 = u[i] * u[i] + v[i] * v[i]
        if z is not None:
            gz = gcz[i]
            speed2 += w[i] * w[i]
        if layer is not None:                  # the fluid's grad C plus its mirror images'
            gx += gmx[i]
            gy += gmy[i]
            if z is not None:
                gz += gmz[i]
        elif sx is not None:
            gx -= sx[i]
            gy -= sy[i]
            if z is not None:
                gz -= sz[i]
        scale = coefficient * math.sqrt(speed2) * dt
        if threshold is not None:
            d = divr[i]
            if sx is not None:
                q = rn[i] / h
                d += walls.lookup(q, psi_n) + (dim - 1) * walls.lookup(q, psi_t)
            if d < threshold:
                continue
            if d < dim:
                scale *= (d - threshold) / (dim - threshold)
        dx = -scale * gx
        dy = -scale * gy
        dz = -scale * gz
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        if length > largest:
            f = largest / length
            dx *= f
            dy *= f
            dz *= f
        x[i] += dx
        y[i] += dy
        if z is not None:
            z[i] += dz
