"""validation.scoring.compare: the front metric's window, the published peers and the reference's
spread scored on the project's own metric, and the discretisation error kept apart from
the model error."""
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from validation.scoring import compare as C
from validation import metrics as M

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "validation" / "reference_data"
CONFIG = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


def _metric(bench, kind):
    return next(m for m in CONFIG["benchmarks"][bench]["metrics"] if m["kind"] == kind)


def test_front_metric_stops_at_T_2_7_and_leaves_out_T_0():
    T, Z = C.experiment_front(REFERENCE, {"reference": "dam_break/koshizuka_1995_surge_front_digitised_a.csv"})
    assert len(T) == 7 and T.min() > 0.3 and T.max() == pytest.approx(2.701, abs=1e-3)  # 3.09 is out
    assert Z.max() == pytest.approx(3.0, abs=1e-3)


def test_published_peers_score_what_the_config_says():
    """MPS 0.160 and SOLA-VOF 0.179 on metrics.series_error against digitisation a (issue 10);
    the threshold is the MPS score, and the two methods agree to 0.02 (front_vs_openfoam's threshold)."""
    metric = _metric("dam_break", "front_vs_experiment")
    scores = C.reference_scores(metric, REFERENCE, CONFIG["benchmarks"]["dam_break"]["parameters"])
    peers = {p["label"].split(" (")[0]: p["value"] for p in scores["peers"]}
    assert peers["MPS"] == pytest.approx(0.160, abs=5e-4)
    assert peers["SOLA-VOF"] == pytest.approx(0.179, abs=5e-4)
    assert metric["threshold"] == pytest.approx(round(peers["MPS"], 2))
    spread = [s["value"] for s in scores["spread"]]
    assert spread == pytest.approx([0.0047, 0.051, 0.076], abs=1e-3)  # digitisation b, Martin & Moyce x2
    mps = C.read_curve(REFERENCE / "dam_break/koshizuka_oka_1996_MPS_numerical_surge_front.csv")
    vof = C.read_curve(REFERENCE / "dam_break/hirt_nichols_1981_SOLAVOF_numerical_surge_front.csv")
    keep = C.front_window(mps[0])
    between = M.series_error(vof[0], vof[1], mps[0][keep], mps[1][keep])["rel_rms"]
    assert between == pytest.approx(_metric("dam_break", "front_vs_foam")["threshold"], abs=1e-3)


def test_dns_spread_of_the_turbulent_references():
    bench = CONFIG["benchmarks"]["turbulent_channel"]
    values = [C.reference_scores(m, REFERENCE, bench["parameters"])["spread"][0]["value"] for m in bench["metrics"]]
    assert values == pytest.approx([0.016, 0.044, 0.062, 0.062], abs=1e-3)


def _front_run(solver, res, dx, lead):
    """A made-up dam-break run: a front that converges as dx^2 to one ahead of the experiment."""
    tf, lf = M.koshizuka_scaling()
    T = np.linspace(0.0, 3.0, 61)
    Z = np.interp(T, *C.read_curve(REFERENCE / "dam_break/koshizuka_1995_surge_front_digitised_a.csv"))
    x = (Z * (1.0 + lead) + 40.0 * dx**2 * T) / lf
    series = xr.Dataset({"front_x": ("time", x)}, coords={"time": T / tf})
    return C.Run(solver, res, dx, xr.Dataset(), xr.Dataset(), series, {"particles": 1.0 / dx**2}, {"s": 1e-4 / dx**2})


def test_discretisation_error_is_against_the_model_not_the_experiment():
    """A model that converges (order 2) to a front 10 % ahead of the experiment: the model error
    does not vanish with resolution, the discretisation error does, with the right order."""
    bench = dict(CONFIG["benchmarks"]["dam_break"])
    runs = [_front_run("sph", f"r{i}", dx, 0.10) for i, dx in enumerate((0.0146, 0.0097, 0.0073))]
    record = C.evaluate(bench, runs, REFERENCE)
    disc = record["discretisation"]["sph"]
    assert disc["order"] == pytest.approx(2.0, abs=0.05)
    assert "Richardson" in disc["reference"]
    errors = [r["error"] for r in disc["runs"]]
    assert errors[0] > errors[1] > errors[2] > 0
    model = [r["metrics"]["front_vs_experiment_rel_rms"] for r in record["runs"]]
    assert min(model) > 0.08  # the model error stays: the converged front leads the experiment
    assert record["observed_order"]["sph"] == disc["order"]  # the only order the record gives
    assert record["model_error"]["name"] == "front_vs_experiment_rel_rms"
    assert {p["label"].split(" (")[0] for p in record["model_error"]["peers"]} == {"MPS", "SOLA-VOF"}
    assert math.isnan(record["discretisation"]["foam"]["order"])  # no OpenFOAM run


def test_provenance_is_the_finest_runs_not_the_first_found():
    """The page labels the scene and the OpenFOAM record as the finest run's: they must be r2's, not r0's
    (issue 23: laminar showed spacing 0.002 and 40 cells where the finest is 0.0008 and 160)."""
    empty = xr.Dataset()

    def run(solver, i, dx, ok=True):
        info = ({"scene": {"particles": {"spacing": dx}}} if solver == "sph" else {"cells": 40 * 2 ** i, "dx": dx})
        return C.Run(solver, f"r{i}", dx, empty, empty, empty, info, ok=ok)

    runs = [run("sph", 0, 0.002), run("sph", 1, 0.0012), run("sph", 2, 0.0008),
            run("foam", 0, 0.002), run("foam", 1, 0.001), run("foam", 2, 0.0005, ok=False)]
    made = C.provenance(runs)
    assert made["scene"] == {"particles": {"spacing": 0.0008}} and made["scene_res"] == "r2"
    # the finest OpenFOAM run failed: the finest that finished
    assert made["foam_info"]["cells"] == 80 and made["foam_res"] == "r1"
    assert C.provenance([]) == {"scene": None, "scene_res": None, "foam_info": {}, "foam_res": None}


def test_a_metric_that_measures_its_noise_carries_it_to_the_summary_and_the_verdict(monkeypatch):
    """issue 25 item 6: a metric returning {value, noise} puts the noise beside the value in the run's
    record and the summary row, with pass / fail / noise (metrics.state); a plain number carries none."""
    values = {"r0": {"value": 0.0146, "noise": 0.0045}, "r1": 0.02}
    monkeypatch.setitem(C.KINDS, "spillway_flux_balance", (lambda run, par, opt, ctx: values[run.res], "flux in = flux out"))
    runs = [C.Run(solver="sph", res=r, dx=dx, fields=xr.Dataset(), statistics=xr.Dataset(), series=xr.Dataset())
            for r, dx in (("r0", 0.004), ("r1", 0.006))]
    bench = {"metrics": [{"name": "flux_in_vs_out", "kind": "spillway_flux_balance", "threshold": 0.01,
                          "source": "issue 9"}], "trade_metric": "flux_in_vs_out", "parameters": {}}
    out = C.evaluate(bench, runs, REFERENCE)
    rec = {r["res"]: r for r in out["runs"]}
    assert rec["r0"]["metrics"]["flux_in_vs_out"] == 0.0146 and rec["r0"]["noise"] == {"flux_in_vs_out": 0.0045}
    assert rec["r1"]["noise"] == {}
    row = out["summary"][0]  # the finest run is r0
    assert (row["sph"], row["sph_noise"], row["sph_pass"], row["sph_state"]) == (0.0146, 0.0045, False, "noise")
    values["r0"] = 0.0146
    out = C.evaluate(bench, [C.Run(solver="sph", res="r0", dx=0.004, fields=xr.Dataset(), statistics=xr.Dataset(),
                                   series=xr.Dataset())], REFERENCE)
    assert (out["summary"][0]["sph_noise"], out["summary"][0]["sph_state"]) == (None, "fail")
