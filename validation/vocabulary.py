"""One vocabulary for the summary, the verdict and every figure and page of the report.

A metric's label (what is compared, against what, in which norm and unit) from
its kind, so that no axis label or table heading is a metric id
(``u_rms_rel_l2``); what each kind is scored against (theory, experiment, the
twin, a balance); the solvers' names.
"""
from __future__ import annotations

SOLVER_NAME = {"sph": "SPH", "foam": "OpenFOAM"}

# metric kind -> (what is scored, unit). The norm is part of the phrase; '–' for dimensionless.
KIND_LABEL = {
    "laminar_u_profile": ("u(y) against the analytic profile, relative L2", "–"),
    "laminar_v_max": ("largest |v| / u_max (analytically 0)", "–"),
    "hydrostatic_p": ("p(y) against hydrostatic, relative L2", "–"),
    "log_law_u_plus": ("u+(y+) against the log law, relative L2", "–"),
    "rms_intensity": ("{c}'/u* against Nezu & Nakagawa (1993), relative L2", "–"),
    "front_vs_experiment": ("surge front against the experiment, relative RMS", "–"),
    "front_vs_foam": ("surge front against OpenFOAM, relative RMS", "–"),
    "surface_distance_vs_foam": ("free surface against OpenFOAM, mean distance / L", "–"),
    "mass_drift": ("largest mass drift |m - m0| / m0", "–"),
    "open_channel_u_profile": ("u(y) at L/2 against the analytic profile, relative L2", "–"),
    "open_channel_depth": ("largest depth error |h - H| / H", "–"),
    "open_channel_flux": ("mass flux {which}, relative", "–"),
    "open_channel_mass_balance": ("mass ledger residual / initial mass", "–"),
    "open_channel_number_density": ("number density at the inlet against L/2, |ratio - 1|", "–"),
    "spillway_surface_vs_foam": ("time-mean surface against OpenFOAM, mean |difference| / step height", "–"),
    "spillway_edge_velocity_vs_foam": ("step-edge velocity profiles against OpenFOAM, relative L2", "–"),
    "spillway_flux_balance": ("water flux in against out over the window, |in - out| / in", "–"),
    "spillway_steady_passes": ("steady passes over the chute (no 5-pass window over 1 % beyond its noise)", "passes"),
    "spillway_mass_residual": ("mass ledger residual per phase / (initial + in)", "–"),
    "discretisation": ("discretisation error (distance to the solver's converged solution)", "–"),
}
FLUX_WHICH = {"in_vs_out": "in against out", "in_vs_analytic": "in against rho0 q",
              "out_vs_analytic": "out against rho0 q"}

# what each kind is scored against: the verdict matrix's columns
KIND_AGAINST = {
    "laminar_u_profile": "theory", "laminar_v_max": "theory", "hydrostatic_p": "theory",
    "open_channel_u_profile": "theory", "open_channel_depth": "theory", "log_law_u_plus": "theory",
    "rms_intensity": "experiment", "front_vs_experiment": "experiment",
    "front_vs_foam": "twin", "surface_distance_vs_foam": "twin", "spillway_surface_vs_foam": "twin",
    "spillway_edge_velocity_vs_foam": "twin",
    "mass_drift": "balance", "open_channel_flux": "balance", "open_channel_mass_balance": "balance",
    "open_channel_number_density": "balance", "spillway_flux_balance": "balance",
    "spillway_steady_passes": "balance", "spillway_mass_residual": "balance",
}
AGAINST = ("theory", "experiment", "twin", "balance")
AGAINST_LABEL = {"theory": "theory", "experiment": "experiment", "twin": "the twin (other solver)",
                 "balance": "conservation / steadiness"}


def against(kind: str, options: dict | None = None) -> str:
    if kind == "open_channel_flux" and (options or {}).get("which", "in_vs_out") != "in_vs_out":
        return "theory"
    return KIND_AGAINST.get(kind, "theory")


def metric_label(kind: str, options: dict | None = None, name: str | None = None, unit: bool = True) -> str:
    """A metric's words: 'u'/u* against Nezu & Nakagawa (1993), relative L2 (–)'."""
    options = options or {}
    text, u = KIND_LABEL.get(kind, (None, ""))
    if text is None:  # an unknown kind: its name, made readable
        return (name or kind).replace("_", " ")
    comp = options.get("component")
    if comp is None and name and kind == "rms_intensity":
        comp = name.split("_")[0]
    text = text.format(c=comp or "u", which=FLUX_WHICH.get(options.get("which", "in_vs_out"), "in against out"))
    return f"{text} ({u})" if unit and u else text


def short_label(kind: str, options: dict | None = None, name: str | None = None) -> str:
    """The label without its norm: 'u'/u* against Nezu & Nakagawa (1993)'."""
    return metric_label(kind, options, name, unit=False).split(", ")[0]
