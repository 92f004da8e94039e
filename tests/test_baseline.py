"""The run's summary against its stored baseline: a metric that crosses its threshold the wrong
way fails the check (what CI's smoke run calls), other changes are shown, not failed."""
import copy
import json
from pathlib import Path

import pytest

from validation.scoring import baseline as B

ROOT = Path(__file__).resolve().parents[1]


def _record():
    row = {"name": "front_vs_experiment_rel_rms", "kind": "front_vs_experiment", "reference": "experiment",
           "threshold": 0.16, "sense": "max", "source": "MPS", "sph": 0.10, "sph_pass": True, "sph_cost_s": 2.0,
           "sph_size": 200.0, "foam": 0.13, "foam_pass": True, "foam_cost_s": 1.0, "foam_size": 2720.0,
           "peers": [{"label": "MPS (Koshizuka & Oka 1996)", "value": 0.16}], "spread": []}
    disc = {"quantity": "surge front", "norm": "relative RMS", "reference": "Richardson extrapolation from r0, r1, r2",
            "finest": "r2", "order": 1.5, "error_finest": 0.01, "note": "",
            "runs": [{"res": f"r{i}", "dx": dx, "size": 100.0 * (i + 1), "wall_time_s": 1.0 + i,
                      "difference_to_finest": d, "error": e}
                     for i, (dx, d, e) in enumerate(((0.02, 0.05, 0.06), (0.015, 0.02, 0.03), (0.01, 0.0, 0.01)))]}
    return {"benchmark": "dam_break", "title": "Dam break", "summary": [row], "discretisation": {"sph": disc},
            "runs": [{"solver": "sph", "res": "r2", "dx": 0.01, "size": 300.0, "wall_time_s": 3.0, "status": "finished"}]}


def _summary(**versions):
    return B.build([_record()], "smoke", {"git_commit": "abc1234", **versions})


def test_summary_holds_every_metric_threshold_pass_cost_and_commit():
    s = _summary(numpy="2.4")
    m = s["metrics"]["dam_break/front_vs_experiment_rel_rms/sph"]
    assert (m["value"], m["threshold"], m["pass"], m["cost_s"], m["size"]) == (0.10, 0.16, True, 2.0, 200.0)
    assert s["git_commit"] == "abc1234" and s["versions"]["numpy"] == "2.4"
    assert s["metrics"]["dam_break/observed_order/sph"]["value"] == 1.5
    assert s["metrics"]["dam_break/discretisation_error/sph"]["value"] == 0.01
    assert s["peers"]["dam_break/front_vs_experiment_rel_rms"][0]["value"] == 0.16
    json.dumps(s)  # JSON as it stands


def test_doctored_baseline_in_which_a_failing_metric_passed_fails_the_check(tmp_path):
    now = _summary()
    now["metrics"]["dam_break/front_vs_experiment_rel_rms/sph"].update({"value": 0.20, "pass": False})
    baseline = _summary()  # there it passed at 0.10
    rows = {r["key"]: r for r in B.diff(now, baseline)}
    bad = rows["dam_break/front_vs_experiment_rel_rms/sph"]
    assert bad["status"] == "regression" and bad["relative_change"] == pytest.approx(1.0)
    assert rows["dam_break/front_vs_experiment_rel_rms/foam"]["status"] == "unchanged"
    (tmp_path / "summary.json").write_text(json.dumps(now))
    (tmp_path / "baseline.json").write_text(json.dumps(baseline))
    args = ["--summary", str(tmp_path / "summary.json"), "--baseline", str(tmp_path / "baseline.json")]
    assert B.main(["check", "smoke", *args]) == 1
    assert B.main(["diff", "smoke", *args]) == 0  # shows, never fails


def test_a_metric_no_longer_computed_is_a_regression_a_fix_and_a_move_are_not():
    baseline = _summary()
    now = copy.deepcopy(baseline)
    now["metrics"]["dam_break/front_vs_experiment_rel_rms/foam"].update({"value": None, "pass": None})
    assert [r["key"] for r in B.regressions(B.diff(now, baseline))] == ["dam_break/front_vs_experiment_rel_rms/foam"]
    fixed, moved = copy.deepcopy(baseline), copy.deepcopy(baseline)
    fixed["metrics"]["dam_break/front_vs_experiment_rel_rms/sph"]["pass"] = False  # the baseline failed ...
    rows = {r["key"]: r for r in B.diff(baseline, fixed)}  # ... and this run passes
    assert rows["dam_break/front_vs_experiment_rel_rms/sph"]["status"] == "fixed"
    moved["metrics"]["dam_break/front_vs_experiment_rel_rms/sph"]["value"] = 0.15  # worse, still inside
    rows = B.diff(moved, baseline)
    assert not B.regressions(rows)
    assert {r["key"]: r["status"] for r in rows}["dam_break/front_vs_experiment_rel_rms/sph"] == "changed"


def test_refresh_copies_the_summary_and_a_missing_baseline_does_not_fail(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps(_summary()))
    args = ["--summary", str(tmp_path / "summary.json"), "--baseline", str(tmp_path / "b" / "smoke.json")]
    assert B.main(["check", "smoke", *args]) == 0  # no baseline yet: nothing to compare
    assert B.main(["refresh", "smoke", *args]) == 0
    assert json.loads((tmp_path / "b" / "smoke.json").read_text()) == json.loads((tmp_path / "summary.json").read_text())
    assert B.main(["check", "smoke", *args]) == 0


def test_ci_smoke_checks_the_baseline_and_the_smoke_baseline_is_a_summary():
    assert "python -m validation.scoring.baseline check smoke" in (ROOT / "scripts" / "ci_smoke.sh").read_text()
    stored = B.load(B.baseline_path("smoke"))
    assert stored is not None, "validation/baselines/smoke.json: python -m validation.scoring.baseline refresh smoke"
    assert stored["profile"] == "smoke" and stored["metrics"] and "git_commit" in stored


def test_a_metric_scored_now_and_only_reported_in_the_baseline_is_new_not_a_regression():
    """issue 23: steady_passes got a threshold (5 passes); the stored baselines hold it unscored (threshold
    null, pass null). Failing it now is the metric's first verdict, not a regression of CI's check."""
    baseline = _summary()
    row = baseline["metrics"]["dam_break/front_vs_experiment_rel_rms/sph"]
    row.update(threshold=None, **{"pass": None})
    now = _summary()
    now["metrics"]["dam_break/front_vs_experiment_rel_rms/sph"].update(value=0.2, **{"pass": False})
    rows = {r["key"]: r for r in B.diff(now, baseline)}
    assert rows["dam_break/front_vs_experiment_rel_rms/sph"]["status"] == "new"
    assert not B.regressions(list(rows.values()))


def test_the_stored_baselines_still_read_against_the_config():
    """Every scored metric of the default config is in the stored default baseline or diffs as new
    (steady_passes: scored since issue 23)."""
    import yaml

    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    stored = B.load(B.baseline_path("default"))
    for b, cfg in config["benchmarks"].items():
        for m in cfg.get("metrics", []):
            k = B.key(b, m["name"], "sph")
            if k in stored["metrics"] and m["threshold"] is not None:
                was = stored["metrics"][k]
                assert was["threshold"] in (None, m["threshold"]), k
