"""Walls as geometry: every particle's distance r_n and normal to the nearest wall.

The method keeps walls as shapes, not layers of dummy particles
(section 2.3).  Three primitives, packed into plain arrays for the kernels:

- ``segment`` [x0, y0, x1, y1]: a wall line in the x-y plane (extruded along
  z in 3D), fluid on its *left* (walk from (x0, y0) to (x1, y1)); a tank is
  a counter-clockwise polyline, a stepped chute a sequence of segments;
- ``plane`` [px, py, pz, nx, ny, nz]: an infinite wall through p with unit
  normal n pointing into the fluid;
- ``box`` [lox, loy, loz, hix, hiy, hiz]: a solid axis-aligned obstacle,
  fluid outside.

Signed distance < 0 means a particle is inside a wall (a blow-up check).

Pressure support.  Without wall particles the kernel sums of (8) and (9)
are truncated at a wall.  ``support`` returns, per particle, the vector
S = sum over walls of phi(d) n, with

    phi(d) = integral over the wall plane at distance d of W  dA,

which by the divergence theorem equals -n . integral of grad_a W over the
half-space beyond the wall.  The boundary treatment adds the missing part of
(8) and (9) with the particle's own pressure and zero wall velocity (a
mirror-state approximation, as in the semi-analytical walls of Kulasegaram
et al. 2004 and Ferrand et al. 2013).  Only walls whose foot point lies
inside the primitive (not at an end or edge) contribute, so collinear
joints are not counted twice; corners are approximated by the sum of their
two faces.

Corners (``walls.corners``).  ``faces`` (the default, as first written):
each face whose foot point lies on it adds the whole plane's phi(d) n, so a
concave corner counts the quadrant behind it twice and a convex corner's
wedge (the region whose nearest wall point is an edge or a segment's end)
none; a particle in that wedge takes the radial normal from the edge and is
in the wall layer like one over a face.  ``exact``: the support is the
divergence theorem applied face by face,

    S = sum over faces f of n_f * integral over the finite face f of W dA,

exact for any closed polyline and for a 2D box (3D boxes keep the whole
planes' phi(d): a face there is a rectangle, whose table would be 3D), from
``strip_table``; and a particle whose nearest wall point is a convex edge
(a box's edge, a segment's free end) is in no wall layer: r_n and the normal
are those of the nearest face whose foot point lies on it (infinity if none
within reach), so neither the kinematic normal velocity nor the wall law nor
the gradient-deficit correction acts there.  The wall-layer model's
v_n(r_n) = -r_n div_t integrates continuity from v_n = 0 on a face below the
particle; past a sharp edge there is no face below it, and imposing it with
the radial normal turns the flow round the edge instead of letting it
separate.  In dam_break_obstacle (validation/benchmarks/dam_break_obstacle_jet.py) the
jet ran along the obstacle's top and down its back with ``faces`` and
separates as interFoam's with ``exact``; of its two parts the wall layer is
what matters (docs/findings/dam_break_obstacle.md).  ``faces`` stays the default because
``exact`` also changes the support at concave corners (the dam-break tank's),
so every walled scene's numbers move; the obstacle scenes set ``exact``.
Overlapping walls (a box sunk into the floor) count their overlap twice in
either mode.

Gradient deficit.  The mirror state above restores a constant pressure; a
pressure *gradient* near a wall is still seen only through the fluid side
of the kernel.  For a flat wall at distance d the truncated sums deliver
(1 - psi_n(d)) of the normal and (1 - psi_t(d)) of the tangential gradient,

    psi_n(d) = integral beyond the wall of (-w'(s)/s) dx_n^2 dV,
    psi_t(d) = integral beyond the wall of (-w'(s)/s) dx_t^2 dV

(both 1/2 at d = 0, 0 at d >= 2h; ``gradient_deficit_tables``).  Without
this, the first row of water along a vertical wall feels only part of the
hydrostatic gradient and sinks, and a tank at rest circulates
(docs/findings/dam_break.md).  ``boundaries.wall_forces`` divides the pressure
acceleration's components by these factors near walls, which makes the
pressure gradient exact for linear pressure fields next to a flat wall.
"""
from __future__ import annotations

import functools
import math
from collections import namedtuple

import numpy as np

from . import kernel
from .jit import jit, jit_parallel, prange

TABLE_POINTS = 401


@functools.lru_cache(maxsize=None)
def support_table(dim: int, kind: int) -> np.ndarray:
    """phi_hat(delta) for delta = d/h on [0, 2] (TABLE_POINTS values), h = 1, kernel ``kind``.

    phi(d) = phi_hat(d/h) / h.  2D: sigma int w(sqrt(delta^2 + t^2)) dt;
    3D: sigma int 2 pi t w(sqrt(delta^2 + t^2)) dt.
    """
    deltas = np.linspace(0.0, kernel.SUPPORT, TABLE_POINTS)
    t = np.linspace(0.0, kernel.SUPPORT, 4001)
    sig = kernel.sigma(dim, kind)
    w = kernel.shape_on(np.sqrt(deltas[:, None] ** 2 + t**2), kind)
    integrand = 2.0 * w if dim == 2 else 2.0 * math.pi * t * w
    return sig * np.trapezoid(integrand, t, axis=1)


STRIP_POINTS = 201
# two segment ends closer than this (relative, plus h) are one vertex for the signed distance
VERTEX_TOLERANCE = 1e-9
CORNERS = {"faces": 0, "exact": 1}


@functools.lru_cache(maxsize=None)
def strip_table(dim: int, kind: int) -> np.ndarray:
    """C(delta, tau) on [0, 2] x [0, 2] (STRIP_POINTS each), h = 1: the integral of W over the
    part 0 <= t <= tau of a wall line (2D) or of a strip infinite along z (3D) at distance delta.

    2D: sigma int_0^tau w(sqrt(delta^2 + t^2)) dt; 3D: sigma int_0^tau int w(sqrt(delta^2 + t^2
    + z^2)) dz dt.  2 C(delta, 2) = phi_hat(delta) of ``support_table``; a face from t0 to t1
    along itself gives (sign(t1) C(delta, |t1|) - sign(t0) C(delta, |t0|)) / h.
    """
    sig = kernel.sigma(dim, kind)
    grid = np.linspace(0.0, kernel.SUPPORT, STRIP_POINTS)
    t = np.linspace(0.0, kernel.SUPPORT, 4001)
    D, T = np.meshgrid(grid, t, indexing="ij")
    rho = np.sqrt(D**2 + T**2)
    if dim == 2:
        inner = kernel.shape_on(rho, kind)
    else:  # the line integral across z at in-plane distance rho, tabulated in rho
        r = np.linspace(0.0, kernel.SUPPORT, 2001)
        z = np.linspace(-kernel.SUPPORT, kernel.SUPPORT, 2001)
        line = np.trapezoid(kernel.shape_on(np.sqrt(r[:, None] ** 2 + z**2), kind), z, axis=1)
        inner = np.interp(rho, r, line, right=0.0)
    dt = t[1] - t[0]
    cumulative = np.concatenate([np.zeros((len(grid), 1)),
                                 np.cumsum(0.5 * (inner[:, 1:] + inner[:, :-1]) * dt, axis=1)], axis=1)
    index = np.rint(grid / dt).astype(int)
    return np.ascontiguousarray(sig * cumulative[:, index])


@functools.lru_cache(maxsize=None)
def gradient_deficit_tables(dim: int, kind: int) -> tuple[np.ndarray, np.ndarray]:
    """(psi_n, psi_t) for delta = d/h on [0, 2] (TABLE_POINTS values), kernel ``kind``; dimensionless."""
    deltas = np.linspace(0.0, kernel.SUPPORT, TABLE_POINTS)
    sig = kernel.sigma(dim, kind)
    depth = np.linspace(0.0, kernel.SUPPORT, 801)           # distance from the particle along -n
    if dim == 2:
        t = np.linspace(-kernel.SUPPORT, kernel.SUPPORT, 1601)
        X, T = np.meshgrid(depth, t, indexing="ij")
        weight = np.ones_like(X)
        tang2 = T**2
    else:
        t = np.linspace(0.0, kernel.SUPPORT, 801)              # radius about the normal axis
        X, T = np.meshgrid(depth, t, indexing="ij")
        weight = 2.0 * np.pi * T
        tang2 = 0.5 * T**2                                     # one tangential component, averaged over the angle
    S = np.sqrt(X**2 + T**2)
    dw = kernel.shape_derivative_on(S, kind)
    g = np.where(S > 0, -sig * dw / np.where(S > 0, S, 1.0), 0.0) * weight
    inner_n = np.trapezoid(g * X**2, t, axis=1)
    inner_t = np.trapezoid(g * tang2, t, axis=1)
    psi_n = np.array([np.trapezoid(np.where(depth >= d, inner_n, 0.0), depth) for d in deltas])
    psi_t = np.array([np.trapezoid(np.where(depth >= d, inner_t, 0.0), depth) for d in deltas])
    return psi_n, psi_t


def pack(walls: list[dict], dim: int):
    """Scene wall entries -> (segments (n,4), planes (n,6), boxes (n,6)) arrays."""
    segs, planes, boxes = [], [], []
    for w in walls:
        kind = w["type"]
        if kind == "segment":
            segs.append([*w["start"], *w["end"]])
        elif kind == "polyline":
            pts = w["points"]
            segs.extend([*pts[k], *pts[k + 1]] for k in range(len(pts) - 1))
        elif kind == "plane":
            p = np.zeros(3)
            n = np.zeros(3)
            p[:dim] = w["point"]
            n[:dim] = w["normal"]
            planes.append([*p, *(n / np.linalg.norm(n))])
        elif kind == "box":
            lo = np.full(3, -np.inf)
            hi = np.full(3, np.inf)
            lo[:dim] = w["lo"]
            hi[:dim] = w["hi"]
            boxes.append([*lo, *hi])
        else:  # the scene schema rejects other types first
            raise ValueError(f"unknown wall type {kind!r}; allowed: segment, polyline, plane, box")
    as_array = lambda rows, width: np.array(rows, float).reshape(-1, width)
    return as_array(segs, 4), as_array(planes, 6), as_array(boxes, 6)


# The walls of a scene, one group for the Numba layer: the packed primitives,
# the support and gradient-deficit tables, whether there is any wall, and the
# moving boxes (their positions at t = 0 and motions, see ``move_boxes``).
# ``strip``: ``strip_table``, ``corners``: the ``CORNERS`` code of ``walls.corners``.
# ``slip``: the planes marked ``treatment: free_slip`` (rows as in ``planes``), or None when
# there are none: under ``walls.treatment: wall_layer`` they get no wall shear (``boundaries``).
# ``put_backs``: one counter, the particles ``put_back`` moved out of a wall in the run (run.json).
Walls = namedtuple("Walls", "segments planes boxes table psi_n psi_t any boxes0 box_motion strip corners slip "
                   "put_backs")
MOTION_COLUMNS = 7  # box index, velocity (3), start, ramp, stop
# What ``geometry`` writes per particle: the wall layer's distance and normal, the pressure
# support S, the signed distance to the nearest wall point (z-components None in 2D).
Geometry = namedtuple("Geometry", "rn nx ny nz sx sy sz signed")


def walls_group(walls: list[dict], dim: int, corners: str = "faces", kind: int = kernel.CUBIC_SPLINE) -> Walls:
    """Scene wall entries -> the ``Walls`` group the integrators take; ``corners``: ``walls.corners``,
    ``kind`` the kernel's code (the tables integrate it)."""
    if corners not in CORNERS:
        raise ValueError(f"corners must be one of {', '.join(CORNERS)}, got {corners!r}")
    segments, planes, boxes = pack(walls, dim)
    psi_n, psi_t = gradient_deficit_tables(dim, kind)
    motion = []
    for k, w in enumerate(b for b in walls if b["type"] == "box"):
        if "motion" in w:
            m = w["motion"]
            v = np.zeros(3)
            v[:dim] = m["velocity"]
            motion.append([k, *v, m.get("start", 0.0), m.get("ramp", 0.0), m.get("stop", np.inf)])
    slip = [row for row, w in zip(planes, (w for w in walls if w["type"] == "plane"))
            if w.get("treatment") == "free_slip"]
    return Walls(segments, planes, boxes, support_table(dim, kind), psi_n, psi_t,
                 bool(segments.size + planes.size + boxes.size), boxes.copy(),
                 np.array(motion, float).reshape(-1, MOTION_COLUMNS), strip_table(dim, kind), CORNERS[corners],
                 np.array(slip, float).reshape(-1, 6) if slip else None, np.zeros(1, np.int64))


@jit
def displacement(t, start, ramp, stop):
    """Distance in units of the speed V travelled by time t: at rest before ``start``,
    constant acceleration V/ramp for ``ramp`` seconds, then V, until ``stop``."""
    tau = min(t, stop) - start
    if tau <= 0.0:
        return 0.0
    if tau < ramp:
        return 0.5 * tau * tau / ramp
    return tau - 0.5 * ramp


@jit
def move_boxes(boxes, boxes0, motion, t):
    """Place every moving box where its motion has taken it at time t.

    Moving walls as geometry: a box's position is a function of time, so a
    resumed run finds it where an uninterrupted one had it.  The wall terms
    (``boundaries``) treat a wall as at rest: right for faces moving along
    themselves (the sides of a lifted gate, where v_wall.n = 0 in the
    continuity and normal-velocity conditions); the wall law then brakes the
    tangential velocity against the face at rest instead of the moving one,
    and a face moving along its normal (the bottom of a lifted gate, moving
    away from the water under it) is seen at its position but not its speed.
    """
    for m in range(motion.shape[0]):
        k = int(motion[m, 0])
        s = displacement(t, motion[m, 4], motion[m, 5], motion[m, 6])
        for a in range(3):
            boxes[k, a] = boxes0[k, a] + s * motion[m, 1 + a]
            boxes[k, 3 + a] = boxes0[k, 3 + a] + s * motion[m, 1 + a]


@jit
def lookup(q, table):
    """Linear interpolation of a table on q in [0, 2]; 0 outside."""
    if q >= kernel.SUPPORT or q < 0.0:
        return 0.0
    s = q / kernel.SUPPORT * (table.shape[0] - 1)
    k = int(s)
    f = s - k
    return (1.0 - f) * table[k] + f * table[k + 1]


@jit
def _phi(d, h, table):
    """phi(d) = phi_hat(d/h)/h."""
    return lookup(d / h, table) / h


@jit
def _cumulative(delta, tau, strip):
    """sign(tau) C(delta, |tau|) of ``strip_table`` by bilinear interpolation (delta < 2)."""
    n = strip.shape[0] - 1
    a = min(abs(tau), kernel.SUPPORT)
    fd = delta / kernel.SUPPORT * n
    kd = min(int(fd), n - 1)
    ft = a / kernel.SUPPORT * n
    kt = min(int(ft), n - 1)
    fd -= kd
    ft -= kt
    c = ((1.0 - fd) * ((1.0 - ft) * strip[kd, kt] + ft * strip[kd, kt + 1])
         + fd * ((1.0 - ft) * strip[kd + 1, kt] + ft * strip[kd + 1, kt + 1]))
    return c if tau >= 0.0 else -c


@jit
def face_support(d, t0, t1, h, strip):
    """The integral of W over a face at distance d whose ends lie at t0 < t1 along it from the
    particle's foot point (m); 1/m, as ``_phi`` (which is the face from -inf to inf)."""
    delta = d / h
    if delta >= kernel.SUPPORT:
        return 0.0
    return (_cumulative(delta, t1 / h, strip) - _cumulative(delta, t0 / h, strip)) / h


@jit
def segment_frame(segments, k, px, py):
    """The point (px, py) against segment k (fluid on its left): the projection's parameter
    t_raw along it (0..1 on it), the offset (qx, qy) from its nearest point and that distance,
    its length, its unit normal (lnx, lny) into the fluid, and the signed distance ``side``
    from its line."""
    x0 = segments[k, 0]
    y0 = segments[k, 1]
    dx = segments[k, 2] - x0
    dy = segments[k, 3] - y0
    L2 = dx * dx + dy * dy
    t_raw = ((px - x0) * dx + (py - y0) * dy) / L2
    t = min(max(t_raw, 0.0), 1.0)
    qx = px - (x0 + t * dx)
    qy = py - (y0 + t * dy)
    L = math.sqrt(L2)
    lnx = -dy / L
    lny = dx / L
    return t_raw, qx, qy, math.sqrt(qx * qx + qy * qy), L, lnx, lny, (px - x0) * lnx + (py - y0) * lny


@jit_parallel
def geometry(x, y, z, W, h, out):
    """Distance, normal (into the fluid), signed distance and pressure support S per particle
    of the walls ``W`` (``Walls``), into ``out`` (``Geometry``; z-components None in 2D).

    ``W.corners``: ``CORNERS`` code (see the module's docstring).  ``out.rn`` and the normal are
    those of the wall layer; ``out.signed`` is the distance to the nearest wall point, negative
    inside.
    """
    segments = W.segments
    planes = W.planes
    boxes = W.boxes
    table = W.table
    strip = W.strip
    # one attribute per statement, never unpacked from a tuple: Numba's parfor alias analysis
    # does not follow arrays through a tuple, takes the loop's writes for dead and drops the loop
    rn = out.rn
    nx = out.nx
    ny = out.ny
    nz = out.nz
    sx = out.sx
    sy = out.sy
    sz = out.sz
    signed = out.signed
    exact = W.corners == 1
    for i in prange(x.shape[0]):
        px = x[i]
        py = y[i]
        pz = 0.0
        if z is not None:
            pz = z[i]
        best = np.inf       # the wall layer's wall
        nearest = np.inf    # the nearest wall point, for the signed distance
        vnx = 0.0           # the unit normal of the segment it lies on (for a vertex shared by two)
        vny = 0.0
        at_end = False      # whether it is a segment's end
        bnx = 0.0
        bny = 0.0
        bnz = 0.0
        bsigned = np.inf
        accx = 0.0
        accy = 0.0
        accz = 0.0
        for k in range(segments.shape[0]):
            t_raw, qx, qy, dist, L, lnx, lny, side = segment_frame(segments, k, px, py)
            interior = 0.0 < t_raw < 1.0
            if exact:
                if dist < kernel.SUPPORT * h:
                    c = face_support(abs(side), -t_raw * L, (1.0 - t_raw) * L, h, strip)
                    accx += c * lnx
                    accy += c * lny
            elif interior and side >= 0.0:
                phi = _phi(side, h, table)
                accx += phi * lnx
                accy += phi * lny
            end = not interior and dist > 0.0
            if (end or at_end) and abs(dist - nearest) <= VERTEX_TOLERANCE * (dist + h):
                # the vertex the nearest segment ends at, reached again from its neighbour (at its
                # end, or within round-off of it): each
                # segment's own side is wrong in the wedge beyond one of them (a point level with a
                # step edge, right of the riser, read 0.024 m inside the tread's extension); the
                # sum of the two unit normals decides (the angle-weighted pseudo-normal of
                # Baerentzen & Aanaes 2005, IEEE TVCG 11(3), whose two weights are equal in 2D)
                if qx * (vnx + lnx) + qy * (vny + lny) >= 0.0:
                    bsigned = dist if dist < nearest else nearest
                else:
                    bsigned = -(dist if dist < nearest else nearest)
                nearest = min(nearest, dist)
                at_end = True
            elif dist < nearest:
                nearest = dist
                bsigned = dist if side >= 0.0 else -dist
                vnx, vny, at_end = lnx, lny, end
            edge = not interior and dist > 0.0   # past the segment's end: a convex corner or a free end
            if dist < best and not (exact and edge):
                best = dist
                if interior or dist == 0.0:
                    bnx, bny = lnx, lny
                else:
                    sgn = 1.0 if side >= 0.0 else -1.0
                    bnx, bny = sgn * qx / dist, sgn * qy / dist
                bnz = 0.0
        for k in range(planes.shape[0]):
            d = (px - planes[k, 0]) * planes[k, 3] + (py - planes[k, 1]) * planes[k, 4]
            if z is not None:
                d += (pz - planes[k, 2]) * planes[k, 5]
            if d >= 0.0:
                phi = _phi(d, h, table)
                accx += phi * planes[k, 3]
                accy += phi * planes[k, 4]
                accz += phi * planes[k, 5]
            if abs(d) < nearest:
                nearest = abs(d)
                bsigned = d
            if abs(d) < best:
                best = abs(d)
                bnx, bny, bnz = planes[k, 3], planes[k, 4], planes[k, 5]
        solid = False
        for k in range(boxes.shape[0]):
            # outward offsets beyond each face (0 when within the slab)
            ox = max(boxes[k, 0] - px, 0.0, px - boxes[k, 3])
            oy = max(boxes[k, 1] - py, 0.0, py - boxes[k, 4])
            oz = 0.0
            if z is not None:
                oz = max(boxes[k, 2] - pz, 0.0, pz - boxes[k, 5])
            dist = math.sqrt(ox * ox + oy * oy + oz * oz)
            if dist > 0.0:
                gx = ox if px > boxes[k, 3] else -ox
                gy = oy if py > boxes[k, 4] else -oy
                gz = oz if pz > boxes[k, 5] else -oz
                gx, gy, gz = gx / dist, gy / dist, gz / dist
                faces = (ox > 0.0) + (oy > 0.0) + (oz > 0.0)
                if exact and z is None:
                    if dist < kernel.SUPPORT * h:
                        # the four faces, each over its own length, normal out of the box
                        lox, loy, hix, hiy = boxes[k, 0], boxes[k, 1], boxes[k, 3], boxes[k, 4]
                        accx -= face_support(abs(px - lox), loy - py, hiy - py, h, strip)
                        accx += face_support(abs(px - hix), loy - py, hiy - py, h, strip)
                        accy -= face_support(abs(py - loy), lox - px, hix - px, h, strip)
                        accy += face_support(abs(py - hiy), lox - px, hix - px, h, strip)
                elif faces == 1:
                    phi = _phi(dist, h, table)
                    accx += phi * gx
                    accy += phi * gy
                    accz += phi * gz
                if dist < nearest and not solid:
                    nearest, bsigned = dist, dist
                if dist < best and not solid and not (exact and faces > 1):
                    best = dist
                    bnx, bny, bnz = gx, gy, gz
            else:
                # inside: depth to the nearest face, normal out of that face
                depth = np.inf
                fx = 0.0
                fy = 0.0
                fz = 0.0
                for a in range(3 if z is not None else 2):
                    pa = px if a == 0 else (py if a == 1 else pz)
                    for s in range(2):
                        dd = (pa - boxes[k, a]) if s == 0 else (boxes[k, a + 3] - pa)
                        if dd < depth:
                            depth = dd
                            fx = fy = fz = 0.0
                            sg = -1.0 if s == 0 else 1.0
                            if a == 0:
                                fx = sg
                            elif a == 1:
                                fy = sg
                            else:
                                fz = sg
                # inside a solid is decisive, even where another wall (the floor under
                # the obstacle) is nearer: else a particle in the box would read as fluid
                if not solid or depth < nearest:
                    nearest, bsigned = depth, -depth
                    best = depth
                    bnx, bny, bnz = fx, fy, fz
                    solid = True
        rn[i] = best
        nx[i] = bnx
        ny[i] = bny
        signed[i] = bsigned
        sx[i] = accx
        sy[i] = accy
        if z is not None:
            nz[i] = bnz
            sz[i] = accz


# A particle found inside a wall by less than this fraction of h is put back on the fluid side
# of the faces it is behind, not reported as a blow-up. Measured: stepped_spillway at r0 = 4 mm
# ran 237,138 steps (2.84 s) and stopped with one water particle 4.3e-7 m (1e-4 h) inside the
# concave corner at the foot of a riser, where the cavity's eddy drives particles into the corner
# and the two faces' supports meet; a real crossing moves a particle by up to |u| dt ~ 0.01 h a
# step, so 1e-3 h separates round-off at a corner from a particle going through a wall.
# Also met at a box's convex corner: an air particle 4.2e-7 m (2e-5 h) inside the obstacle's top
# corner (dam_break_obstacle_air at 1/1000 with air filling the tank, L/10, t = 0.157 s).
# Project choice; 2D segments and boxes only (3D planes and boxes keep the strict test).
WALL_SLACK = 1.0e-3


@jit
def put_back(x, y, i, segments, boxes, slack):
    """Move particle ``i`` out along the normal of every segment it is less than ``slack``
    behind and from (the distance to the segment's nearest point, so a particle behind a
    concave corner's vertex meets both faces, and a face far behind, beyond a convex bend, none;
    fluid on the segment's left), and out of every box it is less than ``slack`` inside, through
    the nearest face; False if it is behind none that near (deeper: a crossing, reported as
    before)."""
    moved = False
    for k in range(segments.shape[0]):
        _, _, _, dist, _, lnx, lny, side = segment_frame(segments, k, x[i], y[i])
        if side < 0.0 and dist < slack:
            x[i] += (1e-3 * slack - side) * lnx
            y[i] += (1e-3 * slack - side) * lny
            moved = True
    for k in range(boxes.shape[0]):
        # depth behind each face: left, right, bottom, top
        d0 = x[i] - boxes[k, 0]
        d1 = boxes[k, 3] - x[i]
        d2 = y[i] - boxes[k, 1]
        d3 = boxes[k, 4] - y[i]
        depth = min(min(d0, d1), min(d2, d3))
        if depth <= 0.0 or depth >= slack:
            continue
        out = depth + 1e-3 * slack
        if depth == d0:
            x[i] -= out
        elif depth == d1:
            x[i] += out
        elif depth == d2:
            y[i] -= out
        else:
            y[i] += out
        moved = True
    return moved
