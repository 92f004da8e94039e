"""Evaluate a benchmark's metrics for every run of both solvers.

The workflow's ``compare`` rule hands this module the gridded outputs of
every resolution; it returns one JSON-able record: each run's cost and
metric values, the summary (finest run of each solver against threshold,
with the reference's spread and published peers scored on the same metric),
and two errors kept apart:

- ``discretisation``: each run's distance to the converged solution of the
  same solver (generalised Richardson extrapolation from three resolutions,
  else the finest run), with the observed order: the speed-accuracy trade;
- ``model_error``: the trade metric against theory or experiment, with the
  reference's own spread.  No order is computed from it: a model need not
  converge to the experiment.

Metric kinds (config ``metrics[].kind``) and what they compare.  A metric returns a number, or
{"value", "noise"} where it measures its own noise (``scored``, ``metrics.state``):

=========================  ==========================================================
laminar_u_profile          x-mean of u_mean(y) against u(y) = g sin(theta)/nu (H y - y^2/2)
laminar_v_max              max |v_mean| / u_max (analytically 0)
hydrostatic_p              p_mean(y) against rho0 g cos(theta) (H - y), up to a constant
log_law_u_plus             u+(y+) against ln(y+)/kappa + B for y+ >= y_plus_min
rms_intensity              u', v' or w' / u* against Nezu & Nakagawa (1993)
front_vs_experiment        surge front Z(T) against the digitised experiment
front_vs_foam              SPH surge front against the finest OpenFOAM run's
surface_distance_vs_foam   mean distance of the 0.5 surfaces (over L) against the finest OpenFOAM run
mass_drift                 max |m(t) - m(0)| / m(0)
open_channel_u_profile     time-mean u(y) at x = L/2 against u(y) (open_channel; validation/benchmarks/open_channel.py)
open_channel_depth         max over x of |depth(x) - H| / H (SPH: the particles; OpenFOAM: 0, rigid lid)
open_channel_flux          mass flux in vs out, or in / out vs rho0 q (options which: in_vs_out,
                           in_vs_analytic, out_vs_analytic; method: endpoints or fit of the ledgers)
open_channel_mass_balance  |initial + inflow - outflow - final| / initial (run.json; SPH only)
open_channel_number_density  number density within h of the inlet vs at L/2, |ratio - 1| (SPH only)
spillway_surface_vs_foam   time-mean surface height along the chute and tail, mean |difference| / L
                           against the finest OpenFOAM run (stepped_spillway; validation/benchmarks/stepped_spillway.py),
                           with its noise over batches of the window (stepped_spillway.batch_noise)
spillway_edge_velocity_vs_foam  time-mean velocity along the pseudo-bottom normal to it at the step
                           edges (options edges: [1, 2, 3, 4]), relative L2 against the finest OpenFOAM
                           run, with its noise as the surface's
spillway_flux_balance      |flux in - flux out| / flux in of water over the window (SPH: ledgers;
                           OpenFOAM: rho dV/dt of the case's water volume against rho q), with its noise
spillway_steady_passes     passes over the chute (regime pass_time) from the first t after which no
                           5-pass window is out of balance: over 1 % by more than 3 of its own standard
                           deviations (stepped_spillway.steady_window) to the run's end (SPH; sense:
                           min), with its noise
spillway_mass_residual     largest |initial + in - out - final| / (initial + in) over the phases (SPH)
=========================  ==========================================================
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from validation import metrics as M
from validation.benchmarks import open_channel as OC
from validation.benchmarks import stepped_spillway as SS
from validation import vocabulary
from validation import surface as S

SPACE = ("x", "y", "z")


@dataclass
class Run:
    """One solver run at one resolution, as the compare rule sees it."""

    solver: str  # "sph" | "foam"
    res: str
    dx: float
    fields: xr.Dataset
    statistics: xr.Dataset
    series: xr.Dataset
    info: dict = field(default_factory=dict)  # run.json / foam_run.json
    cost: dict = field(default_factory=dict)  # snakemake benchmark record
    ok: bool = True
    run_dir: Path | None = None  # SPH: the run folder (snapshots, run.json)
    cache: dict = field(default_factory=dict)  # quantities metrics share (validation.benchmarks.open_channel)

    @property
    def size(self) -> float:
        """Particles (SPH) or cells (OpenFOAM)."""
        for key in ("particles", "cells", "n_cells"):
            if key in self.info:
                return float(self.info[key])
        return float("nan")

    @property
    def wall_time(self) -> float:
        return float(self.cost.get("s", self.info.get("wall_time_s", float("nan"))))

    @property
    def solver_time(self) -> float:
        """The solver's own time, start-up apart: SPH, run.json's time-stepping loop (no import or
        scene set-up; Numba compiles inside it when its cache is cold, see validation.scoring.verdict);
        OpenFOAM, the solver log's last ExecutionTime (no blockMesh, setFields, decomposition; its
        ClockTime counts whole seconds, 0 for the smallest cases), else its ClockTime, else the
        Allrun's wall time. Else the job's wall time."""
        keys = ("solver_execution_time_s", "solver_clock_time_s", "wall_time_s") if self.solver == "foam" else ("wall_time_s",)
        for key in keys:
            value = self.info.get(key)
            if isinstance(value, (int, float)) and value > 0:
                return float(value)
        return self.wall_time


def _open(path) -> xr.Dataset:
    if path is None or not Path(path).exists():
        return xr.Dataset(attrs={"status": "missing"})
    with xr.open_dataset(path) as ds:
        return ds.load()


def _json(path) -> dict:
    p = Path(path) if path else None
    return json.loads(p.read_text()) if p and p.exists() else {}


def foam_statistics(fields: xr.Dataset, start: float) -> xr.Dataset:
    """The reader's _mean/_rms variables if present, else time statistics of its fields."""
    have = [v for v in fields.data_vars if v.endswith(("_mean", "_rms"))]
    if have:  # OpenFOAM's fieldAverage: running averages, the last written time holds them all
        stats = fields[have]
        return stats.isel(time=-1) if "time" in stats.dims else stats
    if "time" not in fields.dims:
        return xr.Dataset()
    window = fields.sel(time=fields["time"] >= start - 1e-12)
    if window.sizes.get("time", 0) == 0:
        window = fields.isel(time=[-1])
    out = {}
    for v in ("u", "v", "w", "p", "rho", "alpha_water"):
        if v in window:
            out[f"{v}_mean"] = window[v].mean("time")
            out[f"{v}_rms"] = window[v].std("time")
    if "u" in window and "v" in window:
        out["uv_mean"] = ((window["u"] - window["u"].mean("time")) * (window["v"] - window["v"].mean("time"))).mean("time")
    return xr.Dataset(out)


def foam_series(fields: xr.Dataset, params: dict) -> xr.Dataset:
    """Surge front and column height from the VOF alpha on the grid; water mass
    from the case's own water volume (sum of alpha.water * V over the cells,
    ``validation.foam.read.water_volume``) where the reader gave it, else from
    alpha integrated on the grid (which adds the interface's sampling error)."""
    if "alpha_water" not in fields or "time" not in fields.dims:
        return xr.Dataset()
    alpha = fields["alpha_water"]
    if "z" in alpha.dims:
        alpha = alpha.mean("z")
    volume = fields["water_volume"] if "water_volume" in fields else S.water_volume(alpha)
    return xr.Dataset({
        "front_x": S.front_position(alpha),
        "column_height": S.column_height(alpha),
        "water_mass": volume * float(params.get("rho0", 1000.0)),
    })


def load_runs(inputs: dict, bench: dict) -> list[Run]:
    """Runs from the compare rule's named inputs (lists, one entry per resolution)."""
    runs = []
    for i, path in enumerate(inputs.get("sph_fields", [])):
        run_dir = Path(inputs["sph_runs"][i])
        info = _json(run_dir / "run.json")
        status = _json(run_dir / "workflow_status.json")
        cost = _record(inputs.get("sph_costs", [None] * (i + 1))[i])
        runs.append(Run("sph", f"r{i}", float(bench["sph"]["spacings"][i]), _open(path),
                        _open(inputs["sph_statistics"][i]), _open(inputs["sph_series"][i]),
                        info, cost, ok=status.get("ok", bool(info)) and info.get("status", "finished") == "finished",
                        run_dir=run_dir))
    start = float(bench.get("statistics", {}).get("start", 0.0))
    for i, path in enumerate(inputs.get("foam_fields", [])):
        case = Path(inputs["foam_cases"][i])
        info = _json(case / "foam_run.json")
        status = _json(case / "workflow_status.json")
        fields = _open(path)
        cost = _record(inputs.get("foam_costs", [None] * (i + 1))[i])
        runs.append(Run("foam", f"r{i}", float(bench["foam"]["resolutions"][i]["dx"]), fields,
                        foam_statistics(fields, start), foam_series(fields, bench.get("parameters", {})),
                        info, cost, ok=status.get("ok", True) and fields.attrs.get("status") != "failed"))
    return runs


def load_variants(inputs: dict, bench: dict) -> list[Run]:
    """The twin's variants (config foam.variants; inputs foam_variant_fields / _cases), as runs
    labelled v_<name> at the dx of the resolution each ran at; no metric looks at them."""
    runs = []
    defs = {f"v_{v['name']}": v for v in bench.get("foam", {}).get("variants", [])}
    for path, case in zip(inputs.get("foam_variant_fields", []), inputs.get("foam_variant_cases", [])):
        case = Path(case)
        label = case.parent.name
        v = defs.get(label, {})
        dx = float(bench["foam"]["resolutions"][v.get("resolution", -1)]["dx"])
        info = dict(_json(case / "foam_run.json"), label=v.get("label", label))
        fields = _open(path)
        status = _json(case / "workflow_status.json")
        runs.append(Run("foam", label, dx, fields, xr.Dataset(), xr.Dataset(), info,
                        ok=status.get("ok", True) and fields.attrs.get("status") != "failed"))
    return runs


def _record(path) -> dict:
    if not path or not Path(path).exists():
        return {}
    lines = Path(path).read_text().splitlines()
    if len(lines) < 2:
        return {}
    out = {}
    for k, v in zip(lines[0].split("\t"), lines[1].split("\t")):
        try:
            out[k] = float(v)
        except ValueError:
            out[k] = v
    return out


# ------------------------------------------------------------------ profiles

def profile(ds: xr.Dataset, name: str) -> xr.DataArray | None:
    """A statistic averaged over x (and z): a profile in y."""
    if name not in ds:
        return None
    da = ds[name]
    return da.mean([d for d in da.dims if d in ("x", "z")])


def rms_profile(ds: xr.Dataset, comp: str) -> xr.DataArray | None:
    """sqrt of the x(z)-mean variance."""
    if f"{comp}_rms" not in ds:
        return None
    da = ds[f"{comp}_rms"] ** 2
    return np.sqrt(da.mean([d for d in da.dims if d in ("x", "z")]))


# ------------------------------------------------------------------ metric kinds

def _laminar_reference(y, par):
    return M.laminar_open_channel_u(y, par["depth"], par["nu"], par.get("g", 9.81), par.get("slope_deg", 15.0))


def m_laminar_u_profile(run, par, opt, ctx):
    u = profile(run.statistics, "u_mean")
    if u is None:
        return float("nan")
    y = u["y"].values
    inside = (y > 0) & (y < par["depth"])
    return M.relative_l2(u.values[inside], _laminar_reference(y[inside], par))


def m_laminar_v_max(run, par, opt, ctx):
    v = profile(run.statistics, "v_mean")
    if v is None:
        return float("nan")
    u_max = float(_laminar_reference(par["depth"], par))
    return float(np.nanmax(np.abs(v.values)) / u_max)


def m_hydrostatic_p(run, par, opt, ctx):
    p = profile(run.statistics, "p_mean")
    if p is None:
        return float("nan")
    y = p["y"].values
    inside = y < par["depth"]
    ref = M.hydrostatic_p(y[inside], par["depth"], par.get("rho0", 1000.0), par.get("g", 9.81), par.get("slope_deg", 15.0))
    # up to a constant: an incompressible solver's pressure level is arbitrary
    sim = p.values[inside]
    return M.relative_l2(sim - np.nanmean(sim), ref - np.mean(ref)) * np.linalg.norm(ref - np.mean(ref)) / np.linalg.norm(ref)


def m_log_law_u_plus(run, par, opt, ctx):
    u = profile(run.statistics, "u_mean")
    if u is None:
        return float("nan")
    y = u["y"].values
    sel = y / par["depth"] <= opt.get("y_over_h_max", 1.0)
    return M.u_plus_error(y[sel], u.values[sel], par["u_star"], par["nu"], (opt.get("y_plus_min", 30.0), np.inf),
                          par.get("kappa", 0.41), par.get("B", 5.2))


def m_rms_intensity(run, par, opt, ctx):
    comp = opt.get("component", "u")
    r = rms_profile(run.statistics, comp)
    if r is None:
        return float("nan")
    eta = r["y"].values / par["depth"]
    lo, hi = opt.get("y_over_h", [0.1, 0.6])
    sel = (eta >= lo) & (eta <= hi)
    return M.relative_l2(r.values[sel] / par["u_star"], M.nezu_nakagawa_rms(eta[sel])[comp])


# Fronts are compared for 0 < T <= 2.7 (T = t sqrt(2g/L)), where the experiment reaches
# Z = 3 (digitisation a: Z = 3.000 at T = 2.701): later a front that runs ahead has reached
# the far wall (Z = 4) and the comparison measures the tank, not the front.  T = 0 (Z = 1
# for every method, the initial condition) is left out.  validation/benchmarks/dam_break.py cuts the
# same way.
FRONT_T_MAX = 2.7


def read_curve(path) -> tuple[np.ndarray, np.ndarray]:
    """(T, Z) of a front file: CSV with a header row, or whitespace columns with # comments."""
    path = Path(path)
    if path.suffix == ".csv":
        data = np.genfromtxt(path, delimiter=",", skip_header=1)
    else:
        data = np.genfromtxt(path, comments="#")
    return data[:, 0], data[:, 1]


def front_window(T, T_max=FRONT_T_MAX):
    """The points 0 < T <= T_max (+ 0.01, so that the experiment's T = 2.701 counts)."""
    T = np.asarray(T, dtype=float)
    return (T > 0.0) & (T <= T_max + 0.01)


def experiment_front(refdir, opt):
    """The reference front (T, Z) of a front_vs_experiment metric, cut to 0 < T <= T_max."""
    T, Z = read_curve(Path(refdir) / opt["reference"])
    keep = front_window(T, opt.get("T_max", FRONT_T_MAX))
    return T[keep], Z[keep]


def _front(run):
    s = run.series
    if "front_x" not in s or s.sizes.get("time", 0) == 0:
        return None, None
    return s["time"].values, s["front_x"].values


def m_front_vs_experiment(run, par, opt, ctx):
    t, x = _front(run)
    if t is None:
        return float("nan")
    T_ref, Z_ref = experiment_front(ctx["reference_data"], opt)
    tf, lf = M.koshizuka_scaling(par.get("L", 0.146), par.get("g", 9.81))
    return M.series_error(t * tf, x * lf, T_ref, Z_ref)["rel_rms"]


def front_difference(run, ref, par, opt) -> float:
    """Rel. RMS of a run's front x(t) against another run's, at the other's times 0 < T <= T_max."""
    t, x = _front(run)
    tr, xr_ = _front(ref)
    if t is None or tr is None:
        return float("nan")
    tf, _ = M.koshizuka_scaling(par.get("L", 0.146), par.get("g", 9.81))
    keep = front_window(tr * tf, opt.get("T_max", FRONT_T_MAX))
    return M.series_error(t, x, tr[keep], xr_[keep])["rel_rms"]


def m_front_vs_foam(run, par, opt, ctx):
    ref = ctx.get("foam_reference")
    if ref is None or run is ref:
        return float("nan")
    return front_difference(run, ref, par, opt)


def _surface(run, t):
    f = run.fields
    if "alpha_water" not in f or f.sizes.get("time", 0) == 0:
        return None
    snap = f["alpha_water"].sel(time=t, method="nearest")
    if abs(float(snap["time"]) - t) > 1e-6 + 0.51 * _dt(f):
        return None
    if "z" in snap.dims:
        snap = snap.mean("z")
    return S.contour(snap, 0.5)


def _dt(f):
    t = f["time"].values
    return float(np.min(np.diff(t))) if len(t) > 1 else 0.0


def surface_difference(run, ref, par, opt) -> float:
    """Mean distance of two runs' alpha = 0.5 surfaces at the times ``opt["times"]``, over L."""
    d = []
    for t in opt.get("times", []):
        a, b = _surface(run, t), _surface(ref, t)
        if a is not None and b is not None:
            d.append(M.surface_distance(a, b))
    return float(np.nanmean(d) / par.get("L", 1.0)) if d else float("nan")


def m_surface_distance_vs_foam(run, par, opt, ctx):
    ref = ctx.get("foam_reference")
    if ref is None or run is ref:
        return float("nan")
    return surface_difference(run, ref, par, opt)


def m_mass_drift(run, par, opt, ctx):
    s = run.series
    if "water_mass" not in s:
        return float("nan")
    return M.mass_drift(s["water_mass"].values)


def _open_channel(run, ctx):
    return OC.quantities(run, ctx["parameters"], ctx.get("start", 0.0))


def m_open_channel_u_profile(run, par, opt, ctx):
    return _open_channel(run, ctx)["u_profile"]


def m_open_channel_depth(run, par, opt, ctx):
    return _open_channel(run, ctx)["depth"]


def m_open_channel_flux(run, par, opt, ctx):
    which, method = opt.get("which", "in_vs_out"), opt.get("method", "endpoints")
    if which not in ("in_vs_out", "in_vs_analytic", "out_vs_analytic"):
        raise ValueError(f"options.which must be in_vs_out, in_vs_analytic or out_vs_analytic, got {which!r}")
    if method not in ("endpoints", "fit"):
        raise ValueError(f"options.method must be endpoints or fit, got {method!r}")
    return _open_channel(run, ctx)[f"flux_{which}_{method}"]


def m_open_channel_mass_balance(run, par, opt, ctx):
    return _open_channel(run, ctx)["mass_balance"]


def m_open_channel_number_density(run, par, opt, ctx):
    return _open_channel(run, ctx)["number_density"]


def _spillway(run, ctx):
    return SS.run_quantities(run, ctx["parameters"], ctx.get("start", 0.0))


def _spillway_vs_foam(run, ctx, difference):
    """``difference(run's summary, the twin's)`` over the window, with its noise from the run's
    batches against the twin's whole window (SS.batch_noise; the twin's own scatter not counted)."""
    ref = ctx.get("foam_reference")
    if ref is None or run is ref:
        return float("nan")
    mine, twin = _spillway(run, ctx), _spillway(ref, ctx)["summary"]
    value = difference(mine["summary"], twin)
    noise = SS.batch_noise([difference(b, twin) for b in mine.get("batches", [])])
    return {"value": value, "noise": noise} if math.isfinite(noise) else value


def m_spillway_surface_vs_foam(run, par, opt, ctx):
    return _spillway_vs_foam(run, ctx, lambda a, b: SS.surface_difference(a, b, par.get("L", 1.0)))


def m_spillway_edge_velocity_vs_foam(run, par, opt, ctx):
    edges = tuple(opt.get("edges", (1, 2, 3, 4)))
    return _spillway_vs_foam(run, ctx, lambda a, b: SS.edge_profile_difference(a, b, edges))


def m_spillway_quantity(name):
    """The quantity ``name`` of ``SS.run_quantities``, with its noise where it has one."""
    def metric(run, par, opt, ctx):
        q = _spillway(run, ctx)
        value = float(q.get(name, float("nan")))
        return {"value": value, "noise": float(q[f"{name}_noise"])} if f"{name}_noise" in q else value
    return metric


def scored(result) -> tuple[float, float | None]:
    """(value, noise) of what a metric returns: a number, or {"value", "noise"} where the metric
    knows its own noise (one standard deviation over round-off-level changes; metrics.NOISE_BAND)."""
    if isinstance(result, dict):
        noise = result.get("noise")
        return float(result["value"]), (float(noise) if noise is not None else None)
    return float(result), None


KINDS = {
    "laminar_u_profile": (m_laminar_u_profile, "analytic u(y)"),
    "laminar_v_max": (m_laminar_v_max, "v = 0"),
    "hydrostatic_p": (m_hydrostatic_p, "hydrostatic p(y)"),
    "log_law_u_plus": (m_log_law_u_plus, "log law"),
    "rms_intensity": (m_rms_intensity, "Nezu & Nakagawa (1993)"),
    "front_vs_experiment": (m_front_vs_experiment, "experiment (Koshizuka et al. 1995)"),
    "front_vs_foam": (m_front_vs_foam, "finest OpenFOAM run"),
    "surface_distance_vs_foam": (m_surface_distance_vs_foam, "finest OpenFOAM run"),
    "mass_drift": (m_mass_drift, "initial mass"),
    "open_channel_u_profile": (m_open_channel_u_profile, "analytic u(y) at x = L/2"),
    "open_channel_depth": (m_open_channel_depth, "depth H"),
    "open_channel_flux": (m_open_channel_flux, "flux in, out, rho0 q"),
    "open_channel_mass_balance": (m_open_channel_mass_balance, "mass ledger"),
    "open_channel_number_density": (m_open_channel_number_density, "number density at L/2"),
    "spillway_surface_vs_foam": (m_spillway_surface_vs_foam, "finest OpenFOAM run"),
    "spillway_edge_velocity_vs_foam": (m_spillway_edge_velocity_vs_foam, "finest OpenFOAM run"),
    "spillway_flux_balance": (m_spillway_quantity("flux_imbalance"), "flux in = flux out"),
    "spillway_steady_passes": (m_spillway_quantity("steady_passes"), "5 passes (issue 9)"),
    "spillway_mass_residual": (m_spillway_quantity("mass_residual"), "mass ledger per phase"),
}


def finest_ok(runs, solver):
    """The finest run of a solver that finished (else the finest at all), or None."""
    mine = sorted([r for r in runs if r.solver == solver], key=lambda r: r.dx)
    good = [r for r in mine if r.ok]
    return (good or mine or [None])[0]


def provenance(runs) -> dict:
    """What made the finest runs, for the page's "What made these results": the resolved SPH
    scene of the finest finished SPH run and the run record of the finest finished OpenFOAM
    run, each with the resolution it is from (the page says "the finest run's"; the first run
    found is the coarsest, r0)."""
    sph, foam = finest_ok(runs, "sph"), finest_ok(runs, "foam")
    return {
        "scene": (sph.info or {}).get("scene") if sph is not None else None,
        "scene_res": sph.res if sph is not None else None,
        "foam_info": dict(foam.info or {}) if foam is not None else {},
        "foam_res": foam.res if foam is not None else None,
    }


# ------------------------------------------------------------------ discretisation error
#
# The discretisation error of a run is its distance to the converged solution of the
# same model (same solver, same equations), never to theory or experiment: a model that
# converges to something other than the experiment would show an error that grows with
# resolution and call it convergence.  The solution compared is what the benchmark's
# trade metric looks at (its kind), on the shared grid.

def _profile_values(run, par, opt, kind):
    """(y, the x-averaged profile) that a profile metric of ``kind`` looks at."""
    if kind == "rms_intensity":
        prof = rms_profile(run.statistics, opt.get("component", "u"))
    else:
        prof = profile(run.statistics, "u_mean")
    if prof is None:
        return None, None
    y = prof["y"].values
    H = par.get("depth", np.inf)
    if kind == "log_law_u_plus":
        sel = (y > 0) & (y / H <= opt.get("y_over_h_max", 1.0))
    elif kind == "rms_intensity":
        lo, hi = opt.get("y_over_h", [0.1, 0.6])
        sel = (y / H >= lo) & (y / H <= hi)
    else:
        sel = (y > 0) & (y < H)
    return y[sel], prof.values[sel]


def profile_difference(run, ref, par, opt, kind) -> float:
    """Relative L2 of a run's profile against another run's (the same grid; else interpolated)."""
    y, a = _profile_values(run, par, opt, kind)
    yr, b = _profile_values(ref, par, opt, kind)
    if y is None or yr is None or not len(yr):
        return float("nan")
    if len(y) != len(yr) or not np.allclose(y, yr):
        a = np.interp(yr, y, a)
    return M.relative_l2(a, b)


def _profile_solution(kind):
    return lambda run, ref, par, opt: profile_difference(run, ref, par, opt, kind)


# metric kind -> (what is compared, distance between two runs of the same solver)
SOLUTIONS = {
    "laminar_u_profile": ("u_mean(y), x-averaged", _profile_solution("laminar_u_profile")),
    "open_channel_u_profile": ("u_mean(y), x-averaged", _profile_solution("open_channel_u_profile")),
    "log_law_u_plus": ("u_mean(y), x- and z-averaged", _profile_solution("log_law_u_plus")),
    "rms_intensity": ("RMS profile, x- and z-averaged", _profile_solution("rms_intensity")),
    "front_vs_experiment": ("surge front x(t), 0 < T <= 2.7", front_difference),
    "front_vs_foam": ("surge front x(t), 0 < T <= 2.7", front_difference),
    "surface_distance_vs_foam": ("free surface alpha = 0.5", surface_difference),
    "spillway_surface_vs_foam": ("time-mean surface height along the chute",
                                 lambda run, ref, par, opt: SS.surface_difference(
                                     SS.run_quantities(run, par, opt["_start"])["summary"],
                                     SS.run_quantities(ref, par, opt["_start"])["summary"], par.get("L", 1.0))),
}
SOLUTION_NORM = {
    "laminar_u_profile": "relative L2", "open_channel_u_profile": "relative L2", "log_law_u_plus": "relative L2",
    "rms_intensity": "relative L2", "front_vs_experiment": "relative RMS", "front_vs_foam": "relative RMS",
    "surface_distance_vs_foam": "mean surface distance / L",
    "spillway_surface_vs_foam": "mean |surface height difference| / step height",
}


def discretisation(bench: dict, runs: list[Run]) -> dict:
    """Per solver: each finished run's distance to the finest finished run of the same
    solver, and the observed order and discretisation errors by generalised Richardson
    extrapolation from three or more resolutions (``metrics.richardson``).

    The solution compared is that of the benchmark's trade metric (``SOLUTIONS``);
    with fewer than three resolutions, or differences that do not converge, the
    reference is the finest run and no order is given."""
    par = bench.get("parameters", {})
    trade = next((m for m in bench["metrics"] if m["name"] == bench["trade_metric"]), None)
    kind = trade["kind"] if trade else None
    out = {}
    for solver in ("sph", "foam"):
        mine = sorted([r for r in runs if r.solver == solver and r.ok], key=lambda r: -r.dx)
        if kind not in SOLUTIONS or not mine:
            out[solver] = {"quantity": None, "reference": None, "order": float("nan"), "runs": [],
                           "note": "no run" if mine == [] else f"no solution defined for metric kind {kind}"}
            continue
        what, diff = SOLUTIONS[kind]
        # the window start rides along for the solutions that average over time
        opt = {**trade.get("options", {}), "_start": float(bench.get("statistics", {}).get("start", 0.0))}
        finest = mine[-1]
        rows = []
        for r in mine:
            row = {"res": r.res, "dx": r.dx, "size": r.size, "wall_time_s": r.wall_time,
                   "solver_time_s": r.solver_time, "error": float("nan")}
            try:
                row["difference_to_finest"] = 0.0 if r is finest else float(diff(r, finest, par, opt))
            except Exception as err:  # reported, not fatal
                row.update(difference_to_finest=float("nan"), failure=f"{type(err).__name__}: {err}")
            rows.append(row)
        coarse = rows[:-1]
        fit = M.richardson([x["dx"] for x in coarse], [x["difference_to_finest"] for x in coarse], finest.dx)
        richardson_ok = math.isfinite(fit["order"])
        if richardson_ok:
            for x, e in zip(coarse, fit["error"]):
                x["error"] = e
            rows[-1]["error"] = fit["error_finest"]
            reference = f"Richardson extrapolation from {', '.join(x['res'] for x in rows)} (validation.metrics.richardson)"
        else:
            reference = f"the finest run {finest.res}" if len(rows) > 1 else None
        out[solver] = {
            "quantity": what, "norm": SOLUTION_NORM[kind], "reference": reference, "finest": finest.res,
            "order": fit["order"], "error_finest": fit["error_finest"], "note": fit["note"] if not richardson_ok else "",
            "runs": rows,
        }
    return out


# ------------------------------------------------------------------ the reference's spread, published peers
#
# A metric's options may name files scored on the same metric as the runs:
#   spread: other data of the reference itself (a second digitisation, another experiment,
#           a DNS against the formula used): how far the reference is known only to within;
#   peers:  published numerical results of the same benchmark.
# Each entry: {label, file (under reference_data), source}.

def _score_front_file(refdir, entry, par, opt):
    T, Z = read_curve(Path(refdir) / entry["file"])
    T_ref, Z_ref = experiment_front(refdir, opt)
    return M.series_error(T, Z, T_ref, Z_ref)["rel_rms"]


def _dns_profile(refdir, entry):
    """Columns y/h, y+, U+, u'+, v'+, w'+ of a channel DNS profile (e.g. HoyasJimenez_*.prof)."""
    data = np.genfromtxt(Path(refdir) / entry["file"], comments="%")
    return {"eta": data[:, 0], "y_plus": data[:, 1], "U": data[:, 2], "u": data[:, 3], "v": data[:, 4], "w": data[:, 5]}


def _score_dns_log_law(refdir, entry, par, opt):
    d = _dns_profile(refdir, entry)
    sel = d["eta"] <= opt.get("y_over_h_max", 1.0)
    return M.u_plus_error(d["y_plus"][sel], d["U"][sel], 1.0, 1.0, (opt.get("y_plus_min", 30.0), np.inf),
                          par.get("kappa", 0.41), par.get("B", 5.2))


def _score_dns_rms(refdir, entry, par, opt):
    d = _dns_profile(refdir, entry)
    comp = opt.get("component", "u")
    lo, hi = opt.get("y_over_h", [0.1, 0.6])
    sel = (d["eta"] >= lo) & (d["eta"] <= hi)
    return M.relative_l2(d[comp][sel], M.nezu_nakagawa_rms(d["eta"][sel])[comp])


SCORERS = {
    "front_vs_experiment": _score_front_file,
    "log_law_u_plus": _score_dns_log_law,
    "rms_intensity": _score_dns_rms,
}


def reference_scores(metric: dict, reference_data, par: dict) -> dict:
    """{"spread": [...], "peers": [...]}: each entry of the metric's options scored on the metric."""
    opt = metric.get("options", {})
    out = {"spread": [], "peers": []}
    score = SCORERS.get(metric["kind"])
    for group in ("spread", "peers"):
        for entry in opt.get(group, []):
            try:
                value = float(score(reference_data, entry, par, opt)) if score else float("nan")
                message = "" if score else f"no scorer for metric kind {metric['kind']}"
            except Exception as err:
                value, message = float("nan"), f"{type(err).__name__}: {err}"
            out[group].append({"label": entry["label"], "file": entry.get("file"), "source": entry.get("source", ""),
                               "value": value, **({"error": message} if message else {})})
    return out


def evaluate(bench: dict, runs: list[Run], reference_data) -> dict:
    """Every metric for every run, the summary rows and the observed orders."""
    par = bench.get("parameters", {})
    ctx = {"reference_data": reference_data, "foam_reference": finest_ok(runs, "foam"), "parameters": par,
           "start": float(bench.get("statistics", {}).get("start", 0.0))}
    records = []
    for run in runs:
        values, noise = {}, {}
        for m in bench["metrics"]:
            fn, _ = KINDS[m["kind"]]
            try:
                values[m["name"]], n = scored(fn(run, par, m.get("options", {}), ctx)) if run.ok else (float("nan"), None)
                if n is not None:
                    noise[m["name"]] = n
            except Exception as err:  # a metric that cannot be computed is reported, not fatal
                values[m["name"]] = float("nan")
                values.setdefault("_errors", {})[m["name"]] = f"{type(err).__name__}: {err}"
        records.append({
            "solver": run.solver, "res": run.res, "dx": run.dx, "size": run.size,
            "wall_time_s": run.wall_time, "max_rss_mb": run.cost.get("max_rss", float("nan")),
            "solver_wall_time_s": float(run.info.get("wall_time_s", float("nan"))),
            "solver_time_s": run.solver_time,
            "steps": run.info.get("steps", run.info.get("time_steps")),
            "status": run.info.get("status", "finished" if run.ok else "failed"), "ok": run.ok,
            # how far a run that did not finish got, and why (SPH's run.json: time, message)
            "t_reached": run.info.get("time"), "message": run.info.get("message"),
            "metrics": values, "noise": noise,
        })
    summary = []
    for m in bench["metrics"]:
        row = {"name": m["name"], "kind": m["kind"], "reference": KINDS[m["kind"]][1],
               "label": vocabulary.metric_label(m["kind"], m.get("options"), m["name"]),
               # what a solver's discretisation error is measured on, where this metric's kind has one
               "solution": SOLUTIONS[m["kind"]][0] if m["kind"] in SOLUTIONS else None,
               "against": vocabulary.against(m["kind"], m.get("options")),
               "threshold": m.get("threshold"), "sense": m.get("sense", "max"), "source": m["source"]}
        for solver in ("sph", "foam"):
            fin = finest_ok(runs, solver)
            rec = next((r for r in records if fin is not None and r["solver"] == solver and r["res"] == fin.res), None)
            value = rec["metrics"][m["name"]] if rec else None
            row[solver] = value
            row[f"{solver}_pass"] = M.passes(value, m.get("threshold"), row["sense"])
            # the value's own noise where its metric measures one, and pass / fail / noise
            row[f"{solver}_noise"] = (rec.get("noise") or {}).get(m["name"]) if rec else None
            row[f"{solver}_state"] = M.state(value, m.get("threshold"), row["sense"], row[f"{solver}_noise"])
            row[f"{solver}_cost_s"] = rec["wall_time_s"] if rec else None
            row[f"{solver}_size"] = rec["size"] if rec else None
        row.update(reference_scores(m, reference_data, par))
        summary.append(row)
    disc = discretisation(bench, runs)
    trade = next((m for m in summary if m["name"] == bench["trade_metric"]), None)
    model_error = None
    if trade is not None:  # the model error: the trade metric against its reference, with its spread and peers
        model_error = {k: trade[k] for k in ("name", "kind", "reference", "threshold", "sense", "source", "spread", "peers")}
    return {"runs": records, "summary": summary, "discretisation": disc, "model_error": model_error,
            "windows": windows(bench),
            # the observed order of the discretisation error only (never of an error against theory or experiment)
            "observed_order": {s: disc[s]["order"] for s in disc}, "trade_metric": bench["trade_metric"]}


def windows(bench: dict) -> dict:
    """The statistics window of each solver: start, end, length (s) and, where the benchmark has a
    wall unit (parameters depth and u_star), its length in eddy turnovers H/u*. A benchmark whose
    metrics read no time statistics (statistics.start 0, interval 0) has none."""
    st = bench.get("statistics") or {}
    start, interval = float(st.get("start", 0.0)), float(st.get("interval", 0.0))
    if start <= 0.0 and interval <= 0.0:
        return {}
    par = bench.get("parameters", {})
    unit = (float(par["depth"]) / float(par["u_star"])) if par.get("depth") and par.get("u_star") else None
    out = {}
    for solver, end_key, start_key in (("sph", "time.end", None), ("foam", "endTime", "averageStart")):
        side = bench.get(solver) or {}
        given = side.get("set", {})
        if end_key not in given:
            continue
        t0 = float(given.get(start_key, start)) if start_key else start
        t1 = float(given[end_key])
        out[solver] = {"start": t0, "end": t1, "length_s": max(t1 - t0, 0.0),
                       "turnover_s": unit, "turnovers": (max(t1 - t0, 0.0) / unit) if unit else None}
    return out


def _clean(obj):
    """JSON without NaN (null instead)."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, np.generic):
        return _clean(obj.item())
    return obj


def dump(record: dict, path) -> None:
    Path(path).write_text(json.dumps(_clean(record), indent=1))
