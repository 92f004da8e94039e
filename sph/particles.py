"""The particle state: one registry of named fields, a capacity and an active count.

Every per-particle array of the solver is declared once in ``FIELDS`` with
its dtype, units, long name, the axis it belongs to (z-components exist in
3D only), the term that needs it and its role:

``persistent``
    carries information from one step to the next: permuted with the
    particles by the link-cell sort, copied when the arrays grow, compacted
    when particles are removed, written to every snapshot and read back on
    resume;
``output``
    written to snapshots but recomputed from the persistent fields before
    each write (the pressure, from the density by (11));
``scratch``
    recomputed every step before it is read (rates, wall geometry, sort
    buffers): never sorted, saved or restored.

A term (``TERMS``) names the fields it needs; ``ParticleState`` allocates
the fields of the enabled terms only, so a disabled term costs no memory
and its fields reach the Numba kernels as ``None`` (which Numba compiles
away).  Sorting, growing, compacting, snapshots and resume loop over the
registry, never over a hand-written list, so a new field cannot be
forgotten by one of them.

The state is a capacity (allocated rows) and an active count ``n``: rows
``[0, n)`` are particles, the rest is room for particles an inflow will
create.  ``arrays()`` hands the Numba layer the active views as one named
tuple (``Arrays``), the sort's persistent fields grouped by dtype.
"""
from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from .jit import jit

PERSISTENT, OUTPUT, SCRATCH = "persistent", "output", "scratch"

# particle kinds (field ``kind``, with open boundaries only)
FLUID, INFLOW, OUTFLOW = 0, 1, 2
KIND_NAMES = {FLUID: "fluid", INFLOW: "inflow buffer", OUTFLOW: "outflow buffer"}


@dataclass(frozen=True)
class Field:
    name: str
    units: str
    long_name: str
    role: str = PERSISTENT
    dtype: str = "f8"
    axis: int = -1        # 2: exists in 3D only (a z-component)
    fill: float = 0.0     # value of a freshly allocated row


FIELDS = (
    # snapshot order: the contract other tools read (x y [z] u v [w] rho p mass phase id ...)
    Field("x", "m", "x position"),
    Field("y", "m", "y position (vertical)"),
    Field("z", "m", "z position (spanwise)", axis=2),
    Field("u", "m s-1", "x velocity"),
    Field("v", "m s-1", "y velocity"),
    Field("w", "m s-1", "z velocity", axis=2),
    Field("rho", "kg m-3", "density"),
    Field("p", "Pa", "pressure (Tait equation of state)", role=OUTPUT),
    Field("mass", "kg", "particle mass (kg per metre of depth in 2D)"),
    Field("phase", "1", "phase index (0 = water, 1 = air)", dtype="i8"),
    Field("id", "1", "particle identifier, never reused within a run", dtype="i8"),
    # the accelerations of the last step: the force limit of dt, the symplectic first kick
    Field("ax", "m s-2", "x acceleration of the last step"),
    Field("ay", "m s-2", "y acceleration of the last step"),
    Field("az", "m s-2", "z acceleration of the last step", axis=2),
    # Smagorinsky (15): the viscous limit of the next step's dt reads it
    Field("nu_t", "m2 s-1", "Smagorinsky sub-filter viscosity (15)"),
    # open boundaries: what a buffer particle is held to
    Field("kind", "1", "0 = fluid, 1 = inflow buffer, 2 = outflow buffer", dtype="i8"),
    Field("u_b", "m s-1", "x velocity a buffer particle is held to"),
    Field("v_b", "m s-1", "y velocity a buffer particle is held to"),
    Field("w_b", "m s-1", "z velocity a buffer particle is held to", axis=2),
    Field("rho_b", "kg m-3", "density a buffer particle is held to"),
    # scratch: recomputed every step
    Field("drho", "kg m-3 s-1", "density rate (9)", role=SCRATCH),
    Field("mu_eff", "Pa s", "effective viscosity mu + rho nu_t (14)", role=SCRATCH),
    Field("pairs", "1", "pair interactions counted", role=SCRATCH, dtype="i8"),
    Field("tmpf", "1", "sort buffer (floats)", role=SCRATCH),
    Field("tmpi", "1", "sort buffer (integers)", role=SCRATCH, dtype="i8"),
    Field("rn", "m", "distance to the nearest wall", role=SCRATCH, fill=np.inf),
    Field("nxw", "1", "wall normal x", role=SCRATCH),
    Field("nyw", "1", "wall normal y", role=SCRATCH),
    Field("nzw", "1", "wall normal z", role=SCRATCH, axis=2),
    Field("sx", "m-1", "wall pressure support x", role=SCRATCH),
    Field("sy", "m-1", "wall pressure support y", role=SCRATCH),
    Field("sz", "m-1", "wall pressure support z", role=SCRATCH, axis=2),
    Field("signed", "m", "signed wall distance (negative inside)", role=SCRATCH, fill=np.inf),
    Field("div_t", "s-1", "tangential divergence in the wall layer", role=SCRATCH),
    Field("apx", "m s-2", "pressure part of ax", role=SCRATCH),
    Field("apy", "m s-2", "pressure part of ay", role=SCRATCH),
    Field("apz", "m s-2", "pressure part of az", role=SCRATCH, axis=2),
    Field("listed", "1", "candidates in the neighbour list", role=SCRATCH, dtype="i8"),
    Field("visc_c", "1", "discrete viscous moment of the neighbourhood over the continuum's", role=SCRATCH,
          fill=1.0),
    Field("layer_depth", "m", "fluid volume of the wall layer per unit wall area", role=SCRATCH),
    Field("gcx", "m-1", "particle concentration gradient x (fluid part)", role=SCRATCH),
    Field("gcy", "m-1", "particle concentration gradient y (fluid part)", role=SCRATCH),
    Field("gcz", "m-1", "particle concentration gradient z (fluid part)", role=SCRATCH, axis=2),
    Field("divr", "1", "divergence of the position (fluid part)", role=SCRATCH),
    Field("gmx", "m-1", "concentration gradient of the wall layer's mirror images x", role=SCRATCH),
    Field("gmy", "m-1", "concentration gradient of the wall layer's mirror images y", role=SCRATCH),
    Field("gmz", "m-1", "concentration gradient of the wall layer's mirror images z", role=SCRATCH, axis=2),
    Field("bxx", "1", "kernel-gradient correction matrix xx", role=SCRATCH, fill=1.0),
    Field("bxy", "1", "kernel-gradient correction matrix xy", role=SCRATCH),
    Field("bxz", "1", "kernel-gradient correction matrix xz", role=SCRATCH, axis=2),
    Field("byy", "1", "kernel-gradient correction matrix yy", role=SCRATCH, fill=1.0),
    Field("byz", "1", "kernel-gradient correction matrix yz", role=SCRATCH, axis=2),
    Field("bzz", "1", "kernel-gradient correction matrix zz", role=SCRATCH, fill=1.0, axis=2),
)
BY_NAME = {f.name: f for f in FIELDS}

# the fields each term needs; ``base`` is always on
TERMS = {
    "base": ("x", "y", "z", "u", "v", "w", "rho", "p", "mass", "phase", "id", "ax", "ay", "az",
             "drho", "mu_eff", "pairs", "tmpf", "tmpi"),
    "les": ("nu_t",),
    "walls": ("rn", "nxw", "nyw", "nzw", "sx", "sy", "sz", "signed"),
    "wall_layer": ("div_t", "apx", "apy", "apz"),      # wall_layer and free_slip treatments
    "open_boundaries": ("kind", "u_b", "v_b", "w_b", "rho_b"),
    "neighbour_list": ("listed",),                      # forces.momentum reuses the continuity pass's pairs
    "viscous_local": ("visc_c",),                       # physics.lattice_correction: local
    "wall_stress_layer": ("layer_depth",),              # walls.wall_stress: layer (sph/boundaries.py)
    "shifting": ("gcx", "gcy", "gcz", "divr"),          # physics.shifting (sph/shifting.py)
    "layer_shifting": ("gmx", "gmy", "gmz"),            # physics.shifting.region: wall_layer
    "pressure_correction": ("bxx", "bxy", "bxz", "byy", "byz", "bzz"),   # physics.pressure_gradient: rkgc
}

# the Numba face of the state: every registered field (None when disabled),
# plus the persistent fields grouped by dtype for the sort
Arrays = namedtuple("Arrays", [f.name for f in FIELDS] + ["persistent_float", "persistent_int"])


def enabled_fields(terms, dim: int) -> tuple[Field, ...]:
    """The registry's fields that the enabled terms need, in registry order."""
    unknown = set(terms) - set(TERMS)
    if unknown:
        raise ValueError(f"unknown terms {sorted(unknown)}; known: {', '.join(TERMS)}")
    wanted = {name for t in ("base", *terms) for name in TERMS[t]}
    return tuple(f for f in FIELDS if f.name in wanted and f.axis < dim)


class ParticleState:
    """Structure of arrays with a capacity; rows [0, n) are the particles."""

    def __init__(self, fields, capacity: int):
        self.fields = tuple(fields)
        self.capacity = 0
        self.n = 0
        self._data = {f.name: np.empty(0, f.dtype) for f in self.fields}
        self.reserve(capacity)

    # ---------------------------------------------------------------- access
    def __contains__(self, name: str) -> bool:
        return name in self._data

    def __getitem__(self, name: str) -> np.ndarray:
        """The active rows of a field (a view: writing to it writes the state)."""
        return self._data[name][: self.n]

    def get(self, name: str):
        """The active rows, or None when no enabled term needs the field."""
        data = self._data.get(name)
        return None if data is None else data[: self.n]

    def names(self, *roles) -> list[str]:
        return [f.name for f in self.fields if not roles or f.role in roles]

    def arrays(self) -> Arrays:
        """Views of the active rows for the Numba layer (None for disabled fields)."""
        views = {f.name: self.get(f.name) for f in FIELDS}
        persistent = [f for f in self.fields if f.role == PERSISTENT]
        views["persistent_float"] = tuple(views[f.name] for f in persistent if f.dtype == "f8")
        views["persistent_int"] = tuple(views[f.name] for f in persistent if f.dtype == "i8")
        return Arrays(**views)

    # -------------------------------------------------------------- capacity
    def reserve(self, capacity: int) -> None:
        """Make room for ``capacity`` particles (never shrinks); existing rows are kept."""
        if capacity <= self.capacity:
            return
        for f in self.fields:
            grown = np.full(capacity, f.fill, f.dtype)
            grown[: self.n] = self._data[f.name][: self.n]
            self._data[f.name] = grown
        self.capacity = capacity

    def append(self, count: int, **values) -> slice:
        """Add ``count`` particles at the end; fields not given get their fill value.

        The capacity doubles when it runs out, so appending is amortised O(1).
        Returns the slice of the new rows.
        """
        unknown = set(values) - set(self._data)
        if unknown:
            raise KeyError(f"not fields of this state: {sorted(unknown)}")
        if self.n + count > self.capacity:
            self.reserve(max(self.n + count, 2 * self.capacity, 16))
        rows = slice(self.n, self.n + count)
        for f in self.fields:
            self._data[f.name][rows] = values.get(f.name, f.fill)
        self.n += count
        return rows

    def remove(self, mask: np.ndarray) -> int:
        """Remove the particles where ``mask`` is true; the others keep their order and fields."""
        mask = np.asarray(mask, bool)
        if mask.shape != (self.n,):
            raise ValueError(f"mask has shape {mask.shape}, the state has {self.n} particles")
        keep = ~mask
        m = int(keep.sum())
        for f in self.fields:
            data = self._data[f.name]
            data[:m] = data[: self.n][keep]
            data[m: self.n] = f.fill
        removed = self.n - m
        self.n = m
        return removed

    def permute(self, order: np.ndarray) -> None:
        """Reorder the particles (the persistent fields; scratch is recomputed anyway)."""
        for f in self.fields:
            if f.role == PERSISTENT:
                self._data[f.name][: self.n] = self._data[f.name][: self.n][order]

    # ------------------------------------------------------------- snapshots
    def snapshot_fields(self) -> dict[str, np.ndarray]:
        """Persistent and output fields, in registry order (outputs must be current)."""
        return {f.name: self[f.name] for f in self.fields if f.role in (PERSISTENT, OUTPUT)}

    def load(self, data) -> None:
        """Replace the state by a snapshot's persistent fields (a mapping name -> array)."""
        names = [f.name for f in self.fields if f.role == PERSISTENT]
        missing = [name for name in names if name not in data]
        if missing:
            raise ValueError(f"snapshot lacks the fields {', '.join(missing)} this scene needs to resume")
        n = len(np.asarray(data[names[0]]))
        self.n = 0
        self.reserve(n)
        for f in self.fields:
            self._data[f.name][:] = f.fill
            if f.role == PERSISTENT:
                self._data[f.name][:n] = np.asarray(data[f.name]).astype(f.dtype)
        self.n = n


def lattice_block(lo, hi, r0, clip=()):
    """Cell-centred lattice filling [lo, hi] with spacing as close to r0 as divides it exactly,
    less the points outside any of the half-planes ``clip`` ({point, normal}: kept where
    (x - point).normal >= 0)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    counts = np.maximum(1, np.round((hi - lo) / r0)).astype(int)
    spacing = (hi - lo) / counts
    axes = [lo[a] + (np.arange(counts[a]) + 0.5) * spacing[a] for a in range(lo.size)]
    pts = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)
    for cut in clip or ():
        pts = pts[(pts - np.asarray(cut["point"], float)) @ np.asarray(cut["normal"], float) >= 0.0]
    return pts, float(np.prod(spacing))


@jit
def component(a, i):
    """Field ``a`` at particle i, or 0 where the field is None (a z-component in 2D); the
    kernels read optional components through it, so Numba compiles the 2D case away."""
    if a is None:
        return 0.0
    return a[i]
