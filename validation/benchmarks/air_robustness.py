"""Real air (1/1000) robust? Two resolutions and two perturbed starts, obstacle case and spillway (issue 9 item 6).

The rows of the dam-break stability table at 1/1000 (``validation.benchmarks.dam_break_stability``) and the
stepped spillway at 1/1000 stopped early from some starts (docs/findings/dam_break_obstacle.md,
docs/findings/stepped_spillway.md).  Each row here is one run with air at 1/1000,
gamma 1.4 (Colagrossi & Landrini 2003) and the case's c0_air, and particle shifting on
(``physics.shifting``, sph/shifting.py; the obstacle case with its free surface threshold 1.5,
the spillway, closed under its lid, without one): two resolutions from the lattice start and two
starts perturbed by a divergence-free random velocity of RMS 0.01 m/s (seeds 1, 2), plus the same
case without shifting, the reference the remedy is measured against; and the obstacle case
with air filling the tank (``FILLED``: the scene's air is a layer on the floor with a free
surface of its own, the twin's air fills the tank), shifting on.

For every row: the status (stable to the end, or the diagnostic that stopped it), the time
reached, steps, wall time, particles, the mass balance per phase (run.json), and from the
snapshots the air's density range (1st-99th percentile and extremes), its largest speed and
the water's density range.

    python -m validation.benchmarks.air_robustness run --out DIR [--only NAME ...] [--t-end 1.0]
    python -m validation.benchmarks.air_robustness summary DIR [--json OUT]

``run`` writes DIR/NAME/ (snapshots and run.json, as ``sph run``) per row; ``summary`` reads
them (also the rows made by ``sph run SCENE --out DIR/NAME`` with the row's overrides, printed
by ``run --dry-run``).  What the rows cost and found: docs/findings/stepped_spillway.md and
docs/findings/dam_break_obstacle.md.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import xarray as xr

from sph.output import snapshots as run_snapshots

OBSTACLE, SPILLWAY = "dam_break_obstacle_air", "stepped_spillway"
# air at 1/1000 as an ideal gas (gamma 1.4), each case's c0_air: the obstacle case's from
# validation.benchmarks.dam_break_stability.air_c0 (338.5 m/s), the spillway's 5 sqrt(1000 / 0.05) = 707 m/s
# (sph/scenes/stepped_spillway.yaml: u_max sqrt((rho_w / rho_air) / eps_air), eps_air = 5 %)
AIR = {OBSTACLE: ["phases.air.rho0=1", "phases.air.c0=338.5", "phases.air.gamma=1.4",
                  "physics.density_floor=[water]"],
       SPILLWAY: ["phases.air.rho0=1", "phases.air.c0=707.1", "phases.air.gamma=1.4",
                  # the outflow's buffer density from the fluid, not frozen (sph/open_boundaries.py;
                  # docs/findings/stepped_spillway.md)
                  "open_boundaries.2.density=zero_gradient"]}
SHIFT = {OBSTACLE: "physics.shifting={surface_threshold: 1.5}", SPILLWAY: "physics.shifting={}"}
# the block a perturbation goes to: the obstacle case's water column, the spillway's stream
PERTURB = {OBSTACLE: "fluid.0.velocity={{profile: uniform, value: [0.0, 0.0], "
                     "perturbation: {{amplitude: 0.01, seed: {seed}}}}}",
           SPILLWAY: "fluid.1.velocity.perturbation={{amplitude: 0.01, seed: {seed}}}"}
# the obstacle case with air filling the tank, as the twin's (the scene's air is a layer on the
# floor, with a free surface of its own where stray air particles fly off and expand): no free
# surface left, so shifting needs no threshold
FILLED = ("fluid=[{phase: water, lo: [0.0, 0.0], hi: [0.1461, 0.292], hydrostatic_surface: 0.292}, "
          "{phase: air, lo: [0.1461, 0.0], hi: [0.584, 0.584], hydrostatic_surface: 0.584}, "
          "{phase: air, lo: [0.0, 0.292], hi: [0.1461, 0.584], hydrostatic_surface: 0.584}]")
SPACINGS = {OBSTACLE: (0.0146, 0.0073), SPILLWAY: (0.006, 0.004)}
# the resolution the perturbed starts run at: the obstacle case's finer (where they failed),
# the spillway's coarser (where 1/1000 failed, and a third of the 4 mm run's cost)
PERTURBED_AT = {OBSTACLE: 0.0073, SPILLWAY: 0.006}
OUTPUT = {OBSTACLE: 0.05, SPILLWAY: 0.02}


def _row(case: str, name: str, what: str, overrides: list, seed, suffix: str = "") -> dict:
    """One row; ``seed`` None: the lattice start, else the start perturbed with that seed."""
    if seed is not None:
        overrides = overrides + [PERTURB[case].format(seed=seed)]
        what += f", start perturbed (seed {seed})"
        name += f"_seed{seed}"
    return {"name": name + suffix, "scene": case, "what": what, "overrides": overrides}


def rows(t_end: float = 1.0) -> list[dict]:
    """name, scene, overrides and what the row changes, for every row: with shifting both
    resolutions and both perturbed starts; without it (the reference) the lattice and the
    perturbed starts at the resolution the perturbed starts run at; the obstacle case with its
    air filling the tank, shifting on, at both resolutions and from both perturbed starts."""
    out = []
    for case, tag in ((OBSTACLE, "obstacle"), (SPILLWAY, "spillway")):
        base = AIR[case] + [f"time.end={t_end:g}", f"time.output_interval={OUTPUT[case]:g}"]
        for shifting in (False, True):
            remedy = [SHIFT[case]] if shifting else []
            label = "shifting" if shifting else "no shifting"
            starts = [(s, None) for s in SPACINGS[case] if shifting or s == PERTURBED_AT[case]]
            starts += [(PERTURBED_AT[case], seed) for seed in (1, 2)]
            for spacing, seed in starts:
                out.append(_row(case, f"{tag}_{spacing:g}", f"r0 = {spacing:g} m, {label}",
                                base + [f"particles.spacing={spacing:g}"] + remedy, seed,
                                "" if shifting else "_no_shifting"))
    base = AIR[OBSTACLE] + [f"time.end={t_end:g}", f"time.output_interval={OUTPUT[OBSTACLE]:g}", FILLED,
                            "physics.shifting={}"]
    fine = PERTURBED_AT[OBSTACLE]
    for spacing, seed in [(s, None) for s in SPACINGS[OBSTACLE]] + [(fine, 1), (fine, 2)]:
        out.append(_row(OBSTACLE, f"obstacle_filled_{spacing:g}",
                        f"r0 = {spacing:g} m, shifting, air filling the tank",
                        base + [f"particles.spacing={spacing:g}"], seed))
    return out


def run(out: Path, only=(), t_end: float = 1.0, log=print) -> None:
    """Every row (or those in ``only``) into out/NAME.  A row whose run ended (finished, or stopped
    by a diagnostic) with the same scene is kept; one interrupted (or killed while running) is
    resumed from its last snapshot; so an interrupted table loses at most a snapshot interval."""
    from sph import scene, simulation

    for row in rows(t_end):
        if only and row["name"] not in only:
            continue
        resolved = scene.load(row["scene"], row["overrides"])
        d = out / row["name"]
        record = json.loads((d / "run.json").read_text()) if (d / "run.json").exists() else None
        same = record is not None and record.get("scene") == json.loads(json.dumps(resolved))
        if same and record["status"] not in ("running", "interrupted"):
            log(f"{row['name']}: kept ({record['status']} at t = {record['time']:.3f} s)")
            continue
        log(f"{row['name']}: {row['what']}" + (" (resumed)" if same else ""))
        # another scene (the rows changed) replaces the row's old run
        simulation.run(resolved, d, resume=same, overwrite=not same, progress=False)


def row_summary(run_dir: Path) -> dict:
    """Status, cost and mass balance (run.json), density and speed ranges (snapshots) of one row."""
    record = json.loads((run_dir / "run.json").read_text())
    air_rho, air_speed, water_rho = [], [], []
    for path in run_snapshots(run_dir):
        with xr.open_dataset(path) as ds:
            phase, rho = ds["phase"].values, ds["rho"].values
            speed = np.hypot(ds["u"].values, ds["v"].values)
        air, water = phase == 1, phase == 0
        if air.any():
            air_rho.append(rho[air])
            air_speed.append(speed[air].max())
        water_rho.append(rho[water])
    rho0 = record["scene"]["phases"]
    air = np.concatenate(air_rho) / rho0["air"]["rho0"] if air_rho else np.zeros(0)
    water = np.concatenate(water_rho) / rho0["water"]["rho0"]
    balance = record.get("mass_balance", {}).get("phases", {})
    return {
        "status": record["status"], "message": record.get("message", ""), "time": record["time"],
        "end": record["scene"]["time"]["end"], "steps": record["steps"], "particles": record["particles"],
        "wall_time_s": record["wall_time_s"],
        "air_rho_over_rho0": ([float(air.min()), *map(float, np.percentile(air, [1, 99])), float(air.max())]
                              if air.size else None),
        "air_speed_max": float(max(air_speed)) if air_speed else None,
        "water_rho_over_rho0": [float(water.min()), float(water.max())],
        "mass_residual": {k: v["residual"] for k, v in balance.items()},
    }


def summary(root: Path, t_end: float = 1.0) -> list[dict]:
    out = []
    for row in rows(t_end):
        d = root / row["name"]
        res = {"name": row["name"], "scene": row["scene"], "what": row["what"]}
        if (d / "run.json").exists():
            res.update(row_summary(d))
        else:
            res["status"] = "not run"
        out.append(res)
    return out


def headline(result: list[dict]) -> dict:
    """{group: "k of n rows to the end"} for the report's summary: each case with its remedy
    (shifting; the obstacle case with its air filling the tank too) and without."""
    groups = {}
    for r in result:
        case = "obstacle" if r["scene"] == OBSTACLE else "spillway"
        if r["name"].startswith("obstacle_filled"):
            case += ", air filling the tank"
        case += ", no shifting" if r["name"].endswith("_no_shifting") else ", shifting"
        g = groups.setdefault(case, [0, 0, 0])
        if r["status"] == "not run":
            g[2] += 1
            continue
        g[1] += 1
        g[0] += int(r["status"] == "finished" and r["time"] >= r["end"] * (1 - 1e-9))
    return {k: f"{a} of {n} rows to the end" + (f" ({m} not run)" if m else "") for k, (a, n, m) in groups.items()}


def html_table(result: list[dict]) -> str:
    """The rows as an HTML table (the dam-break study page)."""
    from validation.report.tables import html_table as table

    head = ["row", "what", "status", "t reached (s)", "steps", "wall (s)", "particles",
            "air rho/rho0: min [1st, 99th pct] max", "air |v| max (m/s)", "water rho/rho0", "mass residual (kg/m)"]
    rows = []
    for r in result:
        if r["status"] == "not run":
            rows.append([r["name"], r["what"], "not run"] + [""] * 8)
            continue
        a = r["air_rho_over_rho0"]
        rows.append([r["name"], r["what"], r["status"] + (f": {r['message']}" if r["message"] else ""),
                     f"{r['time']:.3f}", r["steps"], f"{r['wall_time_s']:.0f}", r["particles"],
                     f"{a[0]:.3f} [{a[1]:.3f}, {a[2]:.3f}] {a[3]:.3f}" if a else "",
                     f"{r['air_speed_max']:.0f}" if r["air_speed_max"] is not None else "",
                     f"{r['water_rho_over_rho0'][0]:.3f}..{r['water_rho_over_rho0'][1]:.3f}",
                     ", ".join(f"{k} {v:.1e}" for k, v in r["mass_residual"].items())])
    return table(head, rows)


def _print(result: list[dict]) -> None:
    for r in result:
        if r["status"] == "not run":
            print(f"{r['name']:32s} not run")
            continue
        a = r["air_rho_over_rho0"]
        print(f"{r['name']:32s} {r['status']:9s} t = {r['time']:.3f}/{r['end']:g} s  {r['steps']:7d} steps "
              f"{r['wall_time_s']:6.0f} s  {r['particles']} particles  air rho/rho0 "
              + (f"{a[0]:.3f} [{a[1]:.3f}, {a[2]:.3f}] {a[3]:.3f}, |v| <= {r['air_speed_max']:.0f} m/s" if a else "-")
              + f"  water {r['water_rho_over_rho0'][0]:.3f}..{r['water_rho_over_rho0'][1]:.3f}"
              + (f"  ({r['message']})" if r["message"] else ""))


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m validation.benchmarks.air_robustness", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run")
    r.add_argument("--out", required=True)
    r.add_argument("--only", nargs="*", default=())
    r.add_argument("--t-end", type=float, default=1.0)
    r.add_argument("--dry-run", action="store_true", help="print each row's `sph run` command instead")
    s = sub.add_parser("summary")
    s.add_argument("dir")
    s.add_argument("--t-end", type=float, default=1.0)
    s.add_argument("--json")
    a = p.parse_args(argv)
    if a.command == "run":
        if a.dry_run:
            for row in rows(a.t_end):
                if a.only and row["name"] not in a.only:
                    continue
                sets = " ".join(f"--set '{o}'" for o in row["overrides"])
                print(f"sph run {row['scene']} --out {Path(a.out) / row['name']} {sets}")
            return 0
        run(Path(a.out), a.only, a.t_end)
        return 0
    result = summary(Path(a.dir), a.t_end)
    _print(result)
    if a.json:
        Path(a.json).write_text(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
