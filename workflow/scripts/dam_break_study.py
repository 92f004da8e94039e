"""Rules dam_break_stability, dam_break_gate and dam_break_study (validation/benchmarks/dam_break*.py)."""
import json
import shutil
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _common import numba_threads, setup_logging  # noqa: E402

log = setup_logging(snakemake)  # noqa: F821
sm = snakemake  # noqa: F821
numba_threads(sm.threads)  # the runs in this process use the rule's threads, not every core of the node

if sm.rule == "dam_break_gate":
    from validation.benchmarks import dam_break_gate as DG

    res = DG.study(float(sm.params.spacing), [float(v) for v in sm.params.speeds], float(sm.params.t_end),
                   log=log.info)
    Path(sm.output.json).parent.mkdir(parents=True, exist_ok=True)
    Path(sm.output.json).write_text(json.dumps(res, indent=1, default=float))
elif sm.rule == "air_robustness":
    from validation.benchmarks import air_robustness as A

    runs = Path(sm.params.runs)
    A.run(runs, t_end=float(sm.params.t_end), log=log.info)
    result = A.summary(runs, float(sm.params.t_end))
    Path(sm.output.json).write_text(json.dumps({"t_end": float(sm.params.t_end), "rows": result,
                                                "headline": A.headline(result)}, indent=1, default=float))
elif sm.rule == "dam_break_stability":
    from validation.benchmarks import dam_break_stability as S

    res = S.study(float(sm.params.spacing), str(sm.params.rows), float(sm.params.t_end), log=log.info,
                  max_wall=float(sm.params.max_wall))
    Path(sm.output.json).parent.mkdir(parents=True, exist_ok=True)
    Path(sm.output.json).write_text(json.dumps(res, indent=1, default=float))
else:
    from validation.benchmarks import dam_break as D

    out = Path(sm.output.json).parent
    foam_db = sm.input.foam_dam_break[0] if sm.input.foam_dam_break else None
    foam_ob = sm.input.foam_obstacle[0] if sm.input.foam_obstacle else None
    res = D.study(out, float(sm.params.spacing), foam_db, foam_ob, float(sm.params.t_end), log=log.info,
                  obstacle_spacing=float(sm.params.obstacle_spacing))
    stability = json.loads(Path(sm.input.stability).read_text())
    page = Path(sm.output.page)
    fig_dir = Path(sm.output.figures)
    fig_dir.mkdir(parents=True, exist_ok=True)
    for f in res["figures"]:
        shutil.copy(out / f, fig_dir / Path(f).name)
    figures = [f"{fig_dir.name}/{Path(f).name}" for f in res["figures"]]
    gate = json.loads(Path(sm.input.gate).read_text())
    if gate["rows"]:
        from validation.benchmarks import dam_break_gate as DG

        DG.figure(gate, fig_dir / "gate_fronts.png")
        figures.append(f"{fig_dir.name}/gate_fronts.png")
        res["record"]["gate"] = {"spacing": gate["spacing"], "rows": gate["rows"]}
        Path(sm.output.json).write_text(json.dumps(res["record"], indent=1, default=lambda a: np.asarray(a).tolist()))
    if sm.input.obstacle_sph_runs and sm.input.obstacle_foam_cases:
        # the obstacle's jet: SPH and VOF at their resolutions, from the benchmark's runs
        from validation.benchmarks import dam_break_obstacle_jet as J

        jet = J.from_workflow(out / "obstacle_jet", list(sm.input.obstacle_sph_runs), list(sm.input.obstacle_sph_fields),
                              list(sm.input.obstacle_foam_cases), list(sm.input.obstacle_foam_fields))
        for f in jet["figures"]:
            shutil.copy(out / "obstacle_jet" / f, fig_dir / Path(f).name)
            figures.append(f"{fig_dir.name}/{Path(f).name}")
        res["record"]["obstacle_jet"] = {"reference": jet["reference"], "summary": jet["summary"]}
        Path(sm.output.json).write_text(json.dumps(res["record"], indent=1, default=lambda a: np.asarray(a).tolist()))
    air = json.loads(Path(sm.input.air).read_text()) if "air" in sm.input.keys() else None
    if air:   # the index lists the headline (validation.benchmarks.dam_break.report_entry)
        res["record"]["air_robustness"] = air["headline"]
        Path(sm.output.json).write_text(json.dumps(res["record"], indent=1, default=lambda a: np.asarray(a).tolist()))
    D.write_page(res["record"], figures, page, stability, air)
    log.info("page %s", page)
