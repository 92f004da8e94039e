"""The run loop: particles from a scene, chunks of Numba steps, snapshots, checks, resume.

``Simulation(scene)`` turns a resolved scene into plain arrays (structure of
arrays, sorted by link cell every step) and constants; ``run(out_dir)``
advances it to ``time.end``, writing a snapshot at every output time, and
records ``run.json``.  Python only sees chunks of steps (about a quarter of a
second each), so progress, interrupts and output cost nothing per step.

Blow-up detection (inside the Numba loop, every step): a non-finite value,
a density outside rho_0 (1 +- numerics.density_band), a particle inside a
wall, a time step below 1e-3 of the first one.  The run stops with a message
naming step, time and particle; the last good snapshot stays, and the bad
state goes to ``failed_state.nc`` for inspection.  Ctrl-C writes a snapshot
of the current state (kind "interrupt") before exiting; ``resume`` continues
from the newest snapshot and reproduces an uninterrupted run exactly (the
state in a snapshot is the whole state: dt is recomputed from it).
"""
from __future__ import annotations

import json
import math
import platform
import sys
import time as wallclock
from pathlib import Path

import numba
import numpy as np

from . import __version__, boundaries, eos, integrators, kernel, neighbours, output, viscosity, walls
from .neighbours import CellGrid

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
    """g rotated by the slope: (g sin(theta), -g cos(theta), 0); flow down the slope is +x."""
    g = scene["gravity"]["magnitude"]
    th = math.radians(scene["gravity"]["slope_deg"])
    return np.array([g * math.sin(th), -g * math.cos(th), 0.0])


def lattice_block(lo, hi, r0):
    """Cell-centred lattice filling [lo, hi] with spacing as close to r0 as divides it exactly."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    counts = np.maximum(1, np.round((hi - lo) / r0)).astype(int)
    spacing = (hi - lo) / counts
    axes = [lo[a] + (np.arange(counts[a]) + 0.5) * spacing[a] for a in range(lo.size)]
    pts = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)
    return pts, float(np.prod(spacing))


class Simulation:
    """A scene's particles and constants, ready to advance."""

    def __init__(self, scene: dict):
        self.scene = scene
        self.dim = d = scene["dimension"]
        self.r0 = scene["particles"]["spacing"]
        self.h = self.r0 * scene["particles"]["h_over_spacing"]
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
        self.segments, self.planes, self.boxes = walls.pack(scene["walls"]["geometry"], d)
        self.treatment = boundaries.TREATMENTS[scene["walls"]["treatment"]]
        if self.segments.size + self.planes.size + self.boxes.size == 0:
            self.treatment = boundaries.NONE
        phys = scene["physics"]
        self.C_mu = viscosity.constant(d, scene["particles"]["h_over_spacing"], phys["lattice_correction"])
        self.les = phys["les"]
        self.C_S = float(self.les.get("C_S", 0.01)) if self.les else 0.0
        av = phys["artificial_viscosity"]
        self.av_alpha = float(av["alpha"]) if av else None
        self.c_max = float(self.phase_c0.max())
        form = phys["continuity"] or ("volume" if len(self.phases) > 1 else "mass")
        self.volume_form = form == "volume"
        # Colagrossi & Landrini (2003) pressure term (forces.momentum); None: (8) as printed
        self.interface_form = True if phys["pressure_gradient"] == "interface" else None
        dd = phys["density_diffusion"]  # delta-SPH (see density_diffusion); None: off
        self.diffusion = 2.0 * float(dd["delta"]) * self.h if dd else None
        hydro = bool(dd and dd.get("hydrostatic", True))  # Fourtakas et al. (2019) by default
        self.phase_rho0_over_c02 = self.phase_rho0 / self.phase_c0**2 * (1.0 if hydro else 0.0)
        self.density_floor = True if phys["density_floor"] else None
        self.table = walls.support_table(d)
        self.psi_n, self.psi_t = walls.gradient_deficit_tables(d)
        self.t = 0.0
        self.step = 0
        self.dt_ref = 0.0
        self._make_particles()

    # ------------------------------------------------------------------ state
    def _make_particles(self):
        d, r0 = self.dim, self.r0
        pos, mass, rho, phase = [], [], [], []
        g_perp = -self.gravity[1]
        for block in self.scene["fluid"]:
            k = self.phases.index(block["phase"])
            pts, vol = lattice_block(block["lo"], block["hi"], r0)
            rho_b = np.full(len(pts), self.phase_rho0[k])
            if "hydrostatic_surface" in block:
                pressure = self.phase_rho0[k] * g_perp * np.maximum(block["hydrostatic_surface"] - pts[:, 1], 0.0)
                rho_b = np.array([eos.tait_density(p, self.phase_rho0[k], self.phase_B[k], self.phase_gamma[k])
                                  for p in pressure])
            pos.append(pts)
            rho.append(rho_b)
            mass.append(rho_b * vol)
            phase.append(np.full(len(pts), k))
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
            for b in self.boxes:
                keep &= ~np.all((pos[:, :d] > b[:d] - 0.5 * r0) & (pos[:, :d] < b[3:3 + d] + 0.5 * r0), axis=1)
        if not keep.any():
            raise ValueError("every particle of the scene lies inside a wall")
        self.x = np.ascontiguousarray(pos[keep, 0])
        self.y = np.ascontiguousarray(pos[keep, 1])
        self.z = np.ascontiguousarray(pos[keep, 2]) if d == 3 else None
        n = self.x.size
        self.u = np.zeros(n)
        self.v = np.zeros(n)
        self.w = np.zeros(n) if d == 3 else None
        self.rho = np.concatenate(rho)[keep]
        self.mass = np.concatenate(mass)[keep]
        self.phase = np.concatenate(phase)[keep].astype(np.int64)
        self.pid = np.arange(n, dtype=np.int64)
        self._allocate()

    def _signed_distance(self, pos):
        n = len(pos)
        z = np.ascontiguousarray(pos[:, 2]) if self.dim == 3 else None
        out = [np.zeros(n) for _ in range(7)]
        signed = np.zeros(n)
        walls.geometry(np.ascontiguousarray(pos[:, 0]), np.ascontiguousarray(pos[:, 1]), z,
                       self.segments, self.planes, self.boxes, self.h, self.table,
                       out[0], out[1], out[2], out[3], out[4], out[5], out[6], signed)
        return signed

    def _allocate(self):
        n, d = self.x.size, self.dim
        f = lambda: np.zeros(n)
        self.ax, self.ay, self.drho, self.p, self.mu_eff = f(), f(), f(), f(), f()
        self.az = f() if d == 3 else None
        self.rn, self.nxw, self.nyw, self.sx, self.sy, self.signed = f(), f(), f(), f(), f(), f()
        self.rn[:] = np.inf
        self.signed[:] = np.inf
        self.nzw = f() if d == 3 else None
        self.sz = f() if d == 3 else None
        self.nu_t = f() if self.les else None
        layer = self.treatment in (boundaries.WALL_LAYER, boundaries.FREE_SLIP)
        self.div_t = f() if layer else None
        # pressure part of the acceleration, for the wall's gradient correction
        self.apx = f() if layer else None
        self.apy = f() if layer else None
        self.apz = f() if layer and d == 3 else None
        self.pairs = np.zeros(n, np.int64)
        self.tmpf = f()
        self.tmpi = np.zeros(n, np.int64)
        # accelerations of the previous step (the force limit of dt; the
        # symplectic scheme's first kick); gravity before the first step
        for comp, g in zip((self.ax, self.ay, self.az), self.gravity):
            if comp is not None:
                comp[:] = g
        self.needs_initial_rates = self.scene["numerics"]["integrator"] == "symplectic"

    @property
    def n(self) -> int:
        return self.x.size

    def fields(self) -> dict[str, np.ndarray]:
        """Current particle fields in snapshot order, pressure updated from density."""
        eos.pressures(self.rho, self.phase, self.phase_rho0, self.phase_B, self.phase_gamma, self.p)
        out = {"x": self.x, "y": self.y}
        if self.dim == 3:
            out["z"] = self.z
        out.update(u=self.u, v=self.v)
        if self.dim == 3:
            out["w"] = self.w
        out.update(rho=self.rho, p=self.p, mass=self.mass, phase=self.phase, id=self.pid)
        # extensions: what a resumed run needs to continue exactly
        out.update(ax=self.ax, ay=self.ay)
        if self.dim == 3:
            out["az"] = self.az
        if self.nu_t is not None:
            out["nu_t"] = self.nu_t
        return out

    def load_state(self, ds) -> None:
        """Replace the state by a snapshot's (for resume)."""
        self.x = ds["x"].values.astype(float).copy()
        self.y = ds["y"].values.astype(float).copy()
        self.z = ds["z"].values.astype(float).copy() if self.dim == 3 else None
        self.u = ds["u"].values.astype(float).copy()
        self.v = ds["v"].values.astype(float).copy()
        self.w = ds["w"].values.astype(float).copy() if self.dim == 3 else None
        self.rho = ds["rho"].values.astype(float).copy()
        self.mass = ds["mass"].values.astype(float).copy()
        self.phase = ds["phase"].values.astype(np.int64).copy()
        self.pid = ds["id"].values.astype(np.int64).copy()
        self.t = float(ds.attrs["time"])
        self.step = int(ds.attrs["step"])
        self.dt_ref = float(ds.attrs["dt_ref"])
        self._allocate()
        self.needs_initial_rates = False
        for name, arr in (("ax", self.ax), ("ay", self.ay), ("az", self.az), ("nu_t", self.nu_t)):
            if arr is not None:
                arr[:] = ds[name].values

    # --------------------------------------------------------------- stepping
    def advance(self, t_stop: float, max_steps: int):
        """Up to max_steps Numba steps toward t_stop; returns (status, particle, steps)."""
        initialise = self.needs_initial_rates
        self.needs_initial_rates = False
        g = self.grid
        hb = self.h  # wall-layer thickness h_b = h = 1.3 r0 (the paper)
        D_rep = float(self.scene["walls"].get("repulsive_strength", 0.0))
        t, steps, status, bad, self.dt_ref = integrators.advance(
            self.x, self.y, self.z, self.u, self.v, self.w, self.rho, self.mass, self.phase, self.pid,
            self.ax, self.ay, self.az, self.drho, self.p, self.mu_eff, self.nu_t,
            self.rn, self.nxw, self.nyw, self.nzw, self.sx, self.sy, self.sz, self.signed, self.div_t,
            self.pairs, self.tmpf, self.tmpi,
            g.lo, g.width, g.n, g.periodic, g.length, g.k,
            self.treatment, self.segments, self.planes, self.boxes, self.table, hb, self.r0, D_rep,
            self.h, kernel.sigma(self.dim), self.C_mu, self.av_alpha, self.c_max, self.C_S, self.gravity,
            self.phase_rho0, self.phase_B, self.phase_gamma, self.phase_mu, self.phase_nu,
            self.diffusion, self.phase_c0, self.phase_rho0_over_c02, self.density_floor,
            integrators.INTEGRATORS[self.scene["numerics"]["integrator"]], self.c_max,
            float(self.scene["numerics"]["dt_factor"]), float(self.scene["numerics"]["density_band"]),
            self.dt_ref, self.t, t_stop, max_steps, initialise,
            True if self.volume_form else None, self.apx, self.apy, self.apz, self.psi_n, self.psi_t,
            self.interface_form)
        self.t = t
        self.step += steps
        return status, bad, steps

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


def _output_times(scene: dict) -> np.ndarray:
    end, every = scene["time"]["end"], scene["time"]["output_interval"]
    k = np.arange(1, int(math.floor(end / every * (1 + 1e-12))) + 1)
    times = k * every
    if times.size == 0 or times[-1] < end * (1 - 1e-12):
        times = np.append(times, end)
    return times


def run(scene: dict, out_dir: Path, resume: bool = False, progress: bool | None = None,
        log=print) -> dict:
    """Run a resolved scene into out_dir; returns the run record also written to run.json."""
    out_dir = Path(out_dir)
    sim = Simulation(scene)
    record_path = out_dir / "run.json"
    previous = {"steps": 0, "wall_time_s": 0.0, "pair_interactions": 0}
    times = _output_times(scene)
    next_out = 0
    stats = _run_statistics(sim)
    existing = output.snapshots(out_dir)
    if resume and existing:
        last = output.read_snapshot(existing[-1])
        if last.attrs.get("dimension", sim.dim) != sim.dim:
            raise ValueError(f"{existing[-1]}: snapshot is {last.attrs['dimension']}D, the scene is {sim.dim}D")
        sim.load_state(last)
        index = int(existing[-1].stem.split("_")[1])
        next_out = index - 1 if last.attrs["kind"] == "interrupt" else index
        if record_path.exists():
            previous = {k: json.loads(record_path.read_text()).get(k, v) for k, v in previous.items()}
        if stats is not None:
            stats.load(out_dir)
        log(f"resuming {scene['name']} from {existing[-1].name} at t = {sim.t:.6g} s, step {sim.step}")
    else:
        if existing:
            for f in existing:
                f.unlink()
        _write(sim, out_dir, 0, "scheduled")

    record = {"scene": scene, "particles": sim.n, "dimension": sim.dim, "h": sim.h, "C_mu": sim.C_mu,
              "phases": sim.phases, "status": "running", "message": "", "versions": versions(),
              "threads": numba.get_num_threads()}
    _save_record(record_path, record, sim, previous, 0.0, 0)

    show = sys.stderr.isatty() if progress is None else progress
    bar = None
    if show:
        from tqdm import tqdm
        bar = tqdm(total=float(scene["time"]["end"]), initial=sim.t, unit="s(sim)", desc=scene["name"],
                   bar_format="{desc}: {percentage:3.0f}%|{bar}| t={n:.4g}/{total:.4g} s [{elapsed}<{remaining}{postfix}]")
    start = wallclock.perf_counter()
    steps0 = sim.step
    pairs_total = 0
    chunk = 8
    status_text, message = "finished", ""
    samples = stats.sample_times(float(times[-1])) if stats is not None else np.zeros(0)
    samples = samples[samples > sim.t + 1e-12 * max(1.0, sim.t)]
    next_sample = 0
    try:
        while next_out < len(times):
            t_stop = float(times[next_out])
            sampling = next_sample < len(samples) and samples[next_sample] <= t_stop * (1 + 1e-12)
            if sampling:
                t_stop = float(samples[next_sample])
            c0 = wallclock.perf_counter()
            status, bad, steps = sim.advance(t_stop, chunk)
            dtc = wallclock.perf_counter() - c0
            pairs_total += int(sim.pairs.sum())
            sim.pairs[:] = 0
            if steps:
                chunk = int(min(max(chunk * min(max(0.3 / max(dtc, 1e-9), 0.5), 2.0), 1), 100000))
            if bar is not None:
                bar.update(sim.t - bar.n)
                bar.set_postfix_str(f"{(sim.step - steps0) / (wallclock.perf_counter() - start):.0f} steps/s")
            if status == integrators.REACHED:
                if sampling:
                    stats.sample(sim, sim.t)
                    next_sample += 1
                if abs(sim.t - times[next_out]) <= 1e-12 * max(1.0, sim.t):
                    next_out += 1
                    _write(sim, out_dir, next_out, "scheduled")
                    if stats is not None:
                        stats.write(out_dir)
            elif status != integrators.RUNNING:
                message = sim.failure_message(status, bad)
                status_text = "blown_up"
                output.write_snapshot(out_dir / "failed_state.nc", _finite(sim.fields()), _attrs(sim, "failed"))
                break
    except KeyboardInterrupt:
        _write(sim, out_dir, next_out + 1, "interrupt")
        if stats is not None:
            stats.write(out_dir)
        status_text, message = "interrupted", f"interrupted at step {sim.step}, t = {sim.t:.6g} s; continue with --resume"
    finally:
        if bar is not None:
            bar.close()
    wall = wallclock.perf_counter() - start
    record.update(status=status_text, message=message)
    return _save_record(record_path, record, sim, previous, wall, pairs_total, sim.step - steps0)


def _run_statistics(sim: Simulation):
    """The scene's in-run statistics accumulator, or None."""
    settings = sim.scene.get("statistics")
    if not settings:
        return None
    from .run_statistics import RunStatistics

    settings = {"start": 0.0, "normalisation": "shepard", **settings}
    dom = sim.scene["domain"]
    periodic = {a: (dom["lo"][a], dom["hi"][a]) for a in range(sim.dim) if dom["periodic"][a]}
    return RunStatistics(settings, sim.dim, sim.h, periodic)


def _finite(fields):
    return {k: np.nan_to_num(v) if v.dtype.kind == "f" else v for k, v in fields.items()}


def _attrs(sim: Simulation, kind: str) -> dict:
    return {"time": sim.t, "step": sim.step, "dt_ref": sim.dt_ref, "kind": kind, "scene": sim.scene["name"],
            "dimension": sim.dim, "phases": ",".join(sim.phases), "sph_version": __version__}


def _write(sim: Simulation, out_dir: Path, index: int, kind: str) -> None:
    output.write_snapshot(output.snapshot_path(out_dir, index), sim.fields(), _attrs(sim, kind))


def _save_record(path, record, sim, previous, wall, pairs, steps=0):
    total_wall = previous["wall_time_s"] + wall
    record.update(
        steps=sim.step, time=sim.t, dt_first=sim.dt_ref,
        wall_time_s=total_wall,
        pair_interactions=previous["pair_interactions"] + pairs,
        pair_interactions_per_second=(pairs / wall) if wall > 0 else 0.0,
        particle_steps_per_second=(sim.n * steps / wall) if wall > 0 else 0.0,
        steps_per_second=(steps / wall) if wall > 0 else 0.0,
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    output.write_json_atomic(path, json.dumps(record, indent=2, default=float))
    return record
