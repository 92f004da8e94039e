"""Open boundaries: inflow and outflow buffers, with exact mass bookkeeping.

An opening is a line in 2D (a plane strip in 3D) through ``point`` with a
unit ``normal`` along which the flow crosses it, extending ``width`` along
the tangent t = (-n_y, n_x) (and over ``span`` in z in 3D).  With the
normal coordinate xi = (r - point).n:

inflow (buffer at -T <= xi < 0, the domain at xi >= 0)
    ``layers`` rows of buffer particles on the lattice of the scene's
    spacing, from the tangent coordinate s = 0 up to the inflow ``depth``.
    They move with a prescribed velocity U(s) n (uniform, parabola or log
    law: ``sph.initial_velocity``) and are held at the hydrostatic density
    of their depth, so the fluid next to the inlet sees a full kernel
    support of the inflow state.  A buffer particle that crosses xi = 0
    becomes fluid; the buffer row it left is refilled at its back, r0
    behind the last particle of the row, so the inflow stays a lattice
    without gaps.  (PySPH's inlet does the same by geometry: the particle
    that leaves the inlet zone becomes fluid and a copy is put back by the
    inlet length, pypr/pysph issue 323 and ``inlet_outlet_manager.py``;
    DualSPHysics' inlets hold a number of layers, 4 in its users' set-ups,
    DesignSPHysics issue 164.)  At zero velocity nothing moves and nothing
    is created.
outflow (the domain at xi < 0, buffer at 0 <= xi < T)
    A fluid particle that crosses xi = 0 within the opening's extent
    becomes a buffer particle and from then on keeps the velocity and
    density it had when it crossed ("do-nothing" outlet: zero normal
    gradient of velocity and pressure, frozen in time; PySPH's
    ``SimpleInletOutlet`` does the same).  It moves on with that velocity
    and is removed when it passes xi = T.  No backflow: a normal part of
    the frozen velocity pointing back into the domain is dropped (as
    OpenFOAM's ``inletOutlet`` closes an outlet to backflow).  With
    ``density: zero_gradient`` the density is not frozen but follows the
    fluid's at the line (``outflow_density``).  A particle
    crosses outwards, but within the step its velocity can turn (air at
    1/1000 is thrown fast at the water surface) or particle shifting can
    carry it across, and a frozen backflow would carry it back upstream of
    the outlet (docs/findings/stepped_spillway.md).

Frozen densities keep what a particle had when it crossed, noise
included: water frozen in tension in the buffer draws neighbouring air in
(stepped_spillway at 1/1000; docs/findings/stepped_spillway.md).
``zero_gradient`` sets, every step, each buffer particle's
density to the Shepard average of the fluid of its own phase within its
kernel support, rho_a = sum_b m_b W_ab / sum_b V_b W_ab (zero normal
gradient of the density, so of the pressure, at the line: the zeroth-order
form of the extrapolation of Tafuni et al. 2018, Comput. Methods Appl. Mech.
Eng. 342, 604-624, which DualSPHysics' buffers use in first order); where
that fluid's volume sum_b V_b W_ab is below ``SHEPARD_SUPPORT`` (the
particle is deep in the buffer), it keeps its last value.

The buffer thickness is T = ``layers`` r0 with ``layers`` >= ceil(2h/r0) + 1
(4 at h = 1.3 r0): the kernel support 2h of a fluid particle at the line
lies inside the buffer even when its back row has moved up to r0 before it
is refilled.  Crossings are detected in the Numba step (``transfer``), every
step, so a particle changes kind on the step it crosses; refilling and
removal need the arrays to change size and happen between chunks of steps
(``OpenBoundaries.update``), whose length ``max_steps`` bounds so that no
row moves by more than r0 within one chunk.  Particles that leave the
domain box through a side that is neither periodic nor an opening (spray)
are removed too; fluid ones count as outflow.

Bookkeeping (``ledger``): the mass that became fluid at an inflow and the
mass that stopped being fluid (crossed an outflow or left the domain),
ledger[0] and ledger[1] for all phases together, ledger[2 + 2k] and
ledger[3 + 2k] for phase k alone (a particle keeps its phase, so each phase
has a balance of its own: water and air through the same openings).  The
fluid mass then satisfies initial + inflow - outflow = final to round-off,
in all and per phase; new particles get identifiers never used before in
the run.
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from . import eos, forces, initial_velocity, kernel
from .jit import jit
from .particles import FLUID, INFLOW, OUTFLOW
from .timestep import C_CFL

# the openings as one table for the Numba layer
Openings = namedtuple("Openings", "table")
COLUMNS = 16  # type, point (3), normal (3), tangent (3), width, thickness, z_lo, z_hi, zero gradient, -
ZERO_GRADIENT_COLUMN = 14  # 1.0: an outflow whose buffer density follows the fluid (``outflow_density``)
# the least fluid volume sum_b V_b W_ab (of the full support's 1) over which an outflow buffer
# particle's density is averaged; below it (deep in the buffer) it keeps its last value. 0.1: the
# support's edge, where a few pairs at q ~ 1.5-2 carry the sum, is not trusted.
SHEPARD_SUPPORT = 0.1
TYPES = {"inflow": INFLOW, "outflow": OUTFLOW}
EXTENT_TOLERANCE = 1e-9  # relative, on the tangent extent


@jit
def hold(kind, u, v, w, rho, u_b, v_b, w_b, rho_b):
    """Buffer particles keep their prescribed velocity and density (``kind`` None: no openings)."""
    if kind is None:
        return
    for i in range(kind.shape[0]):
        if kind[i] != FLUID:
            u[i] = u_b[i]
            v[i] = v_b[i]
            if w is not None:
                w[i] = w_b[i]
            rho[i] = rho_b[i]


@jit
def _local(table, m, x, y, z, i):
    """(xi, s, inside the extent) of particle i with respect to opening m."""
    rx = x[i] - table[m, 1]
    ry = y[i] - table[m, 2]
    rz = 0.0
    if z is not None:
        rz = z[i] - table[m, 3]
    xi = rx * table[m, 4] + ry * table[m, 5] + rz * table[m, 6]
    s = rx * table[m, 7] + ry * table[m, 8] + rz * table[m, 9]
    width = table[m, 10]
    tol = EXTENT_TOLERANCE * width
    inside = -tol <= s <= width + tol
    if z is not None:
        inside = inside and table[m, 12] <= z[i] <= table[m, 13]
    return xi, s, inside


@jit
def transfer(kind, P, z, table, ledger):
    """Change the kind of particles that crossed an opening this step.

    Inflow buffer -> fluid at xi >= 0 (ledger[0] and ledger[2 + 2 phase] += mass);
    fluid -> outflow buffer at 0 <= xi < T, freezing its velocity and density
    (ledger[1] and ledger[3 + 2 phase] += mass).  ``kind`` = ``P.kind``, None: no openings;
    ``z`` = ``P.z``, None in 2D.
    """
    if kind is None:
        return
    x = P.x
    y = P.y
    u = P.u
    v = P.v
    w = P.w
    rho = P.rho
    mass = P.mass
    phase = P.phase
    u_b = P.u_b
    v_b = P.v_b
    w_b = P.w_b
    rho_b = P.rho_b
    for i in range(kind.shape[0]):
        k = kind[i]
        if k == OUTFLOW:
            continue
        for m in range(table.shape[0]):
            typ = int(table[m, 0])
            if (k == INFLOW) != (typ == INFLOW):
                continue
            xi, s, inside = _local(table, m, x, y, z, i)
            if not inside or xi < 0.0 or xi >= table[m, 11]:
                continue
            if k == INFLOW:
                kind[i] = FLUID
                ledger[0] += mass[i]
                ledger[2 + 2 * phase[i]] += mass[i]
            else:
                kind[i] = OUTFLOW
                un = u[i] * table[m, 4] + v[i] * table[m, 5]
                if z is not None:
                    un += w[i] * table[m, 6]
                un = min(un, 0.0)                     # no backflow (see the module)
                u_b[i] = u[i] - un * table[m, 4]
                v_b[i] = v[i] - un * table[m, 5]
                if z is not None:
                    w_b[i] = w[i] - un * table[m, 6]
                rho_b[i] = rho[i]
                ledger[1] += mass[i]
                ledger[3 + 2 * phase[i]] += mass[i]
            break


@jit
def outflow_density(table, P, z, L, C):
    """``zero_gradient`` outflows: each buffer particle's frozen density rho_b from the fluid of its
    phase around it (Shepard average, see the module); ``table`` None: none has it.  ``P`` the
    particle arrays, ``z`` = ``P.z`` (None in 2D), ``L`` the link cells (``forces.Links``), ``C``
    the constants (``h``, ``sigma_d``)."""
    if table is None:
        return
    kind = P.kind
    phase = P.phase
    x = P.x
    y = P.y
    rho = P.rho
    mass = P.mass
    rho_b = P.rho_b
    cell = L.cell                     # by name: the link cells carry more than these (``forces.Links``)
    first = L.first
    rlo = L.rlo
    rhi = L.rhi
    shift = L.shift
    h = C.h
    sigma_d = C.sigma_d
    s2 = (kernel.SUPPORT * h) ** 2
    inv_h = 1.0 / h
    dim = 2 if z is None else 3
    coef = sigma_d / h ** dim
    for i in range(kind.shape[0]):
        if kind[i] != OUTFLOW:
            continue
        mine = False
        for m in range(table.shape[0]):
            if int(table[m, 0]) == OUTFLOW and table[m, ZERO_GRADIENT_COLUMN] > 0.0:
                xi, s, inside = _local(table, m, x, y, z, i)
                if inside and 0.0 <= xi < table[m, 11]:
                    mine = True
                    break
        if not mine:
            continue
        zi = 0.0 if z is None else z[i]
        mass_sum = 0.0
        volume_sum = 0.0
        c = cell[i]
        for r in range(first[c], first[c + 1]):
            for j in range(rlo[r], rhi[r]):
                if kind[j] != FLUID or phase[j] != phase[i]:
                    continue
                dx, dy, dz, r2 = forces.pair_offset(x[i], y[i], zi, j, x, y, z, shift[r, 0], shift[r, 1],
                                                    shift[r, 2])
                if r2 >= s2:
                    continue
                W = coef * kernel.shape(math.sqrt(r2) * inv_h, C.kernel)
                mass_sum += mass[j] * W
                volume_sum += mass[j] / rho[j] * W
        if volume_sum >= SHEPARD_SUPPORT:
            rho_b[i] = mass_sum / volume_sum


def _frame(spec: dict, dim: int):
    """(point, normal, tangent) as 3-vectors; the normal lies in the x-y plane."""
    p = np.zeros(3)
    p[:dim] = spec["point"]
    n = np.zeros(3)
    n[:2] = spec["normal"][:2]
    n /= np.linalg.norm(n)
    t = np.array([-n[1], n[0], 0.0])
    return p, n, t


class OpenBoundaries:
    """The scene's openings: the Numba table, the inflow rows, refilling and removal."""

    def __init__(self, specs: list[dict], sim):
        self.sim = sim
        d, r0 = sim.dim, sim.r0
        self.specs = specs
        self.table = np.zeros((len(specs), COLUMNS))
        self.inflows = []
        dom = sim.scene["domain"]
        self.domain_lo = np.array(dom["lo"], float)
        self.domain_hi = np.array(dom["hi"], float)
        self.closed = ~np.array(dom["periodic"], bool)
        self.u_max = 0.0
        for m, spec in enumerate(specs):
            p, n, t = _frame(spec, d)
            layers = int(spec["layers"])
            T = layers * r0
            span = spec.get("span", [0.0, 0.0]) if d == 3 else [0.0, 0.0]
            self.table[m, :14] = [TYPES[spec["type"]], *p, *n, *t, spec["width"], T, *span]
            self.table[m, ZERO_GRADIENT_COLUMN] = float(spec.get("density") == "zero_gradient")
            if spec["type"] == "inflow":
                self.inflows.append(self._inflow_rows(m, spec, p, n, t, T))

    # ---------------------------------------------------------- set-up
    def _inflow_rows(self, m, spec, p, n, t, T):
        """The rows of one inflow: tangent positions, speed, density, mass of each."""
        sim = self.sim
        d, r0 = sim.dim, sim.r0
        k = sim.phases.index(spec["phase"])
        depth = float(spec.get("depth", spec["width"]))
        count = max(1, int(round(depth / r0)))
        ds = depth / count
        s = (np.arange(count) + 0.5) * ds
        zs = np.zeros(1)
        dz, z_lo = 1.0, 0.0
        if d == 3:
            z_lo, z_hi = spec["span"]
            nz = max(1, int(round((z_hi - z_lo) / r0)))
            dz = (z_hi - z_lo) / nz
            zs = z_lo + (np.arange(nz) + 0.5) * dz
        S, Z = np.meshgrid(s, zs, indexing="ij")
        S, Z = S.ravel(), Z.ravel()
        local = np.stack([np.zeros_like(S), S], axis=1)          # the profile sees s as the wall distance
        speed = initial_velocity.block_velocity(spec["velocity"], local, 2, sim.gravity, sim.phase_nu[k])[:, 0]
        if np.any(speed < 0):
            raise ValueError(f"open_boundaries.{m}.velocity: the inflow speed must not be negative "
                             f"(it is along the normal); got {speed.min():g} m/s")
        g_perp = -float(np.dot(sim.gravity, t))                   # gravity across the inflow
        if spec.get("density", "hydrostatic") == "hydrostatic" and g_perp > 0:
            pressure = sim.phase_rho0[k] * g_perp * np.maximum(depth - S, 0.0)
        else:
            pressure = np.zeros_like(S)
        rho = np.array([eos.tait_density(q, sim.phase_rho0[k], sim.phase_B[k], sim.phase_gamma[k]) for q in pressure])
        volume = r0 * ds * (dz if d == 3 else 1.0)
        self.u_max = max(self.u_max, float(speed.max(initial=0.0)))
        return {"opening": m, "phase": k, "p": p, "n": n, "t": t, "T": T, "s": S, "z": Z, "ds": ds,
                "nz": zs.size, "z_lo": z_lo, "dz": dz, "speed": speed, "rho": rho, "mass": rho * volume}

    def fill(self) -> None:
        """The buffers at t = 0: the scene's fluid placed in an outflow buffer becomes its buffer
        (what lies beyond it, or in an inflow buffer, is not placed); every inflow gets its
        ``layers`` rows."""
        st, r0 = self.sim.state, self.sim.r0
        pos = self._positions()
        drop = np.zeros(st.n, bool)
        kind = st["kind"]
        for m in range(self.table.shape[0]):
            xi, s = self._local(m, pos)
            T, width = self.table[m, 11], self.table[m, 10]
            inside = (s >= -1e-9 * width) & (s <= width * (1 + 1e-9))
            if self.sim.dim == 3:
                inside &= (pos[:, 2] >= self.table[m, 12]) & (pos[:, 2] <= self.table[m, 13])
            if int(self.table[m, 0]) == OUTFLOW:
                buffer = inside & (xi >= 0) & (xi < T)
                kind[buffer] = OUTFLOW
                for a, b in (("u", "u_b"), ("v", "v_b"), ("w", "w_b"), ("rho", "rho_b")):
                    if a in st:
                        st[b][buffer] = st[a][buffer]
                drop |= inside & (xi >= T)
            else:
                drop |= inside & (xi < 0) & (xi >= -T)
        if drop.any():
            st.remove(drop)
        for row in self.inflows:
            layers = int(round(row["T"] / r0))
            for j in range(layers):
                self._create(row, np.arange(row["s"].size), np.full(row["s"].size, -(j + 0.5) * r0))

    def _create(self, row, which, xi) -> None:
        """New inflow buffer particles of the rows ``which`` at normal coordinates ``xi``."""
        sim = self.sim
        if which.size == 0:
            return
        pos = row["p"] + np.outer(xi, row["n"]) + np.outer(row["s"][which], row["t"])
        if sim.dim == 3:
            pos[:, 2] = row["z"][which]
        vel = np.outer(row["speed"][which], row["n"])
        values = {"x": pos[:, 0], "y": pos[:, 1], "u": vel[:, 0], "v": vel[:, 1], "u_b": vel[:, 0],
                  "v_b": vel[:, 1], "rho": row["rho"][which], "rho_b": row["rho"][which],
                  "mass": row["mass"][which], "phase": row["phase"], "kind": INFLOW}
        if sim.dim == 3:
            values.update(z=pos[:, 2], w=vel[:, 2], w_b=vel[:, 2])
        values["id"] = np.arange(sim.next_id, sim.next_id + which.size)
        values["ax"] = 0.0
        values["ay"] = 0.0
        sim.next_id += which.size
        sim.state.append(which.size, **values)
        sim.created += which.size

    # ---------------------------------------------------------- between chunks
    def max_steps(self) -> int:
        """Steps in which no inflow row moves more than r0 (dt <= C_CFL h / c_max dt_factor)."""
        if self.u_max <= 0.0:
            return 1 << 40
        sim = self.sim
        dt_upper = C_CFL * sim.dt_length / sim.c_max * float(sim.scene["numerics"]["dt_factor"])
        return max(1, int(math.floor(sim.r0 / (self.u_max * dt_upper))))

    def update(self) -> None:
        """Remove what left, refill every inflow row that moved by r0 or more."""
        self._remove()
        for row in self.inflows:
            self._refill(row)

    def _local(self, m, pos):
        rel = pos - self.table[m, 1:4]
        return rel @ self.table[m, 4:7], rel @ self.table[m, 7:10]

    def _positions(self):
        st = self.sim.state
        cols = [st["x"], st["y"]] + ([st["z"]] if self.sim.dim == 3 else [np.zeros(st.n)])
        return np.stack(cols, axis=1)

    def _remove(self) -> None:
        sim, st = self.sim, self.sim.state
        pos = self._positions()
        kind = st["kind"]
        gone = np.zeros(st.n, bool)
        for m in range(self.table.shape[0]):
            if int(self.table[m, 0]) == OUTFLOW:
                xi, s = self._local(m, pos)
                gone |= (kind == OUTFLOW) & (xi >= self.table[m, 11])
        d = sim.dim
        outside = np.any((pos[:, :d] < self.domain_lo) & self.closed, axis=1) | \
            np.any((pos[:, :d] > self.domain_hi) & self.closed, axis=1)
        escaped = outside & (kind == FLUID)
        if escaped.any():
            sim.ledger[1] += float(st["mass"][escaped].sum())
            for k in range(len(sim.phases)):
                sim.ledger[3 + 2 * k] += float(st["mass"][escaped & (st["phase"] == k)].sum())
            sim.escaped += int(escaped.sum())
        gone |= outside
        if gone.any():
            sim.removed += st.remove(gone)

    def _refill(self, row) -> None:
        sim, st = self.sim, self.sim.state
        m, r0 = row["opening"], sim.r0
        pos = self._positions()
        sel = np.flatnonzero(st["kind"] == INFLOW)
        xi, s = self._local(m, pos[sel])
        mine = (xi < 0.0) & (xi >= -row["T"] - r0) & (s >= 0.0) & (s <= self.table[m, 10])
        sel, xi, s = sel[mine], xi[mine], s[mine]
        index = np.rint(s / row["ds"] - 0.5).astype(np.int64)
        if sim.dim == 3:
            index = index * row["nz"] + np.rint((pos[sel, 2] - row["z_lo"]) / row["dz"] - 0.5).astype(np.int64)
        ok = (index >= 0) & (index < row["s"].size)
        back = np.full(row["s"].size, 0.5 * r0)        # an empty row restarts at the line
        np.minimum.at(back, index[ok], xi[ok])
        tol = 1e-9 * r0
        count = np.maximum(np.floor((back + row["T"] + tol) / r0).astype(np.int64), 0)
        # rows that moved by at least r0 get count new particles behind them
        for c in range(1, int(count.max(initial=0)) + 1):
            which = np.flatnonzero(count >= c)
            new_xi = back[which] - c * r0
            keep = new_xi >= -row["T"] - tol
            self._create(row, which[keep], new_xi[keep])
