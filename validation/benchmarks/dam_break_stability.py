"""Dam-break stability at the extremes (issue 5, item 4): the table in the report.

Each row is one run to 1 s of ``dam_break`` (or ``dam_break_obstacle_air``
for the density ratios) at a coarse resolution, changing one setting from
the scene's default (wall layer, Smagorinsky, delta-SPH 0.1 with the
hydrostatic correction; for the air case also the Colagrossi-Landrini
pressure term and c0_air from ``air_c0``):

- stability options: none (the paper's scheme), delta-SPH with and without
  the hydrostatic correction, the density floor, both;
- c0 = 10, 20, 40 x the largest speed (sqrt(2 g 2L) = 2.39 m/s: 24, 48, 96 m/s);
- the time-step factor (numerics.dt_factor) 1, 1.5, 2, 3, 4 (the scene schema's limit): the largest stable;
- the resolution r0 = L/10, L/20, L/40: the coarsest with a front in the band;
- the air/water density ratio 1/20 (the paper), 1/100, 1/1000 (real air):
  the scene's remedy (interface pressure term, c0_air = ``air_c0``), the
  pressure term of (8) instead, and c0_air = c0_water instead.

For every row: stable to 1 s, or the diagnostic that stopped it (step,
time, particle, value), or "too slow" when the row's wall-time cap ran out
first (the time step reached is given); the front errors against the
experimental band up to T = 2.7 (``validation.benchmarks.dam_break_front.front_errors``);
steps, wall time and the cost per particle step.  Separately, the cost of
each option per step on the bench block (``sph.bench``'s periodic lattice, 2D).

Row sets (``--rows``): ``full`` (every row, L/40 included: the workflow's
default profile at r0 = L/20 and config/paper.yaml's at L/40), ``default``
(17 rows: no hydrostatic-free delta-SPH, no L/40, the pressure term of (8)
only at 1/20) and ``quick`` (the smoke
profile: a few rows to 0.3 s).  Each row is capped at ``--max-wall``.

    python -m validation.benchmarks.dam_break_stability --out DIR [--spacing 0.0146] [--rows default|full|quick] [--max-wall 60]

writes DIR/stability.json (with an HTML table under "html").
"""
from __future__ import annotations

import argparse
import copy
import html
import json
import math
import time
from pathlib import Path

import numpy as np

from validation.benchmarks.dam_break_front import L, front_errors, run_case

# the largest speed as the scenes take it (c0 = 24 m/s = 10 u_max): sqrt(2 g H), the free-fall
# speed from the column height H = 2L, 2.39 m/s.  (Ritter's dry-bed front speed 2 sqrt(g H) would
# be 3.38 m/s; the largest particle speed measured: docs/findings/dam_break.md.)
U_MAX = math.sqrt(2.0 * 9.81 * 2 * L)
MAX_WALL = 90.0  # s per row: a row whose time step shrinks is reported as too slow, not waited for
DIFFUSION = "physics.density_diffusion={delta: 0.1, hydrostatic: true}"
C0_WATER = 24.0  # the scenes' water c0: 10 u_max
# the air's allowed compression under water-scale pressures rho_w u_max^2 (sph/scenes/dam_break_obstacle_air.yaml)
EPS_AIR = 0.05
ROW_SETS = ("quick", "default", "full")
# Numba threads of the rows: one.  The rows are small (200-1600 particles at L/10-L/20), and on a
# shared machine a parallel region waits for its slowest, descheduled thread (measured:
# docs/findings/solver.md).
ROW_THREADS = 1


def air_c0(ratio: float, u_max: float = U_MAX, eps: float = EPS_AIR) -> float:
    """c0_air = u_max sqrt(ratio / eps) for rho_w/rho_air = ratio: the air compressed by at most eps.

    Pressures at the interface are of order rho_w u_max^2 (impact, stagnation);
    they compress the air by rho_w u_max^2 / (rho_air c0_air^2).  1/20: 47.8 m/s
    (2 c0_water), 1/100: 107 m/s, 1/1000: 338 m/s (real air: 343 m/s).
    """
    return round(u_max * math.sqrt(ratio / eps), 1)


def rows(spacing: float, which: str = "default"):
    """(setting, value, scene, overrides) of every row of the row set ``which``."""
    if which not in ROW_SETS:
        raise ValueError(f"rows {which!r}: not one of {', '.join(ROW_SETS)}")
    full, quick = which == "full", which == "quick"
    s = [f"particles.spacing={spacing:.6g}"]
    out = [
        ("option", "none (the paper's scheme)", "dam_break", s + ["physics.density_diffusion=null"]),
        ("option", "delta-SPH 0.1 + hydrostatic (the scene's default)", "dam_break", s),
    ]
    if full:
        out.append(("option", "delta-SPH 0.1, no hydrostatic correction", "dam_break",
                    s + ["physics.density_diffusion={delta: 0.1, hydrostatic: false}"]))
    if not quick:
        out.append(("option", "density floor only", "dam_break",
                    s + ["physics.density_diffusion=null", "physics.density_floor=true"]))
    if full:
        out.append(("option", "delta-SPH + density floor", "dam_break", s + [DIFFUSION, "physics.density_floor=true"]))
    for k in (10, 20, 40):
        if quick and k == 40:
            continue
        c0 = round(k * U_MAX, 1) if k != 10 else C0_WATER  # 10 x: the scene's own 24 m/s
        out.append(("c0", f"c0 = {k} x u_max = {c0:g} m/s", "dam_break", s + ([f"phases.water.c0={c0}"] if k != 10 else [])))
    for f in ((1.5, 2.0) if quick else (1.0, 1.5, 2.0, 3.0, 4.0)):
        out.append(("dt_factor", f"dt_factor = {f:g}", "dam_break", s + ([f"numerics.dt_factor={f}"] if f != 1.0 else [])))
    for n in ((10, 20, 40) if full else (10, 20)):
        sp = [f"particles.spacing={L / n:.6g}"]
        out.append(("resolution", f"r0 = L/{n} = {L / n:.4g} m", "dam_break", s if sp == s else sp))
    air = "dam_break_obstacle_air"
    for ratio in ((20,) if quick else (20, 100, 1000)):
        rho = f"phases.air.rho0={1000.0 / ratio:g}"
        c_air = air_c0(ratio)
        out.append(("density_ratio", f"1/{ratio}: interface term, c0_air = {c_air:g} m/s (scene's remedy)", air,
                    s + [rho, f"phases.air.c0={c_air}"]))
        out.append(("density_ratio", f"1/{ratio}: interface term, c0_air = c0_water = {C0_WATER:g} m/s", air,
                    s + [rho, f"phases.air.c0={C0_WATER}"]))
        if ratio == 20 or full:
            out.append(("density_ratio", f"1/{ratio}: pressure term of (8), c0_air = {c_air:g} m/s", air,
                        s + [rho, f"phases.air.c0={c_air}", "physics.pressure_gradient=symmetric"]))
        if ratio == 1000:
            # air as the ideal gas it is (gamma 1.4, Colagrossi & Landrini 2003) and the floor on the
            # water alone (sph/density_diffusion.py); how far it runs: docs/findings/dam_break_obstacle.md
            out.append(("density_ratio", f"1/{ratio}: interface term, c0_air = {c_air:g} m/s, air gamma 1.4, "
                        "density floor on water only", air,
                        s + [rho, f"phases.air.c0={c_air}", "phases.air.gamma=1.4", "physics.density_floor=[water]"]))
        if ratio == 1000 and full:
            # the scene's density floor ratchets the trapped air's density up (it can compress, never
            # expand back below rho_0), so real air gets a row without it (docs/findings/dam_break_obstacle.md)
            out.append(("density_ratio", f"1/{ratio}: interface term, c0_air = {c_air:g} m/s, no density floor", air,
                        s + [rho, f"phases.air.c0={c_air}", "physics.density_floor=false"]))
    return out


def option_costs(particles=40_000, steps=20) -> dict:
    """Step time of the bench block (2D) with each stability option on alone."""
    from sph import bench, scene, simulation

    base = bench.bench_scene(2, particles, "base")
    variants = {"base": {}, "density_diffusion": {"density_diffusion": {"delta": 0.1, "hydrostatic": True}},
                "density_floor": {"density_floor": True}, "pressure_gradient=interface": {"pressure_gradient": "interface"}}
    out = {}
    for name, phys in variants.items():
        sc = copy.deepcopy(base)
        sc["physics"].update(phys)
        sim = simulation.Simulation(scene.resolve({k: v for k, v in sc.items()}, origin="bench"))
        rng = np.random.default_rng(1)
        sim.u[:] = 0.1 * rng.standard_normal(sim.n)
        sim.v[:] = 0.1 * rng.standard_normal(sim.n)
        sim.advance(1e9, 1)
        t0 = time.perf_counter()
        sim.advance(1e9, steps)
        out[name] = {"step_time_s": (time.perf_counter() - t0) / steps, "particles": sim.n}
    for name in out:
        out[name]["relative_to_base"] = out[name]["step_time_s"] / out["base"]["step_time_s"]
    return out


COLUMNS = ("setting", "value", "result", "t reached (s)", "front max excess / L", "front rms rel. error",
           "T at Z = 3 (exp. 2.70)", "particles", "steps", "wall s", "us / particle step")


def table_html(result: dict) -> str:
    from validation.report.tables import html_table

    body = []
    for r in result["rows"]:
        fe = r.get("front", {})
        cost = 1e6 * r["wall_time_s"] / max(r["steps"] * r["particles"], 1)
        body.append([str(v) for v in (
            r["setting"], r["value"], r["message"], _f(r["t_reached"]), _f(fe.get("max_excess_over_L")),
            _f(fe.get("rms_rel_error")), _f(fe.get("T_at_Z3")), r["particles"], r["steps"], _f(r["wall_time_s"]),
            _f(cost))])
    s = result["summary"]
    summary = "".join(f"<li>{html.escape(k)}: {html.escape(str(v))}</li>" for k, v in s.items())
    costs = "".join(f"<li>{html.escape(k)}: {v['step_time_s'] * 1e3:.2f} ms/step ({v['relative_to_base']:.2f} x base)</li>"
                    for k, v in result.get("option_costs", {}).items())
    return (f"<p>Row set '{html.escape(result.get('row_set', ''))}': r0 = {result['spacing']:g} m unless the row says "
            f"otherwise; to {result['t_end']:g} s; each row capped at {result.get('max_wall', MAX_WALL):g} s of wall time "
            "(a capped row reads 'too slow' with the time it reached). Wall times are from a shared machine: compare "
            "steps, and us per particle step only within one table.</p>"
            f"{html_table(COLUMNS, body)}<ul>{summary}</ul>"
            f"<p>Cost of each option on the bench block (2D periodic lattice, {result.get('bench_particles', '')} particles):</p><ul>{costs}</ul>")


def _f(v):
    return "" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.3g}"


def summarise(result_rows: list[dict]) -> dict:
    def stable(setting):
        return [r for r in result_rows if r["setting"] == setting and r["stable"]]

    dts = [float(r["value"].split("=")[1]) for r in stable("dt_factor")]
    tried_dt = [r["value"].split("=")[1].strip() for r in result_rows if r["setting"] == "dt_factor"]
    c0s = [r["value"].split("=")[1].split("x")[0].strip() for r in stable("c0")]
    res = [r for r in result_rows if r["setting"] == "resolution"]
    in_band = [r for r in res if r.get("front", {}).get("inside_band")]
    deviation = "; ".join(f"{r['value'].split('=')[1].strip()}: max excess {_f(r.get('front', {}).get('max_excess_over_L'))} L, "
                          f"T(Z=3) = {_f(r.get('front', {}).get('T_at_Z3'))}" for r in res)
    ratios = {}
    for r in result_rows:
        if r["setting"] == "density_ratio":
            key = r["value"].split(":")[0]
            ratios.setdefault(key, []).append(f"{r['value'].split(':', 1)[1].strip()}: "
                                              + ("stable" if r["stable"] else r["message"].split(";")[0]))
    out = {
        f"largest stable dt_factor (tried {', '.join(tried_dt)})": (
            "none stable" if not dts else f"{max(dts):g}" + (" (the largest tried)" if f"{max(dts):g}" == tried_dt[-1] else "")),
        "c0 / u_max stable to the end": ", ".join(c0s) if c0s else "none",
        "coarsest resolution with the front inside the band (T <= 2.7)": in_band[0]["value"] if in_band else
        f"none of the resolutions tried; deviation per resolution: {deviation}",
    }
    for key, v in ratios.items():
        out[f"density ratio {key}"] = " | ".join(v)
    return out


def study(spacing=0.0146, which="default", t_end=1.0, log=print, max_wall=MAX_WALL, partial=None,
          bench_particles=None, resume=False) -> dict:
    """The table; ``partial``: a path that receives the rows done so far after each row.

    ``resume``: reuse the rows of ``partial`` that ran the same scene with the same
    overrides to the same end time (finished rows only: a capped row is run again).
    """
    import numba

    if which == "quick":
        t_end = min(t_end, 0.3)
    threads = numba.get_num_threads()
    numba.set_num_threads(min(ROW_THREADS, threads))
    result_rows = []
    done = {}  # rows that are the same run (the scene's default appears once per setting) run once
    if resume and partial is not None and Path(partial).exists():
        old = json.loads(Path(partial).read_text())
        if old.get("t_end") == t_end:
            done = {(r["scene"], frozenset(r["overrides"])): r for r in old["rows"] if r.get("status") != "too_slow"}
            log(f"resuming: {len(done)} rows from {partial}")
    for setting, value, name, overrides in rows(spacing, which):
        key = (name, frozenset(overrides))
        if key not in done:
            r = run_case(name, overrides + [f"time.end={t_end}"], t_end, log=log, max_wall=max_wall)
            done[key] = {"stable": r["status"] == "stable", "status": r["status"], "message": r["message"],
                         "t_reached": r["t_reached"], "particles": r["particles"], "steps": r["steps"],
                         "wall_time_s": r["wall_time_s"], "mass_exact": r["mass_exact"]}
            if name == "dam_break" and len(r["t"]) > 2:
                done[key]["front"] = {k: v for k, v in front_errors(r["t"], r["front_x"]).items()
                                      if not isinstance(v, list)}
        row = {"setting": setting, "value": value, "scene": name, "overrides": overrides,
               **{k: v for k, v in done[key].items() if k not in ("setting", "value", "scene", "overrides")}}
        result_rows.append(row)
        if partial is not None:
            Path(partial).write_text(json.dumps({"spacing": spacing, "t_end": t_end, "rows": result_rows},
                                                indent=1, default=float))
    numba.set_num_threads(threads)  # the bench block below is large: all threads
    res = {"spacing": spacing, "t_end": t_end, "row_set": which, "max_wall": max_wall, "rows": result_rows,
           "summary": summarise(result_rows), "row_threads": min(ROW_THREADS, threads)}
    bench_n = bench_particles or (10_000 if which != "full" else 40_000)
    res["option_costs"] = option_costs(bench_n)
    res["bench_particles"] = bench_n
    res["html"] = table_html(res)
    return res


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m validation.benchmarks.dam_break_stability", description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True)
    p.add_argument("--spacing", type=float, default=0.0146)
    p.add_argument("--t-end", type=float, default=1.0)
    p.add_argument("--rows", choices=ROW_SETS, default="default")
    p.add_argument("--max-wall", type=float, default=MAX_WALL)
    p.add_argument("--resume", action="store_true", help="reuse the finished rows of DIR/stability_partial.json")
    a = p.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    res = study(a.spacing, a.rows, a.t_end, max_wall=a.max_wall, partial=out / "stability_partial.json", resume=a.resume)
    (out / "stability.json").write_text(json.dumps(res, indent=1, default=float))
    (out / "stability.html").write_text(f"<!doctype html><html><body>{res['html']}</body></html>")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
