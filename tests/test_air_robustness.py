"""The real-air robustness rows (validation/benchmarks/air_robustness.py): every row is a scene that loads."""
import json

import numpy as np
import pytest
import xarray as xr

from sph import scene
from validation.benchmarks import air_robustness as AR


def test_every_row_loads_and_changes_what_it_says():
    rows = AR.rows(1.0)
    assert len({r["name"] for r in rows}) == len(rows) == 18
    for r in rows:
        s = scene.load(r["scene"], r["overrides"])
        assert s["phases"]["air"]["rho0"] == 1.0 and s["phases"]["air"]["gamma"] == 1.4
        assert s["time"]["end"] == 1.0
        assert (s["physics"]["shifting"] is not None) == ("no shifting" not in r["what"])
        if r["scene"] == AR.SPILLWAY:    # its outflow's buffer density follows the fluid (the seed-2 stop)
            assert s["open_boundaries"][2]["density"] == "zero_gradient"
        if "seed" in r["what"]:
            block = s["fluid"][0 if r["scene"] == AR.OBSTACLE else 1]
            assert block["velocity"]["perturbation"]["amplitude"] == 0.01
    obstacle = [r for r in rows if r["scene"] == AR.OBSTACLE and "shifting," in r["what"]
                and "no shifting" not in r["what"]]
    thresholds = {r["name"]: scene.load(r["scene"], r["overrides"])["physics"]["shifting"]["surface_threshold"]
                  for r in obstacle}
    assert {v for k, v in thresholds.items() if "filled" not in k} == {1.5}
    assert {v for k, v in thresholds.items() if "filled" in k} == {None}
    filled = scene.load(AR.OBSTACLE, next(r for r in rows if r["name"] == "obstacle_filled_0.0073")["overrides"])
    assert [b["phase"] for b in filled["fluid"]] == ["water", "air", "air"]


def test_the_summary_reads_a_row(tmp_path):
    d = tmp_path / "spillway_0.006"
    (d / "snapshots").mkdir(parents=True)
    record = {"status": "finished", "message": "", "time": 1.0, "steps": 10, "particles": 3, "wall_time_s": 2.0,
              "scene": {"phases": {"water": {"rho0": 1000.0}, "air": {"rho0": 1.0}}, "time": {"end": 1.0}},
              "mass_balance": {"phases": {"water": {"residual": 1e-13}, "air": {"residual": 2e-16}}}}
    (d / "run.json").write_text(json.dumps(record))
    xr.Dataset({"phase": ("particle", [0, 1, 1]), "rho": ("particle", [1001.0, 1.02, 0.98]),
                "u": ("particle", [3.0, 4.0, 0.0]), "v": ("particle", [4.0, 3.0, 1.0])}).to_netcdf(
        d / "snapshots" / "snap_000000.nc")
    rows = {r["name"]: r for r in AR.summary(tmp_path)}
    r = rows["spillway_0.006"]
    assert r["status"] == "finished" and r["air_speed_max"] == pytest.approx(5.0)
    assert r["air_rho_over_rho0"][0] == pytest.approx(0.98) and r["air_rho_over_rho0"][3] == pytest.approx(1.02)
    assert r["water_rho_over_rho0"] == pytest.approx([1.001, 1.001])
    assert r["mass_residual"] == {"water": 1e-13, "air": 2e-16}
    assert rows["spillway_0.004"]["status"] == "not run"


def test_the_headline_and_table_count_the_rows_that_reached_the_end(tmp_path):
    """A finished row counts, one stopped early or not run does not (the latter said so); the
    table has a row for each, with the stop's message."""
    result = [{"name": "spillway_0.006", "scene": AR.SPILLWAY, "what": "r0 = 0.006 m, shifting",
               "status": "finished", "message": "", "time": 1.0, "end": 1.0, "steps": 10, "particles": 3,
               "wall_time_s": 2.0, "air_rho_over_rho0": [0.9, 0.98, 1.02, 1.1], "air_speed_max": 7.0,
               "water_rho_over_rho0": [0.99, 1.01], "mass_residual": {"water": 1e-13, "air": 2e-16}},
              {"name": "spillway_0.006_seed2", "scene": AR.SPILLWAY, "what": "seed 2", "status": "blown_up",
               "message": "density outside the band", "time": 0.45, "end": 1.0, "steps": 5, "particles": 3,
               "wall_time_s": 1.0, "air_rho_over_rho0": None, "air_speed_max": None,
               "water_rho_over_rho0": [0.9, 1.0], "mass_residual": {"water": 0.0}},
              {"name": "spillway_0.006_no_shifting", "scene": AR.SPILLWAY, "what": "no shifting",
               "status": "not run"},
              {"name": "obstacle_filled_0.0146", "scene": AR.OBSTACLE, "what": "filled", "status": "finished",
               "message": "", "time": 1.0, "end": 1.0, "steps": 1, "particles": 1, "wall_time_s": 1.0,
               "air_rho_over_rho0": None, "air_speed_max": None, "water_rho_over_rho0": [1.0, 1.0],
               "mass_residual": {}}]
    assert AR.headline(result) == {"spillway, shifting": "1 of 2 rows to the end",
                                   "spillway, no shifting": "0 of 0 rows to the end (1 not run)",
                                   "obstacle, air filling the tank, shifting": "1 of 1 rows to the end"}
    table = AR.html_table(result)
    assert table.count("<tr>") == 5 and "blown_up: density outside the band" in table and "not run" in table


@pytest.mark.full
def test_run_keeps_an_ended_row_and_resumes_an_interrupted_one(tmp_path):
    """validation.benchmarks.air_robustness.run to a short end: the row runs; run again it is kept (same
    scene, ended); marked interrupted it is resumed from its last snapshot to the same end."""
    name = "obstacle_0.0146"
    logs = []
    AR.run(tmp_path, only=[name], t_end=0.002, log=logs.append)
    record = json.loads((tmp_path / name / "run.json").read_text())
    assert record["status"] in ("finished", "blown_up") and record["steps"] > 0
    AR.run(tmp_path, only=[name], t_end=0.002, log=logs.append)
    assert logs[-1].startswith(f"{name}: kept")
    record["status"] = "interrupted"
    (tmp_path / name / "run.json").write_text(json.dumps(record))
    AR.run(tmp_path, only=[name], t_end=0.002, log=logs.append)
    assert logs[-1].endswith("(resumed)")
    assert json.loads((tmp_path / name / "run.json").read_text())["steps"] == record["steps"]
