"""Why numerical dam-break fronts lead the experiment: the release (issue 10, item 3).

Every method started from an instant release (SPH, interFoam, and the MPS and
SOLA-VOF curves of Koshizuka & Oka 1996) runs ahead of the Koshizuka et al.
(1995) front.  The experiment released the column by removing a gate, which
takes time: water leaves only through the growing gap under it.  The scene
``dam_break_gate`` lifts a 0.02 m plate in front of the column at a speed V
(a moving wall as geometry, ``sph.walls.move_boxes``); this study runs it at
several V beside the instant release and scores every front on the same
metric (``validation.benchmarks.dam_break_front.front_errors``: relative RMS and largest
excess over the experiment's band, up to T = 2.7).

The gate speed of the Koshizuka experiment is not reported.  Laboratory gates
are lifted at 0.2-2.5 m/s (Ye et al. 2021, J. Mar. Sci. Eng. 9(1), 67, 290
releases over that range of speeds); the sweep covers it.  The OpenFOAM twin
has no gate: v1912's interFoam moves walls only with a dynamic mesh (a mesh
motion solver or overset), which this project does not set up.

What the sweep found (how much of the front's lead the gate explains, at
two resolutions): docs/findings/dam_break.md.

    python -m validation.benchmarks.dam_break_gate --out DIR [--spacing 0.0073] [--speeds 0.75 1.5 3 6]

writes DIR/gate.json and DIR/gate_fronts.png.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from validation.benchmarks.dam_break_front import L, T_MAX, experiment_band, front_errors, run_case, scaling

SPEEDS = (0.75, 1.5, 3.0, 6.0)   # m/s


def study(spacing: float = 0.0073, speeds=SPEEDS, t_end: float = 1.0, log=print) -> dict:
    """Front of the instant release and of the gate lifted at each speed, scored against the experiment."""
    runs = {"instant": run_case("dam_break", [f"particles.spacing={spacing}"], t_end, log=log)}
    for v in speeds:
        runs[f"gate {v:g} m/s"] = run_case("dam_break_gate", [f"particles.spacing={spacing}",
                                                               f"walls.geometry.1.motion.velocity=[0, {v}]"],
                                           t_end, log=log)
    rows = []
    for label, r in runs.items():
        fe = front_errors(r["t"], r["front_x"])
        speed = None if label == "instant" else float(label.split()[1])
        rows.append({"release": label, "gate_speed_m_s": speed,
                     # the time the gate's bottom takes to clear the column height 2L
                     "clear_time_s": None if speed is None else 2 * L / speed,
                     "status": r["status"], "steps": r["steps"], "wall_time_s": r["wall_time_s"],
                     **{k: v for k, v in fe.items() if np.ndim(v) == 0}})
    base = rows[0]["rms_rel_error"]
    for row in rows:
        row["rms_error_explained"] = 1.0 - row["rms_rel_error"] / base if base else None
    return {"spacing": spacing, "rows": rows,
            "series": {k: {"t": r["t"].tolist(), "front_x": r["front_x"].tolist()} for k, r in runs.items()}}


def figure(result: dict, path) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tf, lf = scaling()
    Te, lo, hi = experiment_band()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.fill_between(Te, lo, hi, color="0.75", label="Koshizuka et al. (1995), two digitisations")
    from validation.report import style as palette

    gates = iter(palette.OTHER[2:])  # the instant release SPH blue; each gate speed an SPH variant (never orange)
    for label, s in result["series"].items():
        colour = palette.SOLVER_COLOUR["sph"] if label == "instant" else next(gates, "0.4")
        ax.plot(np.array(s["t"]) * tf, np.array(s["front_x"]) * lf, "-" if label == "instant" else "--",
                color=colour, label=f"SPH, {label} release")
    ax.axvline(T_MAX, color="0.5", lw=0.8, ls=":")
    ax.set(xlabel="T = t sqrt(2g/L)", ylabel="Z = x_front / L", xlim=(0, 3.2), ylim=(0.9, 4.1),
           title=f"surge front with a lifted gate (SPH, r0 = {result['spacing']:g} m)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m validation.benchmarks.dam_break_gate", description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True)
    p.add_argument("--spacing", type=float, default=0.0073)
    p.add_argument("--speeds", type=float, nargs="+", default=list(SPEEDS))
    p.add_argument("--t-end", type=float, default=1.0)
    a = p.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    result = study(a.spacing, a.speeds, a.t_end)
    (out / "gate.json").write_text(json.dumps(result, indent=2, default=float))
    figure(result, out / "gate_fronts.png")
    for row in result["rows"]:
        print(f"{row['release']:16s} rms {row['rms_rel_error']:.4f}  max excess {row['max_excess_over_L']:.3f} L  "
              f"T(Z=3) {row['T_at_Z3']:.3f}  explained {row['rms_error_explained']:.2f}")


if __name__ == "__main__":
    main()
