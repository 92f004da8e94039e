"""The model and its run loop: particles from a scene, chunks of Numba steps, callbacks.

``Simulation(scene)`` turns a resolved scene into the particle state (the
registry of ``particles``: structure of arrays with a capacity, sorted by
link cell every step) and the constant groups of the Numba layer;
``advance`` takes a chunk of steps, with the open boundaries refilled and
emptied between the chunks.  ``run_loop`` advances a simulation to an end
time and calls what the caller attaches (``sph.callbacks``: snapshot writer,
run record, in-run statistics, progress, a wall-time cap, samplers of the
validation code) at the times each asks for and after every chunk;
``run(scene, out_dir)`` is the ``sph run`` command's composition of them.
Python only sees chunks of steps (about a quarter of a second each), so
progress, interrupts and output cost nothing per step.

Blow-up detection (inside the Numba loop, every step): a non-finite value,
a density outside rho_0 (1 +- numerics.density_band), a particle inside a
wall, a time step below 1e-3 of the first one.  The run stops with a message
naming step, time and particle; the last good snapshot stays, and the bad
state goes to ``failed_state.nc`` for inspection.  Ctrl-C and SIGTERM (what
Snakemake and cluster schedulers send) write a snapshot of the current
state (kind "interrupt") before exiting; ``resume`` continues from the
newest snapshot and reproduces an uninterrupted run exactly (the state in a
snapshot is the whole state: dt is recomputed from it); it refuses a scene
that differs from the snapshot's own (``scene_json``) or run.json's in
anything but ``time.end`` (and the description).  ``run`` holds the run
folder's lock and keeps one run in it (``sph.run_folder``, docs/run_folders.md).
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import platform
import signal
import sys
import time as wallclock
from pathlib import Path

import numba
import numpy as np

from . import (__version__, boundaries, callbacks, density_diffusion, eos, forces, initial_velocity, integrators,
               kernel, open_boundaries, output, particles, run_folder, shifting, viscosity, walls)
from .neighbours import CellGrid
from .particles import lattice_block
from .scene import SceneError, caveats, list_stride, resolve

FAILURES = {
    integrators.NON_FINITE: "a non-finite value (NaN or inf)",
    integrators.DENSITY: "density outside the band",
    integrators.INSIDE_WALL: "a particle inside a wall",
    integrators.DT_COLLAPSED: "the time step collapsed",
}


class BlowUp(RuntimeError):
    """The run became unphysical; the message names step, time and particle."""


def phase_names(scene: dict) -> list[str]:
    """Phase names in index order: water first (index 0), then the others as declared."""
    names = list(scene["phases"])
    if "water" in names:
        names.remove("water")
        names.insert(0, "water")
    return names


def gravity_vector(scene: dict) -> np.ndarray:
    """g rotated by the slope: (g sin(theta), -g cos(theta), 0); flow down the slope is +x.

    Plus the scene's ``body_force`` (m/s^2, in the same frame) where it has one: a
    uniform acceleration that drives a closed channel without gravity (the lid
    variant of turbulent_channel).  Everything that reads gravity (the momentum
    equation, the hydrostatic start, the defaults of the initial velocity, the
    hydrostatic part of delta-SPH) sees the sum.
    """
    g = scene["gravity"]["magnitude"]
    th = math.radians(scene["gravity"]["slope_deg"])
    vector = np.array([g * math.sin(th), -g * math.cos(th), 0.0])
    force = scene.get("body_force")
    if force:
        vector[:len(force)] += np.asarray(force, float)
    return vector


class Simulation:
    """A scene's particles and constants, ready to advance.

    The particle fields are attributes too: ``sim.x``, ``sim.rho``, ``sim.nu_t``
    ... are views of the active rows of the state (None for a field no
    enabled term needs); ``sim.pid`` is ``sim.id``.
    """

    def __init__(self, scene: dict):
        self.scene = scene
        self._scene_attrs = None
        self.dim = d = scene["dimension"]
        self.r0 = scene["particles"]["spacing"]
        self.h = self.r0 * scene["particles"]["h_over_spacing"]
        self.kernel_name = scene["particles"]["kernel"]
        self.kernel = kernel.code(self.kernel_name)
        self.dt_length = self.h * kernel.width_ratio(d, self.kernel)    # the time step's h (timestep)
        self.phases = phase_names(scene)
        ph = [scene["phases"][n] for n in self.phases]
        self.phase_rho0 = np.array([p["rho0"] for p in ph])
        self.phase_mu = np.array([p["mu"] for p in ph])
        self.phase_nu = self.phase_mu / self.phase_rho0
        self.phase_gamma = np.array([p["gamma"] for p in ph])
        self.phase_c0 = np.array([p["c0"] for p in ph])
        self.phase_B = np.array([eos.tait_B(r, c, g) for r, c, g in zip(self.phase_rho0, self.phase_c0, self.phase_gamma)])
        self.gravity = gravity_vector(scene)
        dom = scene["domain"]
        num = scene["numerics"]
        skin = integrators.SKIN[num["integrator"]] * num["dt_factor"] * self.h
        self.grid = CellGrid(dom["lo"], dom["hi"], dom["periodic"], self.h, num["cell_divisions"], skin)
        self.walls = walls.walls_group(scene["walls"]["geometry"], d, scene["walls"]["corners"], self.kernel)
        self.treatment = boundaries.TREATMENTS[scene["walls"]["treatment"]]
        if not self.walls.any:
            self.treatment = boundaries.NONE
        phys = scene["physics"]
        self.C_mu = viscosity.constant(d, scene["particles"]["h_over_spacing"], phys["lattice_correction"],
                                       self.kernel)
        self.les = phys["les"]
        self.C_S = float(self.les.get("C_S", 0.01)) if self.les else 0.0
        av = phys["artificial_viscosity"]
        self.av_alpha = float(av["alpha"]) if av else None
        self.c_max = float(self.phase_c0.max())
        form = phys["continuity"] or ("volume" if len(self.phases) > 1 else "mass")
        self.volume_form = True if form == "volume" else None
        # Colagrossi & Landrini (2003) pressure term (forces.momentum); None: (8) as printed
        self.interface_form = {"symmetric": None, "interface": forces.INTERFACE,
                               "difference": forces.DIFFERENCE, "rkgc": forces.RKGC}[phys["pressure_gradient"]]
        dd = phys["density_diffusion"]  # delta-SPH (see density_diffusion); None: off
        self.diffusion = 2.0 * float(dd["delta"]) * self.h if dd else None
        hydro = bool(dd and dd.get("hydrostatic", True))  # Fourtakas et al. (2019) by default
        self.phase_rho0_over_c02 = self.phase_rho0 / self.phase_c0**2 * (1.0 if hydro else 0.0)
        floor = phys["density_floor"]   # true: every phase; a list: those phases (density_diffusion)
        floored = [bool(floor) if not isinstance(floor, list) else name in floor for name in self.phases]
        self.density_floor = np.array(floored) if any(floored) else None
        self.p_background = float(phys["background_pressure"])  # Pa, on every phase (see eos)
        # wall-layer options (sph/boundaries.py), only with the wall layer
        wl = scene["walls"]
        layered = self.treatment == boundaries.WALL_LAYER
        self.wall_gradient = bool(wl["gradient_correction"]) and self.treatment in (boundaries.WALL_LAYER,
                                                                                  boundaries.FREE_SLIP)
        self.implicit_friction = True if layered and wl["friction"] == "implicit" else None
        self.wall_stress_layer = layered and wl["wall_stress"] == "layer"
        layer_h, layer_norm = (boundaries.layer_kernel(d, self.h, self.h, self.r0, self.kernel)
                               if self.wall_stress_layer else (None, 1.0))
        shift = phys["shifting"]   # particle shifting (sph/shifting.py); None: off
        moving = [shift is not None and (shift["phases"] is None or name in shift["phases"]) for name in self.phases]
        self.constants = integrators.Constants(
            h=self.h, r0=self.r0, hb=self.h,  # wall-layer thickness h_b = h = 1.3 r0 (the paper)
            sigma_d=kernel.sigma(d, self.kernel), kernel=kernel.pass_code(self.kernel), dt_length=self.dt_length, C_mu=self.C_mu,
            C_S=self.C_S,
            av_alpha=self.av_alpha, c_max=self.c_max,
            gravity=self.gravity, phase_rho0=self.phase_rho0, phase_B=self.phase_B, phase_gamma=self.phase_gamma,
            phase_mu=self.phase_mu, phase_nu=self.phase_nu, phase_c0=self.phase_c0,
            phase_rho0_over_c02=self.phase_rho0_over_c02,
            diffusion=density_diffusion.group(self.diffusion, self.phase_c0, self.phase_rho0_over_c02, self.gravity),
            density_floor=self.density_floor, volume_form=self.volume_form, interface_form=self.interface_form,
            treatment=self.treatment, D_repulsive=float(scene["walls"].get("repulsive_strength", 0.0)),
            integrator=integrators.INTEGRATORS[num["integrator"]], dt_factor=float(num["dt_factor"]),
            density_band=float(num["density_band"]),
            visc_fallback=viscosity.lattice_ratio(d, scene["particles"]["h_over_spacing"], self.kernel),
            p_background=self.p_background,
            wall_gradient=int(self.wall_gradient),
            layer_h=layer_h, layer_norm=layer_norm, implicit_friction=self.implicit_friction,
            # the mirror support 2 p/rho S of the walls; none for the difference form (forces.momentum)
            wall_support=0.0 if self.interface_form == forces.DIFFERENCE else 2.0,
            wall_tangential=1.0 if wl["tangential_pressure_correction"] else 0.0,
            # div_t from the sum as printed while the rest is renormalised (forces.continuity_gradient)
            raw_div_t=int(self.wall_gradient and not wl["divergence_correction"]),
            shift_coefficient=float(shift["coefficient"]) * self.h if shift else None,
            shift_largest=shifting.MAX_FRACTION * self.r0,
            shift_threshold=(float(shift["surface_threshold"]) if shift and shift["surface_threshold"] is not None
                             else None),
            shift_moving=np.array(moving),
            # region wall_layer: the particles with r_n < h_b only, against their mirror images (sph/shifting.py)
            shift_layer=self.h if shift and shift["region"] == "wall_layer" else None,
            # the wall law's height: each particle's r_n, or no closer than r0/2 (sph/boundaries.py)
            law_floor=boundaries.law_floor(wl["wall_law_height"], self.r0), outflow_table=None,
            gather_pairs=True if num["pairs"] == "gather" else None)
        openings = scene.get("open_boundaries") or []
        terms = []
        if self.les:
            terms.append("les")
        if self.walls.any:
            terms.append("walls")
            if self.treatment in (boundaries.WALL_LAYER, boundaries.FREE_SLIP):
                terms.append("wall_layer")
        if openings:
            terms.append("open_boundaries")
        if phys["lattice_correction"] == "local":
            terms.append("viscous_local")
        if self.wall_stress_layer:
            terms.append("wall_stress_layer")
        if self.interface_form == forces.RKGC:
            terms.append("pressure_correction")
        if shift:
            terms.append("shifting")
            if shift["region"] == "wall_layer":
                terms.append("layer_shifting")
        # the momentum pass visits the pairs the continuity pass listed (forces.momentum):
        # candidates within 2h plus the cells' skin, at most list_stride per particle
        self.list_reach = 2.0 * self.h + skin
        self.list_stride = 0
        if num["neighbour_list"]:
            terms.append("neighbour_list")
            ball = math.pi * (self.list_reach / self.r0) ** 2 if d == 2 else \
                4.0 / 3.0 * math.pi * (self.list_reach / self.r0) ** 3
            self.list_stride = list_stride(ball, num["pairs"])
        self._list_index = np.zeros(0, np.int32)
        self.terms = tuple(terms)
        self.t = 0.0
        self.step = 0
        self.dt_ref = 0.0
        # fluid mass in through inflows, out through outflows (kg): all phases, then per phase
        # (in, out of phase k at 2 + 2k, 3 + 2k; sph/open_boundaries.py)
        self.ledger = np.zeros(2 + 2 * len(self.phases))
        self.created = self.removed = self.escaped = 0
        self.next_id = 0
        self.openings = open_boundaries.OpenBoundaries(openings, self) if openings else None
        self.openings_group = open_boundaries.Openings(
            self.openings.table if self.openings else np.zeros((0, open_boundaries.COLUMNS)))
        if any(op["type"] == "outflow" and op["density"] == "zero_gradient" for op in openings):
            self.constants = self.constants._replace(outflow_table=self.openings.table)
        self._make_particles()
        self.mass_initial = self.fluid_mass()
        self.mass_initial_phase = [self.fluid_mass(k) for k in range(len(self.phases))]

    def __getattr__(self, name):
        state = self.__dict__.get("state")
        if state is not None:
            if name == "pid":
                return state["id"]
            if name in particles.BY_NAME:
                return state.get(name)
        raise AttributeError(f"{type(self).__name__!s} has no attribute {name!r}")

    # ------------------------------------------------------------------ state
    def _make_particles(self):
        d, r0 = self.dim, self.r0
        pos, mass, rho, phase, vel = [], [], [], [], []
        g_perp = -self.gravity[1]
        for block in self.scene["fluid"]:
            k = self.phases.index(block["phase"])
            pts, vol = lattice_block(block["lo"], block["hi"], r0, block.get("clip"))
            rho_b = np.full(len(pts), self.phase_rho0[k])
            if "hydrostatic_surface" in block:
                pressure = self.phase_rho0[k] * g_perp * np.maximum(block["hydrostatic_surface"] - pts[:, 1], 0.0)
                rho_b = np.array([eos.tait_density(p, self.phase_rho0[k], self.phase_B[k], self.phase_gamma[k])
                                  for p in pressure])
            pos.append(pts)
            rho.append(rho_b)
            mass.append(rho_b * vol)
            phase.append(np.full(len(pts), k))
            vel.append(initial_velocity.block_velocity(block.get("velocity"), pts, d, self.gravity,
                                                       float(self.phase_nu[k])))
        pos = np.concatenate(pos)
        keep = np.ones(len(pos), bool)
        if self.treatment != boundaries.NONE:
            # particles closer than r0/2 to (or inside) a wall are not placed:
            # a fluid block may overlap walls, e.g. water over a stepped chute
            signed = self._signed_distance(pos)
            keep = signed >= 0.5 * r0 * (1 - 1e-9)
            # walls.geometry signs the distance by the *nearest* wall, so inside a
            # box that reaches below the floor, within r0 of the floor, the floor
            # wins and the point reads as fluid (an air row was placed inside the
            # dam-break obstacle): test the boxes themselves as well
            for b in self.walls.boxes:
                keep &= ~np.all((pos[:, :d] > b[:d] - 0.5 * r0) & (pos[:, :d] < b[3:3 + d] + 0.5 * r0), axis=1)
        if not keep.any():
            raise ValueError("every particle of the scene lies inside a wall")
        pos, vel = pos[keep], np.concatenate(vel)[keep]
        n = len(pos)
        self.state = particles.ParticleState(particles.enabled_fields(self.terms, d), n)
        values = {"x": pos[:, 0], "y": pos[:, 1], "u": vel[:, 0], "v": vel[:, 1],
                  "rho": np.concatenate(rho)[keep], "mass": np.concatenate(mass)[keep],
                  "phase": np.concatenate(phase)[keep], "id": np.arange(n),
                  # accelerations of the previous step (the force limit of dt; the
                  # symplectic scheme's first kick): gravity before the first step
                  "ax": self.gravity[0], "ay": self.gravity[1]}
        if d == 3:
            values.update(z=pos[:, 2], w=vel[:, 2], az=self.gravity[2])
        self.state.append(n, **values)
        self.next_id = n
        if self.openings is not None:
            self.openings.fill()
            self.created = 0            # the initial buffers are placed, not created by an inflow
        self.needs_initial_rates = self.scene["numerics"]["integrator"] == "symplectic"

    def _signed_distance(self, pos):
        n = len(pos)
        z = np.ascontiguousarray(pos[:, 2]) if self.dim == 3 else None
        # z-components None in 2D, as the step passes them: one compiled specialisation, not two
        rn, nx, ny, sx, sy, signed = (np.zeros(n) for _ in range(6))
        nz, sz = (np.zeros(n), np.zeros(n)) if self.dim == 3 else (None, None)
        walls.geometry(np.ascontiguousarray(pos[:, 0]), np.ascontiguousarray(pos[:, 1]), z, self.walls, self.h,
                       walls.Geometry(rn, nx, ny, nz, sx, sy, sz, signed))
        return signed

    @property
    def n(self) -> int:
        return self.state.n

    def fluid_mass(self, phase: int | None = None) -> float:
        """The mass of the fluid particles (buffer particles of open boundaries excluded), of one
        phase (its index) or all."""
        kind = self.state.get("kind")
        mass = self.state["mass"]
        mine = np.ones(mass.size, bool) if kind is None else kind == particles.FLUID
        if phase is not None:
            mine &= self.state["phase"] == phase
        return float(mass[mine].sum())

    def mass_balance(self) -> dict:
        """initial + inflow - outflow - final, which is zero to round-off (kg, per metre in 2D)."""
        final = self.fluid_mass()
        inflow, outflow = float(self.ledger[0]), float(self.ledger[1])
        book = {"initial": self.mass_initial, "inflow": inflow, "outflow": outflow, "final": final,
                "residual": self.mass_initial + inflow - outflow - final,
                "created": int(self.created), "removed": int(self.removed), "left_domain": int(self.escaped),
                # particles a hair inside a 2D wall moved back out (walls.put_back, WALL_SLACK)
                "put_back": int(self.walls.put_backs[0])}
        if len(self.phases) > 1:   # each phase alone: water and air cross the same openings
            book["phases"] = {}
            for k, name in enumerate(self.phases):
                m0, m_in, m_out = self.mass_initial_phase[k], float(self.ledger[2 + 2 * k]), float(self.ledger[3 + 2 * k])
                m = self.fluid_mass(k)
                book["phases"][name] = {"initial": m0, "inflow": m_in, "outflow": m_out, "final": m,
                                        "residual": m0 + m_in - m_out - m}
        return book

    def fields(self) -> dict[str, np.ndarray]:
        """The snapshot fields (the registry's persistent and output fields), pressure updated."""
        # gauge pressure: the background is left out (the next step recomputes p with it)
        eos.pressures(self.rho, self.phase, self.phase_rho0, self.phase_B, self.phase_gamma, 0.0, self.p)
        return self.state.snapshot_fields()

    def attrs(self, kind: str) -> dict:
        """Snapshot attributes: time, step, kind, and what a resume needs besides the fields."""
        if self._scene_attrs is None:       # the resolved scene, for a resume's check (sph/output.py)
            self._scene_attrs = output.scene_attrs(self.scene)
        return {"time": self.t, "step": self.step, "dt_ref": self.dt_ref, "kind": kind, "scene": self.scene["name"],
                "dimension": self.dim, "phases": ",".join(self.phases), "sph_version": __version__,
                "background_pressure": self.p_background,
                "next_id": self.next_id, "mass_initial": self.mass_initial,
                "mass_in": float(self.ledger[0]), "mass_out": float(self.ledger[1]),
                "created": self.created, "removed": self.removed, "left_domain": self.escaped,
                "put_back": int(self.walls.put_backs[0]),
                **{f"{key}_{name}": value for k, name in enumerate(self.phases)
                   for key, value in (("mass_initial", self.mass_initial_phase[k]),
                                      ("mass_in", float(self.ledger[2 + 2 * k])),
                                      ("mass_out", float(self.ledger[3 + 2 * k])))},
                **self._scene_attrs}

    def load_state(self, ds) -> None:
        """Replace the state by a snapshot's (for resume)."""
        self.state.load(ds)
        a = ds.attrs
        self.t = float(a["time"])
        self.step = int(a["step"])
        self.dt_ref = float(a["dt_ref"])
        self.next_id = int(a.get("next_id", int(self.state["id"].max(initial=-1)) + 1))
        self.mass_initial = float(a.get("mass_initial", self.fluid_mass()))
        self.ledger[:2] = [float(a.get("mass_in", 0.0)), float(a.get("mass_out", 0.0))]
        for k, name in enumerate(self.phases):
            self.mass_initial_phase[k] = float(a.get(f"mass_initial_{name}", self.fluid_mass(k)))
            self.ledger[2 + 2 * k] = float(a.get(f"mass_in_{name}", 0.0))
            self.ledger[3 + 2 * k] = float(a.get(f"mass_out_{name}", 0.0))
        self.created = int(a.get("created", 0))
        self.removed = int(a.get("removed", 0))
        self.escaped = int(a.get("left_domain", 0))
        self.walls.put_backs[0] = int(a.get("put_back", 0))
        self.needs_initial_rates = False

    # --------------------------------------------------------------- stepping
    def advance(self, t_stop: float, max_steps: int):
        """Up to max_steps Numba steps toward t_stop; returns (status, particle, steps).

        With open boundaries the buffers are refilled and emptied every K
        steps, K = ``OpenBoundaries.max_steps`` (no inflow row moves more
        than r0 in K steps), at the absolute steps K, 2K, ...: a fixed
        schedule, so the particles created, their identifiers and their
        order in the arrays do not depend on how a caller chunks the steps,
        and a resumed run stays bit for bit the uninterrupted one.
        """
        done = 0
        status, bad = integrators.RUNNING, -1
        every = self.openings.max_steps() if self.openings is not None else 0
        while done < max_steps:
            limit = max_steps - done
            if every:
                limit = min(limit, every - self.step % every)
            initialise = self.needs_initial_rates
            self.needs_initial_rates = False
            t, steps, status, bad, self.dt_ref = integrators.advance(
                *self._step_arguments(t_stop, limit, initialise))
            self._grow_neighbour_list()
            self.t = t
            self.step += steps
            done += steps
            if status not in (integrators.RUNNING, integrators.REACHED):
                break                       # keep the failing particle's index valid
            if every and steps and self.step % every == 0:
                self.openings.update()
            if status == integrators.REACHED:
                break
        return status, bad, done

    def _step_arguments(self, t_stop: float, limit: int, initialise: bool) -> tuple:
        """The arguments of ``integrators.advance`` for the current state, as ``advance`` passes them."""
        P = self.state.arrays()
        return (P, self.constants, integrators.terms(P, self.constants), self.walls, self.grid.group(),
                self._neighbour_list(), self.openings_group, self.ledger, float(self.t), float(t_stop), int(limit),
                bool(initialise), float(self.dt_ref))

    def _step_types(self) -> tuple:
        """The Numba types of ``integrators.advance``'s arguments for the current state."""
        return tuple(numba.typeof(a) for a in self._step_arguments(0.0, 1, False))

    def kernel_signature(self, types: tuple | None = None) -> str:
        """A short hash of the Numba types the step is compiled for (``integrators.advance``'s
        arguments): two simulations with the same signature share one compiled kernel set, so a
        caller can compile each distinct set once (``compile_kernels``) before many runs fan out."""
        return hashlib.sha1(repr(types or self._step_types()).encode()).hexdigest()[:12]

    def compile_kernels(self) -> dict:
        """Compile the step's kernels for this scene's types, or load them from Numba's cache
        (``SPH_NUMBA_CACHE``, else beside the sources), without taking a step: what ``sph
        compile`` and the workflow's ``sph_kernels`` rule run once per kernel set, so that the
        runs which follow load them instead of each compiling its own copy at the same time.
        Returns the signature, the seconds it took and whether anything was compiled."""
        start = wallclock.perf_counter()
        before = integrators.advance.stats.cache_misses.copy()
        types = self._step_types()
        integrators.advance.compile(types)
        return {"signature": self.kernel_signature(types), "seconds": round(wallclock.perf_counter() - start, 2),
                "compiled": integrators.advance.stats.cache_misses != before}

    def evaluate_rates(self) -> None:
        """Both halves of the right-hand side (8)-(10) at the current state, without a step.

        The link-cell sort, the wall geometry, the density rate and the accelerations are left
        in the state (``drho``, ``ax`` ...), as the solver applies them: for diagnostics that
        need the solver's own forces (``validation.benchmarks.turbulent_channel.bed_forces``).
        """
        P, C, W = self.state.arrays(), self.constants, self.walls
        NL = self._neighbour_list()
        L, _ = integrators.rates_density(P, C, integrators.terms(P, C), W, self.grid.group(), NL)
        integrators.rates_velocity(P, C, W, NL, L, 0.0)

    def _neighbour_list(self) -> integrators.NeighbourList | None:
        """The list buffer for the active particles, or None (off, or too many particles to encode)."""
        n = self.state.n
        if self.list_stride == 0 or self.state.capacity >= forces.MAX_LISTED_PARTICLES:
            return None
        need = self.state.capacity * self.list_stride
        if self._list_index.size < need:
            self._list_index = np.zeros(need, np.int32)
        return integrators.NeighbourList(self._list_index[: n * self.list_stride], self.state.arrays().listed,
                                         self.list_stride, self.list_reach ** 2)

    def _grow_neighbour_list(self) -> None:
        """A particle with more candidates than the stride scanned its cells: widen the list for the next chunk."""
        listed = self.state.get("listed")
        if listed is None or listed.size == 0:
            return
        most = int(listed.max())
        if most > self.list_stride:
            self.list_stride = int(1.25 * most) + 1

    def failure_message(self, status: int, bad: int) -> str:
        what = FAILURES[status]
        where = f"blow-up at step {self.step}, t = {self.t:.6g} s: {what}"
        if bad < 0:
            return where
        pos = ", ".join(f"{c:.4g}" for c in (self.x[bad], self.y[bad]) + ((self.z[bad],) if self.dim == 3 else ()))
        k = self.phase[bad]
        detail = f"particle {self.pid[bad]} ({self.phases[k]}) at ({pos}) m"
        if status == integrators.DENSITY:
            band = self.scene["numerics"]["density_band"]
            detail += (f", rho = {self.rho[bad]:.6g} kg/m3 = {self.rho[bad] / self.phase_rho0[k]:.4g} rho_0, "
                       f"allowed {1 - band:g}..{1 + band:g} rho_0")
        elif status == integrators.INSIDE_WALL:
            detail += f", {-self.signed[bad]:.3g} m inside the wall"
        return f"{where}; {detail}"


def versions() -> dict:
    return {"sph": __version__, "python": platform.python_version(), "numpy": np.__version__,
            "numba": numba.__version__}


class Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C: final snapshot, status "interrupted", resumable."""


class _StopRequests:
    """Ctrl-C and SIGTERM while a run loop is on: noted, acted on between chunks.

    Raising from the signal handler would land anywhere, e.g. inside a
    netCDF write, which leaves the library's lock held (the interrupt
    snapshot then waits on it forever) or a snapshot half counted.  So the
    handler only notes the request; the loop stops at its next safe point
    (after the chunk of steps, ~0.3 s) and writes the interrupt snapshot.
    A second Ctrl-C raises at once, for a loop that does not come back.
    """

    def __init__(self):
        self.signal = None
        self.previous = {}

    def _note(self, signum, frame):
        if self.signal is not None and signum == signal.SIGINT:
            raise KeyboardInterrupt
        self.signal = signum

    def __enter__(self):
        self.signal = None
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self.previous[sig] = signal.signal(sig, self._note)
            except ValueError:      # not the main thread: leave the signals alone
                pass
        return self

    def __exit__(self, *exc):
        for sig, handler in self.previous.items():
            signal.signal(sig, handler)
        self.previous = {}
        return False

    def check(self):
        if self.signal is not None:
            raise Terminated() if self.signal == signal.SIGTERM else KeyboardInterrupt()


def run_loop(sim: Simulation, t_end: float, attached=(), chunk_seconds: float = 0.3) -> callbacks.Loop:
    """Advance ``sim`` to ``t_end``, calling the attached callbacks (see ``sph.callbacks``).

    The loop lands exactly on every time a callback asks for; between them it
    takes chunks of steps sized to about ``chunk_seconds`` of wall time.
    Returns the ``Loop`` (status, message, wall time, pair interactions).
    """
    loop = callbacks.Loop(sim, t_end)
    attached = list(attached)
    wanted = [np.asarray(cb.times(sim), float) for cb in attached]
    events = _distinct(np.concatenate(wanted + [np.array([float(t_end)])]), float(t_end))
    events = events[(events > sim.t * (1 + 1e-12) + 1e-300) & (events <= t_end * (1 + 1e-12))]
    try:
        with _StopRequests() as requests:
            _loop(sim, loop, attached, wanted, events, requests, chunk_seconds)
    except KeyboardInterrupt:           # Ctrl-C, and SIGTERM through Terminated
        loop.status = "interrupted"
        loop.message = f"interrupted at step {sim.step}, t = {sim.t:.6g} s; continue with --resume"
    except OSError as e:                # a full disk, a folder gone: recorded with the reason, raised on
        loop.status = "failed"
        loop.message = f"stopped at step {sim.step}, t = {sim.t:.6g} s: {run_folder.os_reason(e)}"
        raise
    finally:
        if loop.status == "running":    # an exception other than an interrupt: record it as a failure
            loop.status, loop.message = "failed", f"stopped at step {sim.step}, t = {sim.t:.6g} s by an error"
        first = None
        for cb in attached:             # every callback finishes (the progress bar closes) even if one fails
            try:
                cb.finish(sim, loop)
            except Exception as e:
                first = first or e
        if first is not None:
            raise first
    return loop


def _distinct(times: np.ndarray, t_end: float) -> np.ndarray:
    """Sorted times with those within round-off of each other (``callbacks.lands_on``) taken as one,
    t_end where it is among them: two callbacks' 0.3 and 0.30000000000000004 are one landing, not a
    landing and a step of 5.6e-17 s (which moves the wall layer's velocities, see sph/boundaries.py)."""
    out = []
    for t in np.unique(times):
        if out and t - out[-1] <= 1e-12 * max(1.0, out[-1]):
            if t == t_end:
                out[-1] = t
            continue
        out.append(t)
    return np.array(out, float)


def _loop(sim, loop, attached, wanted, events, requests, chunk_seconds):
    """The chunks of run_loop, until the last event, a blow-up or a callback's stop."""
    chunk = 8
    k = 0
    while loop.status == "running":
        if k >= len(events):
            loop.status = "finished"
            break
        t_stop = float(events[k])
        c0 = wallclock.perf_counter()
        status, bad, steps = sim.advance(t_stop, chunk)
        dtc = wallclock.perf_counter() - c0
        loop.pairs += int(sim.pairs.sum())
        loop.particle_steps += sim.n * steps
        sim.pairs[:] = 0
        if steps:
            chunk = int(min(max(chunk * min(max(chunk_seconds / max(dtc, 1e-9), 0.5), 2.0), 1), 100000))
        if status == integrators.REACHED:
            for cb, times in zip(attached, wanted):
                if callbacks.lands_on(times, t_stop):
                    cb.at_time(sim, loop, t_stop)
            k += 1
        elif status != integrators.RUNNING:
            loop.status, loop.message = "blown_up", sim.failure_message(status, bad)
            for cb in attached:
                cb.failed(sim, loop)
            break
        for cb in attached:
            cb.after_chunk(sim, loop)
        requests.check()


class RunFailed(RuntimeError):
    """The machine stopped a run (a full or read-only disk, a folder removed): one line, and
    ``code`` the exit status (2 before the first step, 1 once the run was under way)."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


def _warn(message: str) -> None:
    print(f"sph: warning: {message}", file=sys.stderr)


def run(scene: dict, out_dir: Path, resume: bool = False, progress: bool | None = None,
        log=print, attach=(), overwrite: bool = False, warn=_warn) -> dict:
    """Run a resolved scene into out_dir; returns the run record also written to run.json.

    The folder is locked for the run (``sph.run_folder``); one that holds a run already is
    refused (``RunFolderError``) unless ``resume`` (continue it) or ``overwrite`` (replace it).
    An operating-system error (a full disk, no permission, the folder removed) ends the run with
    ``RunFailed``: temporary files removed, run.json ``failed`` with the reason where it can
    still be written, the snapshots kept for a resume once the cause is gone.
    ``attach``: further callbacks (after the snapshot writer, statistics and record).
    ``warn``: where one-line warnings go (a damaged snapshot skipped on resume).
    """
    folder = run_folder.RunFolder(out_dir)
    folder.acquire()
    progress_of = {"record": None, "started": False}
    try:
        return _run(folder, scene, resume, overwrite, progress, log, attach, warn, progress_of)
    except OSError as e:
        raise _record_failure(folder, scene, e, progress_of) from None
    finally:
        folder.release()


def _run(folder, scene, resume, overwrite, progress, log, attach, warn, progress_of) -> dict:
    out_dir = folder.path
    held = folder.holds_run()
    if held and not resume and not overwrite:
        raise run_folder.RunFolderError(
            f"run folder {out_dir} already holds a run ({held}); continue it with --resume, replace it with "
            f"--overwrite, or choose another --out")
    for line in caveats(scene):
        warn(line)
    sim = Simulation(scene)
    record_path = out_dir / "run.json"
    previous = {"steps": 0, "wall_time_s": 0.0, "pair_interactions": 0}
    t_end = float(scene["time"]["end"])
    times = callbacks.output_times(t_end, scene["time"]["output_interval"])
    written = 0
    stats = _run_statistics(sim)
    existing = output.snapshots(out_dir) if resume else []
    last = _newest_readable(existing, warn) if existing else None
    if resume and last is not None:
        path, ds = last
        recorded = _read_record(record_path, warn)
        _check_resumable_snapshot(ds, path, (recorded or {}).get("scene"), scene, out_dir)
        if ds.attrs.get("dimension", sim.dim) != sim.dim:
            raise ValueError(f"{path}: snapshot is {ds.attrs['dimension']}D, the scene is {sim.dim}D")
        try:
            sim.load_state(ds)
        except (KeyError, ValueError) as e:
            raise ValueError(f"--resume: {path} cannot be continued under this scene: {e}") from None
        folder.remove_temporary()
        (out_dir / "failed_state.nc").unlink(missing_ok=True)   # an earlier blow-up's, not this run's
        index = output.snapshot_index(path)
        written = index - 1 if ds.attrs["kind"] == "interrupt" else index
        if recorded:
            previous = {k: recorded.get(k, v) for k, v in previous.items()}
        if stats is not None:
            stats.load(out_dir)
        log(f"resuming {scene['name']} from {path.name} at t = {sim.t:.6g} s, step {sim.step}")
    else:
        folder.clear()                  # a new run: nothing of an earlier one stays beside it
        (out_dir / "snapshots").mkdir()
    writer = callbacks.SnapshotWriter(out_dir, times, written)
    record = {"scene": scene, "particles": sim.n, "dimension": sim.dim, "h": sim.h, "C_mu": sim.C_mu,
              "phases": sim.phases, "status": "running", "message": "", "versions": versions(),
              "threads": numba.get_num_threads()}
    progress_of["record"] = record
    if last is None:
        writer.write(sim, 0, "scheduled")
    elif written < len(times) and callbacks.lands_on(times[written:written + 1], sim.t):
        # interrupted exactly at an output time (e.g. during its write): the state is that
        # snapshot's, so it is written now as the scheduled one the loop will not land on again
        writer.at_time(sim, None, sim.t)

    attached = [writer]
    if stats is not None:
        attached.append(callbacks.Statistics(stats, out_dir, float(times[-1]), times))
    recorder = callbacks.RunRecord(record_path, record, previous, times)
    attached += [recorder, callbacks.Progress(scene["name"], t_end, progress), *attach]
    recorder.save(sim, callbacks.Loop(sim, t_end))

    progress_of["started"] = True
    run_loop(sim, t_end, attached)
    return recorder.record


def _newest_readable(paths: list[Path], warn):
    """(path, dataset) of the newest snapshot that reads back whole; a damaged one (truncated by a
    crash, a full disk) is reported, renamed ``*.nc.damaged`` (kept, out of the run's sequence)
    and the one before it taken.  RunFolderError where none reads."""
    damaged = []
    for path in reversed(paths):
        try:
            return path, output.read_snapshot(path)
        except output.DamagedSnapshot as e:
            target = path.with_name(path.name + ".damaged")
            os.replace(path, target)
            damaged.append(target.name)
            warn(f"{e}; renamed {target.name}, resuming from the snapshot before it")
    raise run_folder.RunFolderError(
        f"--resume: no snapshot in {paths[0].parent} reads back ({len(damaged)} damaged, renamed *.damaged); "
        f"start the run again with --overwrite")


def _read_record(path: Path, warn) -> dict | None:
    """run.json, or None where it is missing or not JSON (reported)."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        return None
    try:
        record = json.loads(text)
    except ValueError as e:
        warn(f"{path}: not valid JSON ({e}); checking the resume against the snapshot alone")
        return None
    return record if isinstance(record, dict) else None


def _check_resumable_snapshot(ds, path: Path, recorded_scene, scene: dict, out_dir: Path) -> None:
    """The scene of a resume against the snapshot's own (``scene_json``) and run.json's: either may
    differ from it in RESUMABLE_CHANGES only.  A snapshot without a scene (written before issue 25)
    and no run.json: nothing to check against, refused."""
    text = ds.attrs.get("scene_json")
    if text is None and recorded_scene is None:
        raise run_folder.RunFolderError(
            f"--resume: {path} does not say which scene it belongs to (written by an older sph) and "
            f"{out_dir / 'run.json'} is missing; the resume cannot be checked: start again with --overwrite")
    if text is not None:
        _check_resumable(json.loads(text), scene, path)
    if recorded_scene is not None:
        _check_resumable(recorded_scene, scene, out_dir / "run.json")


def _record_failure(folder, scene: dict, error: OSError, progress_of: dict) -> RunFailed:
    """The run stopped on an OSError: temporary files removed, run.json ``failed`` with the reason
    (rewritten in place where a new file cannot be made, e.g. on a full disk); the RunFailed."""
    folder.remove_temporary()
    started = progress_of["started"]
    record = progress_of["record"] or {"scene": scene, "status": "running", "message": "",
                                       "versions": versions()}
    reason = run_folder.os_reason(error)
    where = (f"stopped at step {record.get('steps', 0)}, t = {record.get('time', 0.0):.6g} s" if started
             else "stopped before the first step")
    message = f"{where}: {reason}"
    if record.get("status") == "failed" and record.get("message"):
        message = record["message"]          # the run loop's, with the step where it stopped
    record.update(status="failed", message=message)
    path = folder.path / "run.json"
    text = json.dumps(record, indent=2, default=float)
    try:
        output.write_json_atomic(path, text)
        noted = ""
    except OSError:
        try:                                 # in place: the old record's blocks take the new one
            with open(path, "r+" if path.exists() else "w") as f:
                f.write(text)
                f.truncate()
                f.flush()
                os.fsync(f.fileno())
            noted = ""
        except OSError as e:
            noted = f"; run.json could not be updated ({run_folder.os_reason(e)})"
    advice = ("once the cause is gone, continue with --resume" if folder.path.is_dir()
              else "the run folder is gone")
    return RunFailed(f"{message}{noted}; {advice}", 1 if started else 2)


# what a resume may change: how far the run goes, and the scene's prose (the snapshots' numbering
# follows the output interval, the state follows everything else)
RESUMABLE_CHANGES = ("time.end", "description")


def _scene_changes(old, new, path="") -> list[str]:
    """The dotted paths where two resolved scenes differ, with both values."""
    if isinstance(old, dict) and isinstance(new, dict):
        out = []
        for key in sorted(set(old) | set(new), key=str):
            out += _scene_changes(old.get(key), new.get(key), f"{path}.{key}" if path else str(key))
        return out
    if isinstance(old, (list, tuple)) and isinstance(new, (list, tuple)) and len(old) == len(new):
        out = []
        for k, (a, b) in enumerate(zip(old, new)):
            out += _scene_changes(a, b, f"{path}[{k}]")
        return out
    same = old == new or (isinstance(old, (int, float)) and isinstance(new, (int, float))
                          and not isinstance(old, bool) and float(old) == float(new))
    return [] if same else [f"{path} ({old!r} -> {new!r})"]


def _check_resumable(recorded: dict | None, scene: dict, source: Path) -> None:
    """A resume continues the recorded run: the scene may differ from the recorded one (run.json's,
    or the snapshot's own, ``source``) in ``RESUMABLE_CHANGES`` only (a resumed state read under
    another spacing, kernel or physics would run on as a different model without a word)."""
    if recorded is None:
        return
    try:
        # with the defaults of this version: an option added since the run was started, at
        # its default, is no change
        recorded = json.loads(json.dumps(resolve(recorded), default=float))
    except SceneError:
        pass
    changes = [c for c in _scene_changes(recorded, json.loads(json.dumps(scene, default=float)))
               if c.split(" ", 1)[0] not in RESUMABLE_CHANGES]
    if changes:
        raise ValueError(f"--resume: the scene differs from the run in {source}: "
                         f"{'; '.join(changes)}; only {', '.join(RESUMABLE_CHANGES)} may change on a resume "
                         f"(give the run's --set options again, or start a new --out)")


def _run_statistics(sim: Simulation):
    """The scene's in-run statistics accumulator, or None."""
    settings = sim.scene.get("statistics")
    if not settings:
        return None
    from .run_statistics import RunStatistics

    settings = {"start": 0.0, "normalisation": "shepard", **settings}
    dom = sim.scene["domain"]
    periodic = {a: (dom["lo"][a], dom["hi"][a]) for a in range(sim.dim) if dom["periodic"][a]}
    return RunStatistics(settings, sim.dim, sim.h, periodic, sim.kernel_name)
