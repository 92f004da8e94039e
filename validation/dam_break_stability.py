"""Dam-break stability at the extremes (issue 5, item 4): the table in the report.

Each row is one run to 1 s of ``dam_break`` (or ``dam_break_obstacle_air``
for the density ratios) at a coarse resolution, changing one setting from
the scene's default (wall layer, Smagorinsky, delta-SPH 0.1 with the
hydrostatic correction):

- stability options: none (the paper's scheme), delta-SPH with and without
  the hydrostatic correction, the density floor, both;
- c0 = 10, 20, 40 x the largest speed (2 sqrt(g 2L) = 2.39 m/s: 24, 48, 96 m/s);
- the time-step factor (numerics.dt_factor) 1, 1.5, 2, 3: the largest stable;
- the resolution r0 = L/10, L/20, L/40: the coarsest with a front in the band;
- the air/water density ratio 1/20 (the paper), 1/100, 1/1000 (real air),
  with air c0 = water c0, and for 1/1000 also with the air c0 raised so that
  B_air = B_water (sqrt(1000) x; a "different sound speed per phase").

For every row: stable to 1 s, or the diagnostic that stopped it (step,
time, particle, value); the front errors against the experimental band up
to T = 2.7 (``validation.dam_break.front_errors``); steps and wall time.
Separately, the cost of each option per step on the bench block
(``sph.bench``'s periodic lattice, 2D).

    python -m validation.dam_break_stability --out DIR [--spacing 0.0073] [--quick]

writes DIR/stability.json (with an HTML table under "html").  ``--quick``
(the smoke profile) runs to 0.3 s and skips the expensive rows.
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

from validation.dam_break import L, front_errors, run_case

U_MAX = 2.0 * math.sqrt(9.81 * 2 * L)  # the largest speed: the dry-bed front speed 2 sqrt(g H), H = 2L
MAX_WALL = 90.0  # s per row: a row whose time step shrinks is reported as too slow, not waited for
DIFFUSION = "physics.density_diffusion={delta: 0.1, hydrostatic: true}"


def rows(spacing: float, quick: bool):
    s = [f"particles.spacing={spacing}"]
    out = [
        ("option", "none (the paper's scheme)", "dam_break", s + ["physics.density_diffusion=null"]),
        ("option", "delta-SPH 0.1 + hydrostatic (default)", "dam_break", s + [DIFFUSION]),
        ("option", "delta-SPH 0.1, no hydrostatic correction", "dam_break",
         s + ["physics.density_diffusion={delta: 0.1, hydrostatic: false}"]),
        ("option", "density floor only", "dam_break", s + ["physics.density_diffusion=null", "physics.density_floor=true"]),
        ("option", "delta-SPH + density floor", "dam_break", s + [DIFFUSION, "physics.density_floor=true"]),
    ]
    for k in (10, 20, 40):
        if quick and k == 40:
            continue
        c0 = round(k * U_MAX, 1)
        out.append(("c0", f"c0 = {k} x u_max = {c0:g} m/s", "dam_break", s + [f"phases.water.c0={c0}"]))
    for f in (1.0, 1.5, 2.0, 3.0):
        out.append(("dt_factor", f"dt_factor = {f:g}", "dam_break", s + [f"numerics.dt_factor={f}"]))
    for n in (10, 20, 40):
        if quick and n == 40:
            continue
        out.append(("resolution", f"r0 = L/{n} = {L / n:.4g} m", "dam_break", [f"particles.spacing={L / n}"]))
    c_w = 24.0
    for ratio in (20, 100, 1000):
        out.append(("density_ratio", f"air rho_0 = 1/{ratio} water, c0_air = c0_water", "dam_break_obstacle_air",
                    s + [f"phases.air.rho0={1000.0 / ratio}"]))
    if not quick:
        c_air = round(c_w * math.sqrt(1000.0), 1)
        out.append(("density_ratio", f"air rho_0 = 1/1000 water, c0_air = {c_air:g} m/s (B_air = B_water)",
                    "dam_break_obstacle_air", s + ["phases.air.rho0=1.0", f"phases.air.c0={c_air}"]))
    return out


def option_costs(particles=40_000, steps=20) -> dict:
    """Step time of the bench block (2D) with each stability option on alone."""
    from sph import bench, scene, simulation

    base = bench.bench_scene(2, particles, "base")
    variants = {"base": {}, "density_diffusion": {"density_diffusion": {"delta": 0.1, "hydrostatic": True}},
                "density_floor": {"density_floor": True}}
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


def table_html(result: dict) -> str:
    head = ("<tr><th>setting</th><th>value</th><th>result</th><th>front max excess / L</th><th>front rms rel. error</th>"
            "<th>T at Z = 3 (exp. 2.70)</th><th>particles</th><th>steps</th><th>wall s</th></tr>")
    body = []
    for r in result["rows"]:
        fe = r.get("front", {})
        body.append("<tr>" + "".join(f"<td>{html.escape(str(v))}</td>" for v in (
            r["setting"], r["value"], r["message"], _f(fe.get("max_excess_over_L")), _f(fe.get("rms_rel_error")),
            _f(fe.get("T_at_Z3")), r["particles"], r["steps"], _f(r["wall_time_s"]))) + "</tr>")
    s = result["summary"]
    summary = "".join(f"<li>{html.escape(k)}: {html.escape(str(v))}</li>" for k, v in s.items())
    costs = "".join(f"<li>{html.escape(k)}: {v['step_time_s'] * 1e3:.2f} ms/step ({v['relative_to_base']:.2f} x base)</li>"
                    for k, v in result.get("option_costs", {}).items())
    return (f"<p>r0 = {result['spacing']:g} m unless the row says otherwise; to {result['t_end']:g} s.</p>"
            f"<table>{head}{''.join(body)}</table><ul>{summary}</ul>"
            f"<p>Cost of each option on the bench block (2D periodic lattice, {result.get('bench_particles', '')} particles):</p><ul>{costs}</ul>")


def _f(v):
    return "" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.3g}"


def study(spacing=0.0073, quick=False, t_end=1.0, log=print, max_wall=MAX_WALL, partial=None) -> dict:
    """The table; ``partial``: a path that receives the rows done so far after each row."""
    if quick:
        t_end = min(t_end, 0.3)
    result_rows = []
    for setting, value, name, overrides in rows(spacing, quick):
        r = run_case(name, overrides + [f"time.end={t_end}"], t_end, log=log, max_wall=max_wall)
        row = {"setting": setting, "value": value, "scene": name, "overrides": overrides,
               "stable": r["status"] == "stable", "message": r["message"], "t_reached": r["t_reached"],
               "particles": r["particles"], "steps": r["steps"], "wall_time_s": r["wall_time_s"],
               "mass_exact": r["mass_exact"]}
        if name == "dam_break" and len(r["t"]) > 2:
            row["front"] = {k: v for k, v in front_errors(r["t"], r["front_x"]).items() if not isinstance(v, list)}
        result_rows.append(row)
        if partial is not None:
            Path(partial).write_text(json.dumps({"spacing": spacing, "t_end": t_end, "rows": result_rows},
                                                indent=1, default=float))
    stable_dt = [float(r["value"].split("=")[1]) for r in result_rows if r["setting"] == "dt_factor" and r["stable"]]
    in_band = [r for r in result_rows if r["setting"] == "resolution" and r.get("front", {}).get("inside_band")]
    summary = {
        "largest stable dt_factor (tried 1, 1.5, 2, 3)": max(stable_dt) if stable_dt else "none stable",
        "coarsest resolution with the front inside the band (T <= 2.7)": in_band[0]["value"] if in_band else
        "none of the resolutions tried (see the front errors)",
    }
    res = {"spacing": spacing, "t_end": t_end, "rows": result_rows, "summary": summary}
    bench_n = 10_000 if quick else 40_000
    res["option_costs"] = option_costs(bench_n)
    res["bench_particles"] = bench_n
    res["html"] = table_html(res)
    return res


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m validation.dam_break_stability", description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True)
    p.add_argument("--spacing", type=float, default=0.0073)
    p.add_argument("--t-end", type=float, default=1.0)
    p.add_argument("--quick", action="store_true")
    a = p.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    res = study(a.spacing, a.quick, a.t_end, partial=out / "stability_partial.json")
    (out / "stability.json").write_text(json.dumps(res, indent=1, default=float))
    (out / "stability.html").write_text(f"<!doctype html><html><body>{res['html']}</body></html>")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
