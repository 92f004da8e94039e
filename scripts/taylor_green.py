"""Where a resolved vortex's kinetic energy goes: a 3D Taylor-Green vortex in a periodic box of water.

    .venv/bin/python scripts/taylor_green.py [--h-over 1.3 1.8] [--spacing 0.01] [--c0 2.0] [--end 3.0]
                                             [--set KEY.PATH=VALUE ...] [--shepard SECONDS] [--kernel-sums]

Issue 21: the turbulent channel's eddies die within half an H/u* (docs/findings/turbulent_channel.md).
Here the same water (rho0 1000, nu 1e-6, c0 2 m/s, the channel's Smagorinsky term and delta-SPH 0.1)
fills a periodic box of side L = 0.1 m (the channel's depth H) on the lattice of spacing r0, at rest
at the reference density, with the vortex

    u = A sin(k x) cos(k y) cos(k z),  v = -A cos(k x) sin(k y) cos(k z),  w = 0,   k = 2 pi / L,

A = 0.01 m/s (1.25 u* of the channel). It is divergence-free, so the continuum keeps the density and
loses its kinetic energy only to viscosity: at first E(t) = E0 exp(-2 nu 3 k^2 t), e-folding 42 s
at nu = 1e-6. Per output time, one JSON line: the kinetic energy per volume rho0 <|v|^2>/2, the
compression energy <p^2>/(2 rho0 c0^2) (the weakly compressible fluid's elastic energy, the only
reservoir besides the motion), the mean density and pressure, and the mean nearest-neighbour
distance in r0 (how far the lattice has disordered).

An experiment, not a benchmark: the cubic-spline kernel sum of a lattice rises as the lattice
disorders, and the more so the fewer its neighbours (``--kernel-sums`` prints it for jittered
lattices), so at h = 1.3 r0 the vortex, which disorders the lattice, compresses the box.
"""
import argparse
import json
import time

import numpy as np

from sph import kernel, scene, simulation

L = 0.1                      # m, the box's side: the channel's depth
AMPLITUDE = 0.01             # m/s: 1.25 u* of the channel


def box(r0: float, h_over: float, c0: float, end: float, extra: dict) -> dict:
    """The periodic box at rest (the resolved scene; ``extra`` deep-merged over it)."""
    raw = {"name": "taylor_green", "dimension": 3,
           "domain": {"lo": [0.0] * 3, "hi": [L] * 3, "periodic": [True] * 3},
           "particles": {"spacing": r0, "h_over_spacing": h_over},
           "phases": {"water": {"rho0": 1000.0, "mu": 1.0e-3, "c0": c0}},
           "fluid": [{"phase": "water", "lo": [0.0] * 3, "hi": [L] * 3}],
           "gravity": {"magnitude": 0.0},
           "physics": {"les": {"model": "smagorinsky"}, "density_diffusion": {"delta": 0.1}},
           "time": {"end": end, "output_interval": end}}
    for key, value in extra.items():
        node = raw
        *path, last = key.split(".")
        for part in path:
            node = node.setdefault(part, {})
        node[last] = value
    return scene.resolve(raw)


def nearest_mean(sim) -> float:
    """The mean distance from each particle to its nearest neighbour, in r0 (periodic, brute force
    in blocks)."""
    p = np.stack([sim.x, sim.y, sim.z], axis=1)
    out = np.empty(len(p))
    for s in range(0, len(p), 500):
        d = p[s:s + 500, None, :] - p[None, :, :]
        d -= L * np.round(d / L)
        r = np.sqrt((d ** 2).sum(-1))
        r[np.arange(r.shape[0]), np.arange(s, s + r.shape[0])] = np.inf
        out[s:s + 500] = r.min(axis=1)
    return float(out.mean() / sim.r0)


def record(sim, c0: float) -> dict:
    f = sim.fields()
    rho0 = 1000.0
    return {"t": round(float(sim.t), 6),
            "kinetic": float(0.5 * rho0 * np.mean(f["u"] ** 2 + f["v"] ** 2 + f["w"] ** 2)),
            "compression": float(np.mean(f["p"] ** 2) / (2 * rho0 * c0 ** 2)),
            "rho_mean": float(np.mean(f["rho"])), "p_mean": float(np.mean(f["p"])),
            "nearest_r0": nearest_mean(sim)}


def kernel_sum(points, weights, h: float, period: float, kind=kernel.CUBIC_SPLINE) -> np.ndarray:
    """sum_b weights_b W_ab at every point (3D, periodic with ``period`` on each axis, brute force in
    blocks; W from sph/kernel.py)."""
    out = np.empty(len(points))
    for s in range(0, len(points), 500):
        d = points[s:s + 500, None, :] - points[None, :, :]
        d -= period * np.round(d / period)
        q = np.sqrt((d ** 2).sum(-1)) / h
        out[s:s + 500] = kernel.shape_on(q, kind) @ weights * kernel.sigma(3, kind) / h ** 3
    return out


def shepard(sim) -> None:
    """The density re-initialised with a Shepard filter (Colagrossi & Landrini 2003, J. Comput. Phys.
    191, 448): rho_a = sum_b m_b W_ab / sum_b (m_b / rho_b) W_ab, which is rho on any arrangement of
    a uniform density, so the kernel sum's rise with disorder no longer enters it. Done here by the
    script between the solver's steps (numpy): an experiment, not a solver option."""
    p = np.stack([sim.x, sim.y, sim.z], axis=1)
    h = sim.r0 * sim.scene["particles"]["h_over_spacing"]
    kind = kernel.code(sim.scene["particles"].get("kernel", "cubic_spline"))
    sim.rho[:] = kernel_sum(p, sim.mass, h, L, kind) / kernel_sum(p, sim.mass / sim.rho, h, L, kind)


def run(r0: float, h_over: float, c0: float, end: float, every: float, extra: dict,
        shepard_every: float | None = None) -> list[dict]:
    sim = simulation.Simulation(box(r0, h_over, c0, end, extra))
    k = 2 * np.pi / L
    sim.u[:] = AMPLITUDE * np.sin(k * sim.x) * np.cos(k * sim.y) * np.cos(k * sim.z)
    sim.v[:] = -AMPLITUDE * np.cos(k * sim.x) * np.sin(k * sim.y) * np.cos(k * sim.z)
    sim.w[:] = 0.0
    out = [record(sim, c0)]
    t0 = time.perf_counter()
    chunk = every if shepard_every is None else shepard_every
    stops = np.arange(chunk, end + 0.5 * chunk, chunk)
    for t in stops:
        status, bad, _ = sim.advance(float(t), 10 ** 9)
        if bad >= 0:
            raise RuntimeError(sim.failure_message(status, bad))
        if shepard_every is not None:
            shepard(sim)
        if abs(t / every - round(t / every)) < 1e-6:
            out.append(record(sim, c0))
    out[-1]["wall_s"] = round(time.perf_counter() - t0, 1)
    return out


def kernel_sums(h_over: float, jitters=(0.0, 0.1, 0.2, 0.3), n=12, seed=1) -> dict:
    """The mean cubic-spline kernel sum sum_b m W_ab of a periodic n^3 lattice (r0 = 1, m = 1: the
    continuum's 1) whose points are moved by up to ``jitter`` r0 per axis."""
    rng = np.random.default_rng(seed)
    g = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), -1).reshape(-1, 3).astype(float)
    return {jitter: float(kernel_sum(g + jitter * rng.uniform(-1, 1, g.shape), np.ones(len(g)), h_over, n).mean())
            for jitter in jitters}


def main() -> None:
    a = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    a.add_argument("--h-over", type=float, nargs="+", default=[1.3, 1.8])
    a.add_argument("--spacing", type=float, default=0.01)
    a.add_argument("--c0", type=float, default=2.0)
    a.add_argument("--end", type=float, default=3.0)
    a.add_argument("--every", type=float, default=0.25)
    a.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                   help="a scene value over the box's, e.g. physics.les=null (JSON values)")
    a.add_argument("--kernel-sums", action="store_true", help="the jittered lattices' kernel sums instead")
    a.add_argument("--shepard", type=float, metavar="SECONDS",
                   help="re-initialise the density with a Shepard filter every SECONDS (shepard)")
    args = a.parse_args()
    if args.kernel_sums:
        for h in args.h_over:
            print(json.dumps({"h_over_r0": h, "kernel_sum_by_jitter": kernel_sums(h)}), flush=True)
        return
    extra = {}
    for item in args.set:
        key, _, value = item.partition("=")
        extra[key] = json.loads(value)
    for h in args.h_over:
        for row in run(args.spacing, h, args.c0, args.end, args.every, extra, args.shepard):
            print(json.dumps({"h_over_r0": h, "r0": args.spacing, "c0": args.c0, "shepard_s": args.shepard,
                              **extra, **row}), flush=True)


if __name__ == "__main__":
    main()
