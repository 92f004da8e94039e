"""Scenes: YAML files that declare geometry, phases, physics, numerics and output.

A scene is checked on load against ``SCHEMA`` (JSON Schema, via the
``jsonschema`` library) and then against the facts a schema cannot express
(vector lengths, phases that exist, particles inside the domain and outside
the walls).  Every mistake raises ``SceneError`` with one line naming the key
path, the bad value and what is allowed; the CLI prints it and exits 2.

Built-in scenes live in ``sph/scenes/`` and load by name.

Every entry of ``SCHEMA`` carries a ``description`` (``_d``): what the key
means, its source and why; ``scripts/options_reference.py`` writes
docs/options.md from them, and tests/test_docs.py fails when an entry has
none or the committed file is stale.  A new option comes with its
description and a regenerated docs/options.md.
"""
from __future__ import annotations

import copy
import math
import os
import re
from importlib import resources
from pathlib import Path

import jsonschema
import numpy as np
import yaml

from . import boundaries, half_pairs, initial_velocity, integrators, shifting, walls
from .kernel import KERNELS
from .callbacks import MAX_TIMES   # the run loop's schedules (output and statistics times)
from .particles import lattice_block

NUMBER = {"type": "number"}
POSITIVE = {"type": "number", "exclusiveMinimum": 0}
VECTOR = {"type": "array", "items": NUMBER, "minItems": 2, "maxItems": 3}
PAIR_MODES = ("half", "gather")   # numerics.pairs: the neighbour passes (sph/half_pairs.py, sph/forces.py)
POINT2 = {"type": "array", "items": NUMBER, "minItems": 2, "maxItems": 2}


def _object(properties: dict, required=(), **extra) -> dict:
    return {"type": "object", "properties": properties, "required": list(required),
            "additionalProperties": False, **extra}


def _d(schema: dict, description: str) -> dict:
    """``schema`` with a ``description`` (what the key means, its source and why): a copy, so
    that shared pieces (POSITIVE, VECTOR) stay undescribed.  Validation ignores it;
    scripts/options_reference.py writes docs/options.md from these."""
    return {**schema, "description": description}


# A box that moves (a gate lifted, a sluice): velocity reached after a
# constant-acceleration ramp from `start`, held until `stop` (sph/walls.py).
MOTION = _object({"velocity": _d(VECTOR, "the speed reached (m/s)"),
                  "start": _d({"type": "number", "minimum": 0}, "time the motion starts (s)"),
                  "ramp": _d({"type": "number", "minimum": 0},
                             "time to reach `velocity` at constant acceleration (s; 0: at once)"),
                  "stop": _d(POSITIVE, "time the box stops (s; absent: never)")}, ["velocity"],
                 description="a box that moves with a prescribed speed (a gate lifted; sph/walls.py)")

WALL = {
    "oneOf": [
        _object({"type": {"const": "segment"}, "start": _d(POINT2, "one end (m)"), "end": _d(POINT2, "the other end (m)")},
                ["type", "start", "end"], description="2D: a straight wall between two points"),
        _object({"type": {"const": "polyline"},
                 "points": _d({"type": "array", "items": POINT2, "minItems": 2},
                              "the vertices in order (m); closed if the last equals the first")},
                ["type", "points"], description="2D: connected segments (a tank, a stepped chute)"),
        # a plane may be free-slip under the scene's wall_layer (a lid: sph/boundaries.py)
        _object({"type": {"const": "plane"}, "point": _d(VECTOR, "a point of the plane (m)"),
                 "normal": _d(VECTOR, "the normal, pointing into the fluid"),
                 "treatment": _d({"enum": ["wall_layer", "free_slip"]},
                                 "this plane's own treatment under the scene's wall_layer: free_slip is a lid "
                                 "without wall shear (sph/boundaries.py)")},
                ["type", "point", "normal"], description="an infinite plane (a line in 2D)"),
        _object({"type": {"const": "box"}, "lo": _d(VECTOR, "lower corner (m)"), "hi": _d(VECTOR, "upper corner (m)"),
                 "motion": MOTION}, ["type", "lo", "hi"],
                description="a solid box, fluid outside it (an obstacle, a gate)"),
    ]
}

# A fluid block's initial velocity (sph/initial_velocity.py), one form per
# `profile` or a `file`.  The branch is picked by if/then on `profile`, not by
# oneOf: a oneOf error reports the branch that got furthest, which for a typo
# in a parabola is the uniform branch's "'uniform' was expected".
PERTURBATION = _object({"amplitude": _d(POSITIVE, "RMS of the added field over the block's points (m/s)"),
                        "seed": _d({"type": "integer", "minimum": 0}, "random seed: same seed, same field"),
                        "modes": _d({"type": "integer", "minimum": 1, "maximum": 256},
                                    "random Fourier modes of the potential (default 8)"),
                        "wavelength": _d(POSITIVE, "wavelength of the modes (m); default half the block's "
                                                   "smallest extent"),
                        "bed": _d(NUMBER, "y of the bed where the field vanishes (m); default the profile's bed")},
                       ["amplitude", "seed"],
                       description="a divergence-free random field added to the velocity, the curl of a random "
                                   "potential (Kraichnan 1970), damped to zero at the bed")
_BED_PROFILE = {"depth": _d(POSITIVE, "depth H of the layer (m)"),
                "bed": _d(NUMBER, "y of the bed y_b (m); y is the bed-normal axis"),
                "direction": _d(VECTOR, "unit direction of the flow (default +x)"),
                "perturbation": PERTURBATION}
VELOCITY_FORMS = {
    "uniform": _object({"profile": {"const": "uniform"}, "value": _d(VECTOR, "the velocity (m/s)"),
                        "perturbation": PERTURBATION},
                       ["profile", "value"], description="the same velocity everywhere"),
    "parabola": _object({"profile": {"const": "parabola"},
                         "u_max": _d(POSITIVE, "surface speed U (m/s); default the steady film down the "
                                               "slope, g_s H^2 / (2 nu)"),
                         **_BED_PROFILE}, ["profile", "depth", "bed"],
                        description="half plane Poiseuille u = U (2 eta' - eta'^2), eta' = (y - y_b)/H: "
                                    "the laminar open channel"),
    "log_law": _object({"profile": {"const": "log_law"},
                        "u_star": _d(POSITIVE, "friction velocity u* (m/s); default sqrt(g_s H), uniform flow "
                                               "down the slope"),
                        "roughness": _d({"type": "number", "minimum": 0},
                                        "k_s (m); absent or 0: smooth wall, else Nikuradse's fully rough law"),
                        "kappa": _d(POSITIVE, "von Karman constant (default the wall law's 0.41)"),
                        "B": _d(NUMBER, "log-law intercept (default the wall law's 5.2)"),
                        **_BED_PROFILE}, ["profile", "depth", "bed"],
                       description="the law of the wall: u+ = y+ in the sublayer, ln(y+)/kappa + B above "
                                   "(Pope 2000, ch. 7)"),
}
VELOCITY = {
    "type": "object",
    "description": "a velocity profile or a file (sph/initial_velocity.py); a fluid block without one starts "
                   "at rest, an inflow needs one",
    "properties": {"profile": _d({"enum": list(VELOCITY_FORMS)}, "the form: uniform, parabola or log_law")},
    "allOf": [{"if": {"required": ["file"]},
               "then": _object({"file": _d({"type": "string", "minLength": 1},
                                           "netCDF file of points x y [z] and velocities u v [w] (e.g. an "
                                           "OpenFOAM field), interpolated onto the particles; relative to the "
                                           "scene's folder"),
                                "perturbation": PERTURBATION},
                               ["file"]),
               "else": {"required": ["profile"]}}]
    + [{"if": {"properties": {"profile": {"const": name}}, "required": ["profile"]}, "then": form}
       for name, form in VELOCITY_FORMS.items()],
}

# An opening: a line (2D) or plane strip (3D) through `point`, crossed along
# `normal` (the flow direction), `width` long along the tangent (-n_y, n_x);
# an inflow carries `depth` of `phase` with a velocity profile along the
# normal, its tangent coordinate s as the distance from the bed.
OPENING = _object(
    {"type": _d({"enum": ["inflow", "outflow"]},
                "inflow: buffer particles fed at the line become fluid when they cross it; outflow: fluid that "
                "crosses it becomes buffer particles, removed beyond the buffer"),
     "point": _d(VECTOR, "a point of the line, where the tangent coordinate s starts (m)"),
     "normal": _d(VECTOR, "the direction of the flow across the line (in the x-y plane)"),
     "width": _d(POSITIVE, "length of the opening along the tangent (-n_y, n_x) (m)"),
     "span": _d(POINT2, "3D: [z_lo, z_hi] of the strip (m)"),
     "phase": _d({"type": "string"}, "inflow: the phase it feeds (default water)"),
     "depth": _d(POSITIVE, "inflow: the depth that carries fluid (m; default the width)"),
     "velocity": VELOCITY,
     "density": _d({"enum": ["hydrostatic", "rest", "frozen", "zero_gradient"]},
                   "buffer density: an inflow's hydrostatic (default) or rest (rho_0); an outflow's frozen at "
                   "the crossing (default) or zero_gradient (the fluid's Shepard density every step)"),
     "layers": _d({"type": "integer", "minimum": 1, "maximum": 20},
                  "buffer rows of r0; default ceil(2h/r0) + 1, so the buffer covers the kernel's support")},
    ["type", "point", "normal", "width"],
    allOf=[{"if": {"properties": {"type": {"const": "inflow"}}}, "then": {"required": ["velocity"]}}],
    description="an inflow or outflow line (2D) or strip (3D) with its buffer (sph/open_boundaries.py)",
)

SCHEMA = _object(
    {
        "name": _d({"type": "string"}, "the scene's name (a built-in loads by it)"),
        "description": _d({"type": "string"}, "what the scene is, in prose"),
        "base": _d({"type": "string"},
                   "a built-in scene this one extends: the base's keys are read first and this scene's "
                   "replace them, mappings key by key, lists whole (a variant kept as the base plus "
                   "what it changes)"),
        "dimension": _d({"type": "integer", "enum": [2, 3]}, "2D or 3D"),
        "domain": _object(
            {"lo": _d(VECTOR, "lower corner (m)"), "hi": _d(VECTOR, "upper corner (m)"),
             "periodic": _d({"type": "array", "items": {"type": "boolean"}},
                            "per axis: a particle leaving one side re-enters on the other")},
            ["lo", "hi"], description="the box particles live in; one leaving it is removed",
        ),
        "particles": _object(
            {"spacing": _d(POSITIVE, "r0, the initial lattice spacing (m)"),
             "h_over_spacing": _d({"type": "number", "exclusiveMinimum": 1, "maximum": 3},
                                  "h / r0; the kernel's support is 2h (the paper's 1.3)"),
             "kernel": _d({"enum": list(KERNELS)},
                          "the smoothing kernel, support 2h: cubic_spline (the paper's (12)), wendland_c2 or "
                          "wendland_c4 (Wendland 1995; Dehnen & Aly 2012: no pairing at wide h / r0); "
                          "sph/kernel.py")},
            ["spacing"], description="the initial lattice and the kernel width",
        ),
        "phases": {
            "type": "object",
            "minProperties": 1,
            "description": "one entry per phase, by name (water, air, ...)",
            "additionalProperties": _object(
                {"rho0": _d(POSITIVE, "rest density rho_0 (kg/m3)"),
                 "mu": _d({"type": "number", "minimum": 0}, "dynamic viscosity (Pa s)"),
                 "c0": _d(POSITIVE, "numerical sound speed (m/s) of (11), about 10 x the largest speed, so "
                                    "the density varies by about 1 %"),
                 "gamma": _d({"type": "number", "minimum": 1},
                             "exponent of the equation of state (11) (7; air as an ideal gas 1.4)")},
                ["rho0", "mu", "c0"], description="a phase's fluid: the equation of state (11) and viscosity",
            ),
        },
        "fluid": _d({
            "type": "array",
            "minItems": 1,
            "items": _object(
                {"phase": _d({"type": "string"}, "the block's phase"),
                 "lo": _d(VECTOR, "lower corner of the block (m)"), "hi": _d(VECTOR, "upper corner of the block (m)"),
                 "hydrostatic_surface": _d(NUMBER, "y of the free surface the initial pressure is hydrostatic "
                                                   "below (m)"),
                 "velocity": VELOCITY,
                 # half-planes that cut the box: points with (x - point).normal >= 0 are kept
                 # (normal into the fluid, as a plane wall's), e.g. water under a sloping surface
                 "clip": _d({"type": "array", "items": _object({"point": _d(VECTOR, "a point of the half-plane's "
                                                                                     "edge (m)"),
                                                                "normal": _d(VECTOR, "points into the kept side")},
                                                               ["point", "normal"])},
                            "half-planes that cut the box: points with (x - point).normal >= 0 are kept (water "
                            "under a sloping surface)")},
                ["phase", "lo", "hi"],
            ),
        }, "blocks of particles on the lattice at t = 0; points closer than r0/2 to a wall are not placed"),
        # inflow and outflow buffers (sph/open_boundaries.py)
        "open_boundaries": _d({"type": "array", "items": OPENING},
                              "inflow and outflow buffers (sph/open_boundaries.py)"),
        "gravity": _object({"magnitude": _d({"type": "number", "minimum": 0}, "|g| (m/s2)"),
                            "slope_deg": _d({"type": "number", "minimum": -90, "maximum": 90},
                                            "the frame tilted with a slope: g = (g sin, -g cos, 0), flow down "
                                            "the slope is +x")},
                           description="gravity in the scene's frame"),
        # m/s^2 added to gravity (sph/simulation.gravity_vector): drives a closed channel
        "body_force": _d(VECTOR, "an acceleration (m/s2) added to gravity (sph/simulation.gravity_vector): "
                                 "drives a closed channel"),
        "walls": _object(
            {"treatment": _d({"enum": list(boundaries.TREATMENTS)},
                             "wall_layer: the paper's wall layer with the wall law (17); free_slip: the same "
                             "without shear; repulsive: Monaghan's (1994) wall force; none"),
             "geometry": _d({"type": "array", "items": WALL}, "the walls, as geometry (sph/walls.py)"),
             "repulsive_strength": _d(POSITIVE, "D of the repulsive force (m2/s2), of the order of the squared "
                                                "largest speed (Monaghan: 5 g H)"),
             # the support and wall layer at corners (sph/walls.py)
             "corners": _d({"enum": list(walls.CORNERS)},
                           "faces: each plane's support; exact: the support face by face and no wall layer "
                           "past a convex edge, so a jet separates from it (sph/walls.py)"),
             # wall-layer options (sph/boundaries.py, issue 12), off by default
             "wall_stress": _d({"enum": list(boundaries.WALL_STRESS)},
                               "row: (17) as printed, u*^2/r0 per unit mass (twice tau_w once h > 1.5 r0 puts two "
                               "rows in the layer: a run warns); layer: u*^2/L_a, L_a the layer's "
                               "fluid volume per wall area, so the bed feels tau_w also when the layer "
                               "disorders (sph/boundaries.py)"),
             "friction": _d({"enum": list(boundaries.FRICTION)},
                            "explicit as printed, or implicit: the wall shear backward-Euler in v_t, stable for "
                            "any dt"),
             "gradient_correction": _d({"type": "boolean"},
                                       "the velocity gradient (16) renormalised within 2h of a wall (Randles & "
                                       "Libersky 1996): exact for linear fields there"),
             # false: the tangential divergence from the printed sum (16) (sph/forces.py, raw_div_t)
             "divergence_correction": _d({"type": "boolean"},
                                         "false: with gradient_correction, the wall layer's tangential "
                                         "divergence from the printed sum (16) (sph/forces.py, raw_div_t)"),
             # the tangential part of the pressure gradient's wall correction (sph/boundaries.py)
             "tangential_pressure_correction": _d({"type": "boolean"},
                                                  "the tangential part of the pressure gradient's wall "
                                                  "correction, which no neighbour feels back; a channel may "
                                                  "switch it off (sph/boundaries.py)"),
             # where the wall law is solved: each particle's r_n, or max(r_n, r0/2) (sph/boundaries.py)
             "wall_law_height": _d({"enum": list(boundaries.WALL_LAW_HEIGHT)},
                                   "where the wall law is solved: particle (its own r_n, as printed) or "
                                   "first_row (max(r_n, r0/2): a particle's velocity is a kernel average)")},
            description="wall treatment, geometry and the wall layer's options",
        ),
        "physics": _object(
            {"les": _d({"oneOf": [{"type": "null"},
                                  _object({"model": _d({"const": "smagorinsky"}, "the sub-filter model"),
                                           "C_S": _d({"type": "number", "exclusiveMinimum": 0, "maximum": 1},
                                                     "nu_t = C_S h^2 |S| (15): the square of the classical "
                                                     "constant (default 0.01)")},
                                          ["model"])]},
                       "Smagorinsky sub-filter viscosity (14)-(16) (sph/turbulence.py); null: off"),
             "artificial_viscosity": _d({"oneOf": [{"type": "null"},
                                                   _object({"alpha": _d({"type": "number", "exclusiveMinimum": 0,
                                                                         "maximum": 10},
                                                                        "alpha of Monaghan's term")},
                                                           ["alpha"])]},
                                        "Monaghan's artificial viscosity (the paper's foil); null: off"),
             "lattice_correction": _d({"enum": ["lattice", "sheared", "none", "local"]},
                                      "C_mu divided by the ratio the discrete sums deliver: on a lattice, on "
                                      "rows slid at random, none (continuum), or local per particle "
                                      "(sph/viscosity.py)"),
             # stability options, see sph/density_diffusion.py
             "density_diffusion": _d({"oneOf": [{"type": "null"},
                                                _object({"delta": _d({"type": "number", "exclusiveMinimum": 0,
                                                                      "maximum": 1}, "delta of delta-SPH"),
                                                         "hydrostatic": _d({"type": "boolean"},
                                                                           "the hydrostatic correction of "
                                                                           "Fourtakas et al. 2019 (default true)")},
                                                        ["delta"])]},
                                     "delta-SPH (Molteni & Colagrossi 2009), a stability option not in the "
                                     "paper (sph/density_diffusion.py); null: off"),
             # true/false, or the phases it acts on (sph/density_diffusion.py)
             "density_floor": _d({"oneOf": [{"type": "boolean"},
                                            {"type": "array", "items": {"type": "string"}, "minItems": 1}]},
                                 "rho >= rho_0 (Hughes & Graham 2010): true, false, or the phases it acts on "
                                 "(sph/density_diffusion.py)"),
             # Pa added to every phase's pressure (sph/eos.py): closed scenes with air only
             "background_pressure": _d({"type": "number", "minimum": 0},
                                       "Pa added to every phase's pressure, for scenes without a free surface "
                                       "(sph/eos.py); snapshots keep the gauge pressure"),
             "continuity": _d({"enum": [None, "mass", "volume"]},
                              "mass: (9) as printed; volume: weighted by V_b; null: mass for one phase, volume "
                              "for two"),
             # the pressure term of (8); "interface": Colagrossi & Landrini (2003), "rkgc": Zhang, Adams &
             # Hu (2024), see sph/forces.py
             "pressure_gradient": _d({"enum": ["symmetric", "interface", "difference", "rkgc"]},
                                     "the pressure term of (8): symmetric as printed; interface: (p_a + p_b)/"
                                     "(rho_a rho_b) (Colagrossi & Landrini 2003) for density ratios; difference: "
                                     "no force from a uniform pressure, an experiment; rkgc: the interface form "
                                     "with the reverse kernel-gradient correction (Zhang, Adams & Hu 2024), "
                                     "conservative, exact for a linear pressure on a lattice, an experiment for "
                                     "closed scenes (sph/forces.py)"),
             # particle shifting (sph/shifting.py); null: off
             "shifting": _d({"oneOf": [{"type": "null"}, _object(
                 {"coefficient": _d({"type": "number", "exclusiveMinimum": 0, "maximum": 10},
                                    "A of D = A h |v| dt (Skillen et al. 2013; default 2)"),
                  "surface_threshold": _d({"oneOf": [{"type": "null"},
                                                     {"type": "number", "exclusiveMinimum": 0, "maximum": 3}]},
                                          "div r below which a particle is at a free surface and does not move; "
                                          "null: every particle moves (no free surface)"),
                  # null (the resolved default): every phase
                  "phases": _d({"oneOf": [{"type": "null"},
                                          {"type": "array", "items": {"type": "string"}, "minItems": 1}]},
                               "the phases that move; null: every phase"),
                  # all: every particle; wall_layer: the wall layer's particles only, against their mirror images
                  "region": _d({"enum": list(shifting.REGIONS)},
                               "all: every particle; wall_layer: the wall layer's particles only, against their "
                               "mirror images")})]},
                            "Fickian particle shifting (Lind et al. 2012), a stability option not in the paper "
                            "(sph/shifting.py); null: off"),
             },
            description="the model's terms and options; each option off by default, costing nothing when off",
        ),
        "numerics": _object(
            {"integrator": _d({"enum": list(integrators.INTEGRATORS)},
                              "euler (the paper's first order, density before velocity) or symplectic "
                              "(velocity Verlet, second order) (sph/integrators.py)"),
             "dt_factor": _d({"type": "number", "exclusiveMinimum": 0, "maximum": 4},
                             "multiplies the stable time step (CFL, viscous and force limits)"),
             "density_band": _d({"type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1},
                                "a run stops when a density leaves rho_0 (1 +- band)"),
             "cell_divisions": _d({"type": "integer", "minimum": 1, "maximum": 4},
                                  "k: link cells of width 2h/k (1: the paper's 2h) (sph/neighbours.py)"),
             # the momentum pass reuses the continuity pass's pairs (sph/forces.py)
             "neighbour_list": _d({"type": "boolean"},
                                  "the momentum pass reuses the pairs the continuity pass listed (sph/forces.py)"),
             "pairs": _d({"enum": list(PAIR_MODES)},
                         "half: each pair evaluated once and added to both particles (sph/half_pairs.py); "
                         "gather: each particle sums over all its neighbours (sph/forces.py), for comparison")},
            description="time stepping and neighbour search",
        ),
        "time": _object({"end": _d(POSITIVE, "end time (s)"),
                         "output_interval": _d(POSITIVE, "time between snapshots (s)")},
                        ["end", "output_interval"], description="the run's end and its snapshots"),
        "statistics": _d({"oneOf": [{"type": "null"}, _object(
            {"grid": _object({a: _d({"type": "array", "prefixItems": [NUMBER, NUMBER, {"type": "integer", "minimum": 1}],
                                     "minItems": 3, "maxItems": 3}, f"[lo, hi, n] of the grid along {a} (m)")
                              for a in "xyz"}, ["x", "y"],
                             description="the grid the particles are interpolated onto (sph/grid.py); z in 3D"),
             "start": _d({"type": "number", "minimum": 0}, "time the averaging starts (s): skip the spin-up"),
             "interval": _d(POSITIVE, "time between samples (s)"),
             "normalisation": _d({"enum": ["none", "shepard", "linear"]},
                                 "the interpolation (18): none as printed, shepard, or linear "
                                 "(sph/interpolation.py)")},
            ["grid", "interval"])]},
            "time means, RMS and <u'v'> on a grid during the run, DIR/statistics.nc (sph/run_statistics.py); "
            "null: off"),
    },
    ["name", "dimension", "domain", "particles", "phases", "fluid", "time"],
    description="a scene: geometry, phases, physics, numerics and output",
)


DEFAULTS = {
    "description": "",
    "particles": {"h_over_spacing": 1.3, "kernel": "cubic_spline"},   # the paper's h = 1.3 r0 and (12)
    "gravity": {"magnitude": 9.81, "slope_deg": 0.0},
    "walls": {"treatment": "wall_layer", "geometry": [], "corners": "faces",
              "wall_stress": "row", "friction": "explicit", "gradient_correction": False,
              "divergence_correction": True,
              "tangential_pressure_correction": True, "wall_law_height": "particle"},
    "physics": {"les": None, "artificial_viscosity": None, "lattice_correction": "lattice",
                # None: the paper's mass form (9) for one phase, the volume form for two
                "continuity": None,
                # the paper's p_a/rho_a^2 + p_b/rho_b^2; "interface" for density ratios (sph/forces.py)
                "pressure_gradient": "symmetric",
                # stability options (sph/density_diffusion.py), off as in the paper
                "density_diffusion": None, "density_floor": False,
                "background_pressure": 0.0, "shifting": None},
    "statistics": None,   # in-run grid statistics (sph/run_statistics.py), off by default
    "numerics": {"integrator": "euler", "dt_factor": 1.0, "density_band": 0.3, "cell_divisions": 2,
                 "neighbour_list": True, "pairs": "half"},
}
PHASE_DEFAULTS = {"gamma": 7.0}
# physics.shifting when given (sph/shifting.py); phases None: every phase
SHIFTING_DEFAULTS = {"coefficient": shifting.COEFFICIENT, "surface_threshold": None, "phases": None,
                     "region": "all"}


# JSON Schema counts 2.0 as an integer; the solver takes counts and the dimension as Python ints
# (range(2.0) is a TypeError deep inside), so here an integer is an int, and not a bool
Validator = jsonschema.validators.extend(
    jsonschema.Draft202012Validator,
    type_checker=jsonschema.Draft202012Validator.TYPE_CHECKER.redefine(
        "integer", lambda checker, value: isinstance(value, int) and not isinstance(value, bool)))


class SceneError(ValueError):
    """A scene that cannot run; the message is one line naming the key and the allowed values."""


def builtin_dir() -> Path:
    return Path(str(resources.files("sph") / "scenes"))


def builtin_names() -> list[str]:
    return sorted(p.stem for p in builtin_dir().glob("*.yaml"))


def _merge(base: dict, extra: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in extra.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _show(part) -> str:
    """A key as printed in a message: itself, or its repr where it holds a line break or a control."""
    text = str(part)
    return text if text.isprintable() else repr(text)


def _path(parts) -> str:
    return ".".join(_show(p) for p in parts) or "(top level)"


def _format(err: jsonschema.ValidationError) -> str:
    """One line for the most specific schema error."""
    while err.context:  # oneOf: report the branch that got furthest, one of the right type first
        err = max(err.context, key=lambda e: (len(e.absolute_path), e.validator not in ("type", "const")))
    where = _path(err.absolute_path)
    if err.validator == "additionalProperties":
        allowed = ", ".join(sorted(err.schema.get("properties", {}))) or "(none)"
        extra = sorted(set(err.instance) - set(err.schema.get("properties", {})))
        return f"{where}: unknown key {', '.join(map(repr, extra))}; allowed keys: {allowed}"
    if err.validator == "required":
        return f"{where}: {err.message}"
    if err.validator == "enum":
        return f"{where} = {err.instance!r}: not one of {', '.join(map(repr, err.validator_value))}"
    return f"{where} = {err.instance!r}: {err.message}"


def _check_finite(node, parts: list, origin: str) -> None:
    """Every number of a scene is finite: YAML's .nan and .inf, or --set x=nan, are refused."""
    if isinstance(node, dict):
        for key, value in node.items():
            _check_finite(value, parts + [key], origin)
    elif isinstance(node, list):
        for k, value in enumerate(node):
            _check_finite(value, parts + [k], origin)
    elif isinstance(node, float) and not math.isfinite(node):
        raise SceneError(f"{origin}: {_path(parts)} = {node!r}: must be a finite number")


class SceneLoader(yaml.SafeLoader):
    """YAML as people write scene files: ``1e-3`` and ``1.0e3`` are numbers, a key given twice is refused.

    PyYAML follows YAML 1.1, where a float needs a dot and a signed exponent
    (``1.0e+3``), so ``1e-3`` was read as a string; here a float is YAML 1.2's
    (and Python's) ``[-+]?(.d+ | d+(.d*)?)([eE][-+]?d+)?``.  A mapping that names
    a key twice (where PyYAML keeps the last silently) raises ``SceneError``
    naming the key and both lines.
    """


# a copy of the resolver table, so that yaml.safe_load elsewhere keeps YAML 1.1
SceneLoader.yaml_implicit_resolvers = {k: list(v) for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
SceneLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
                  |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def _float_1_2(loader, node):
    text = loader.construct_scalar(node)
    try:
        return float(text)
    except ValueError:      # YAML 1.1's forms (1_000.5, 1:30.0, .inf) the regex above also tags as float
        return yaml.SafeLoader.construct_yaml_float(loader, node)


def _mapping_without_duplicates(loader, node, deep=False):
    loader.flatten_mapping(node)
    seen = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            first = seen.setdefault(key, key_node)
        except TypeError:       # an unhashable key: PyYAML's own error says so
            break
        if first is not key_node:
            raise SceneError(f"key {key!r} appears twice in one mapping (lines {first.start_mark.line + 1} and "
                             f"{key_node.start_mark.line + 1}): keep one")
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


SceneLoader.add_constructor("tag:yaml.org,2002:float", _float_1_2)
SceneLoader.add_constructor("tag:yaml.org,2002:map", lambda loader, node: dict(
    _mapping_without_duplicates(loader, node)))


def read_yaml(text: str):
    """A scene's YAML (or a --set value) with SceneLoader; SceneError or yaml.YAMLError on a mistake."""
    return yaml.load(text, Loader=SceneLoader)


def parse_override(text: str) -> tuple[list[str], object]:
    """'key.path=value' -> (['key', 'path'], value parsed as YAML).

    nan, inf, .nan, .inf and 1e999 all become floats here, so that resolve()
    refuses them by name as non-finite numbers.
    """
    if "=" not in text:
        raise SceneError(f"--set {text!r}: expected key.path=value")
    key, value = text.split("=", 1)
    keys = key.strip().split(".")
    if any(not k.strip() or k != k.strip() for k in keys):
        raise SceneError(f"--set {text!r}: {key.strip()!r} is not a key path (names and indices joined by dots, "
                         f"e.g. time.end or fluid.0.lo)")
    try:
        parsed = read_yaml(value)
    except SceneError as e:
        raise SceneError(f"--set {text!r}: {e}") from None
    except yaml.YAMLError as e:
        raise SceneError(f"--set {text!r}: the value is not valid YAML: {str(e).splitlines()[0]}") from None
    if isinstance(parsed, str):  # '1e999' and other forms float() reads
        try:
            parsed = float(parsed)
        except ValueError:
            pass
    return keys, parsed


def _branches(schema: dict) -> list[dict]:
    """A schema and the alternatives it allows (oneOf, anyOf, allOf, if/then/else), flattened."""
    out, todo = [], [schema]
    while todo:
        node = todo.pop()
        if not isinstance(node, dict):
            continue
        out.append(node)
        for key in ("oneOf", "anyOf", "allOf"):
            todo += node.get(key, [])
        todo += [node[k] for k in ("then", "else") if k in node]
    return out


def _child_schemas(schema: dict, key) -> list[dict] | None:
    """The schemas of ``key`` (a name or an index) under ``schema``; None where the schema has no such key."""
    found, any_object = [], False
    for node in _branches(schema):
        if isinstance(key, int):
            prefix = node.get("prefixItems", [])
            if key < len(prefix):
                found.append(prefix[key])
            elif isinstance(node.get("items"), dict):
                found.append(node["items"])
            continue
        if key in node.get("properties", {}):
            found.append(node["properties"][key])
        elif isinstance(node.get("additionalProperties"), dict):
            found.append(node["additionalProperties"])
        elif node.get("type") == "object" and node.get("additionalProperties") is not False:
            any_object = True
    if not found and any_object:
        return [{}]
    return found or None


def _keys_of(schema: dict) -> list[str]:
    return sorted({k for node in _branches(schema) for k in node.get("properties", {})})


def apply_override(raw: dict, keys: list[str], value) -> None:
    """Set raw[keys] = value, with every key checked against SCHEMA first (the value's type is
    checked by ``resolve``): an unknown key, an index past a list's end or into a value raise
    ``SceneError`` naming the path and what is there."""
    node, schema = raw, SCHEMA
    where = "--set " + _path(keys)
    for depth, k in enumerate(keys):
        here = _path(keys[:depth])
        last = depth == len(keys) - 1
        if isinstance(node, list):
            if not re.fullmatch(r"[0-9]+", k):
                raise SceneError(f"{where}: {here} is a list; {k!r} is not an index (0..{len(node) - 1})")
            index = int(k)
            if index >= len(node):
                span = f"indices 0..{len(node) - 1}" if node else "no entries"
                raise SceneError(f"{where}: {here} has {len(node)} entr{'y' if len(node) == 1 else 'ies'} "
                                 f"({span}); a --set can change an entry, not add one")
            children = _child_schemas(schema, index) or [{}]
            if last:
                node[index] = value
            else:
                node, schema = node[index], {"anyOf": children}
            continue
        if not isinstance(node, dict):
            raise SceneError(f"{where}: {here} is a value ({node!r}), not a section with keys")
        children = _child_schemas(schema, k)
        if children is None:
            allowed = ", ".join(_keys_of(schema)) or "(none)"
            raise SceneError(f"{where}: unknown key {k!r} in {here}; allowed keys: {allowed}")
        if last:
            node[k] = value
            return
        if node.get(k) is None:     # absent, or null (physics.les: null): a section to fill
            node[k] = {}
        node, schema = node[k], {"anyOf": children}


def _read(path: Path) -> dict:
    """A scene file's raw mapping; every failure one line naming the file."""
    try:
        raw = read_yaml(path.read_text())
    except OSError as e:
        raise SceneError(f"scene file {str(path)!r} cannot be read: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise SceneError(f"scene file {str(path)!r} is not text (UTF-8): {e.reason} at byte {e.start}") from None
    except SceneError as e:
        raise SceneError(f"{path}: {e}") from None
    except yaml.YAMLError as e:
        raise SceneError(f"{path}: not valid YAML: {str(e).splitlines()[0]}") from None
    if not isinstance(raw, dict):
        raise SceneError(f"{path}: a scene is a mapping of keys, got {type(raw).__name__}")
    return raw


def _absolute_files(raw: dict, folder: Path) -> None:
    """Velocity files are named relative to their scene file's folder: make them absolute."""
    for key in ("fluid", "open_boundaries"):
        items = raw.get(key)
        for item in items if isinstance(items, list) else ():
            spec = item.get("velocity") if isinstance(item, dict) else None
            if isinstance(spec, dict) and isinstance(spec.get("file"), str) and not Path(spec["file"]).is_absolute():
                spec["file"] = str((folder / spec["file"]).resolve())


def _with_base(raw: dict, origin: str, chain=()) -> dict:
    """``raw`` over the built-in scene its ``base`` names (and that one's base, in turn)."""
    name = raw.get("base")
    if name is None:
        return raw
    if not isinstance(name, str) or name not in builtin_names():
        raise SceneError(f"{origin}: base: {name!r} is not a built-in scene; built-in scenes: "
                         f"{', '.join(builtin_names())}")
    if name in chain:
        raise SceneError(f"{origin}: base: {name!r} extends itself ({' -> '.join(chain + (name,))})")
    path = builtin_dir() / f"{name}.yaml"
    parent = _read(path)
    _absolute_files(parent, path.parent)
    parent = _with_base(parent, name, chain + (name,))
    for own in ("name", "description"):     # the variant's own: never the base's name or prose
        parent.pop(own, None)
    return _merge(parent, raw)


def load(scene: str | Path, overrides: list[str] | tuple = ()) -> dict:
    """Read, override, validate and resolve a scene (built-in name or YAML path); a scene with a
    ``base`` is read over that built-in scene first."""
    path = Path(scene)
    if not path.suffix:
        path = builtin_dir() / f"{scene}.yaml"
        if not path.exists():
            raise SceneError(f"scene {scene!r}: no such built-in scene; built-in scenes: {', '.join(builtin_names())}")
    if not path.exists():
        raise SceneError(f"scene file {str(path)!r} does not exist")
    if path.is_dir():
        raise SceneError(f"scene file {str(path)!r} is a folder, not a YAML file")
    raw = _with_base(_read(path), path.stem, (path.stem,) if path.parent == builtin_dir() else ())
    for text in overrides:
        apply_override(raw, *parse_override(text))
    _absolute_files(raw, path.parent)   # this file's and the overrides' (a base's are absolute already)
    return resolve(raw, origin=path.stem)


def resolve(raw: dict, origin: str = "scene") -> dict:
    """Validate a raw scene mapping and fill in the defaults."""
    # before the schema: NaN passes its range checks (nan > 0 is False, and so is nan <= 0)
    _check_finite(raw, [], origin)
    errors = sorted(Validator(SCHEMA).iter_errors(raw), key=lambda e: e.path)
    if errors:
        raise SceneError(f"{origin}: {_format(errors[0])}")
    s = _merge(DEFAULTS, raw)
    for name, ph in s["phases"].items():
        s["phases"][name] = {**PHASE_DEFAULTS, **ph}
    if s["physics"]["shifting"] is not None:
        s["physics"]["shifting"] = {**SHIFTING_DEFAULTS, **s["physics"]["shifting"]}
    _check_facts(s, origin)
    _check_openings(s, origin)
    _check_memory(s, origin)
    return s


def caveats(s: dict) -> list[str]:
    """What a resolved scene allows but does not compute as it reads: one line each, for a run to
    warn of (``simulation.run``), never a refusal.

    ``walls.wall_stress: row`` (17) gives every wall-layer particle (r_n < h_b = h) the whole wall
    stress u*^2/r0 per unit mass; on the lattice (rows at r0/2, 3 r0/2 ...) the layer holds one
    row while h <= 1.5 r0, two above, and the wall then drags with twice tau_w (the laminar channel
    at h = 2 r0: docs/findings/kernels.md)."""
    out = []
    w = s["walls"]
    layered = w["treatment"] == "wall_layer" or any(g.get("treatment") == "wall_layer" for g in w["geometry"])
    k = s["particles"]["h_over_spacing"]
    if layered and w["wall_stress"] == "row" and k > 1.5:
        out.append(f"walls.wall_stress=row with particles.h_over_spacing={k:g}: the wall layer (h_b = h) holds "
                   f"{math.ceil(k - 0.5)} lattice rows and (17) gives each the whole wall stress; "
                   "walls.wall_stress=layer spreads it over the layer")
    return out


def _check_openings(s: dict, origin: str) -> None:
    """Open boundaries: vectors of the scene's dimension, a phase that exists, buffers inside the domain.

    Fills in ``layers`` (ceil(2h/r0) + 1, see sph/open_boundaries.py), ``phase``
    (water) and ``depth`` (the width) where an inflow leaves them out.
    """
    d = s["dimension"]
    r0 = s["particles"]["spacing"]
    h = r0 * s["particles"]["h_over_spacing"]
    lo, hi = np.array(s["domain"]["lo"], float), np.array(s["domain"]["hi"], float)
    for k, op in enumerate(s.get("open_boundaries") or []):
        where = f"{origin}: open_boundaries.{k}"
        for key in ("point", "normal"):
            if len(op[key]) != d:
                raise SceneError(f"{where}.{key} = {op[key]!r}: needs {d} entries for dimension {d}")
        n = np.zeros(3)
        n[:d] = op["normal"]
        if d == 3 and n[2] != 0:
            raise SceneError(f"{where}.normal = {op['normal']!r}: must lie in the x-y plane (z entry 0)")
        if not np.hypot(n[0], n[1]) > 0:
            raise SceneError(f"{where}.normal = {op['normal']!r}: must not be zero")
        if d == 3 and "span" not in op:
            raise SceneError(f"{where}: a 3D opening needs span: [z_lo, z_hi]")
        op.setdefault("layers", int(math.ceil(2 * h / r0 * (1 - 1e-12))) + 1)
        if op["type"] == "inflow":
            op.setdefault("phase", "water")
            op.setdefault("depth", op["width"])
            op.setdefault("density", "hydrostatic")
        else:
            op.setdefault("density", "frozen")
        allowed = ("hydrostatic", "rest") if op["type"] == "inflow" else ("frozen", "zero_gradient")
        if op["density"] not in allowed:
            raise SceneError(f"{where}.density = {op['density']!r}: an {op['type']} takes "
                             f"{' or '.join(allowed)} (sph/open_boundaries.py)")
        if op["type"] == "inflow":
            if op["phase"] not in s["phases"]:
                raise SceneError(f"{where}.phase = {op['phase']!r}: not a phase of this scene; "
                                 f"phases: {', '.join(s['phases'])}")
            if op["depth"] > op["width"] * (1 + 1e-12):
                raise SceneError(f"{where}.depth = {op['depth']!r}: larger than the opening's width {op['width']!r}")
            try:
                initial_velocity.check(op["velocity"], 2)
            except ValueError as e:
                raise SceneError(f"{where}.{e}") from None
        if op["layers"] * r0 < 2 * h:
            raise SceneError(f"{where}.layers = {op['layers']}: the buffer ({op['layers']} x {r0:g} m) must be "
                             f"at least the kernel support 2h = {2 * h:g} m thick")
        # the buffer's corners must lie inside the domain
        nn = n / np.linalg.norm(n)
        t = np.array([-nn[1], nn[0], 0.0])
        p = np.zeros(3)
        p[:d] = op["point"]
        T = op["layers"] * r0 * (-1.0 if op["type"] == "inflow" else 1.0)
        corners = [p + a * T * nn + b * op["width"] * t for a in (0, 1) for b in (0, 1)]
        for c in corners:
            if np.any(c[:2] < lo[:2] - 1e-9 * r0) or np.any(c[:2] > hi[:2] + 1e-9 * r0):
                raise SceneError(f"{where}: the {op['type']} buffer ({op['layers']} layers of {r0:g} m, width "
                                 f"{op['width']:g} m) reaches ({c[0]:.4g}, {c[1]:.4g}), outside the domain "
                                 f"{s['domain']['lo']!r}..{s['domain']['hi']!r}")


def _check_facts(s: dict, origin: str) -> None:
    d = s["dimension"]

    def fail(msg):
        raise SceneError(f"{origin}: {msg}")

    dom = s["domain"]
    dom.setdefault("periodic", [False] * d)
    for key in ("lo", "hi", "periodic"):
        if len(dom[key]) != d:
            fail(f"domain.{key} = {dom[key]!r}: needs {d} entries for dimension {d}")
    lo, hi = np.array(dom["lo"], float), np.array(dom["hi"], float)
    if np.any(hi <= lo):
        fail(f"domain.hi = {dom['hi']!r}: every entry must exceed domain.lo = {dom['lo']!r}")
    r0 = s["particles"]["spacing"]
    h = r0 * s["particles"]["h_over_spacing"]
    for a in range(d):
        if dom["periodic"][a] and hi[a] - lo[a] < 2 * h:
            fail(f"domain: periodic axis {'xyz'[a]} is {hi[a] - lo[a]:g} m long, shorter than the "
                 f"kernel support 2h = {2 * h:g} m")
    t = s["time"]
    if t["end"] / t["output_interval"] > MAX_TIMES:
        fail(f"time.output_interval = {t['output_interval']!r}: {t['end'] / t['output_interval']:.3g} output "
             f"times up to time.end = {t['end']!r}; at most {MAX_TIMES:.0e}")
    st = s.get("statistics")
    if st and (t["end"] - st.get("start", 0.0)) / st["interval"] > MAX_TIMES:
        fail(f"statistics.interval = {st['interval']!r}: more than {MAX_TIMES:.0e} samples up to time.end")
    floor = s["physics"]["density_floor"]
    if isinstance(floor, list):
        for name in floor:
            if name not in s["phases"]:
                fail(f"physics.density_floor names phase {name!r}; the scene's phases: {', '.join(s['phases'])}")
    shift = s["physics"]["shifting"]
    if shift is not None:
        for name in shift["phases"] or ():
            if name not in s["phases"]:
                fail(f"physics.shifting.phases names phase {name!r}; the scene's phases: {', '.join(s['phases'])}")
        if shift["surface_threshold"] is not None and shift["surface_threshold"] >= d:
            fail(f"physics.shifting.surface_threshold = {shift['surface_threshold']!r}: div r is {d} inside "
                 f"the fluid in {d}D; the threshold must be below it (DualSPHysics: 1.5 in 2D, 2.75 in 3D)")
        if shift["region"] == "wall_layer" and s["walls"]["treatment"] not in ("wall_layer", "free_slip"):
            fail(f"physics.shifting.region = 'wall_layer' needs a wall layer: walls.treatment is "
                 f"{s['walls']['treatment']!r}, not 'wall_layer' or 'free_slip'")
    if "water" not in s["phases"] and len(s["phases"]) > 1:
        fail(f"phases = {sorted(s['phases'])}: with several phases one must be named 'water' "
             f"(phase index 0 in snapshots, the water fraction of the comparisons)")
    for k, block in enumerate(s["fluid"]):
        where = f"fluid.{k}"
        if block["phase"] not in s["phases"]:
            fail(f"{where}.phase = {block['phase']!r}: not a phase of this scene; phases: {', '.join(s['phases'])}")
        for key in ("lo", "hi"):
            if len(block[key]) != d:
                fail(f"{where}.{key} = {block[key]!r}: needs {d} entries for dimension {d}")
        blo, bhi = np.array(block["lo"], float), np.array(block["hi"], float)
        if np.any(bhi <= blo):
            fail(f"{where}.hi = {block['hi']!r}: every entry must exceed {where}.lo = {block['lo']!r}")
        if np.any(blo < lo - 1e-12) or np.any(bhi > hi + 1e-12):
            fail(f"{where}: particles outside the domain: block {block['lo']!r}..{block['hi']!r} is not "
                 f"inside domain {dom['lo']!r}..{dom['hi']!r}")
        if np.any(bhi - blo < r0):
            fail(f"{where}: block {block['lo']!r}..{block['hi']!r} is thinner than one particle spacing {r0:g} m")
        for j, cut in enumerate(block.get("clip", [])):
            for key in ("point", "normal"):
                if len(cut[key]) != d:
                    fail(f"{where}.clip.{j}.{key} = {cut[key]!r}: needs {d} entries for dimension {d}")
            if not np.linalg.norm(cut["normal"]) > 0:
                fail(f"{where}.clip.{j}.normal = {cut['normal']!r}: must not be zero")
        if "velocity" in block:
            try:
                initial_velocity.check(block["velocity"], d)
            except ValueError as e:
                fail(f"{where}.{e}")
    _check_overlaps(s, origin)
    if "body_force" in s and len(s["body_force"]) != d:
        fail(f"body_force = {s['body_force']!r}: needs {d} entries for dimension {d}")
    for k, w in enumerate(s["walls"]["geometry"]):
        for key in ("point", "normal", "lo", "hi"):
            if key in w and len(w[key]) != d:
                fail(f"walls.geometry.{k}.{key} = {w[key]!r}: needs {d} entries for dimension {d}")
        if w["type"] == "plane" and math.hypot(*w["normal"]) == 0:
            fail(f"walls.geometry.{k}.normal = {w['normal']!r}: must not be zero")
        if w["type"] == "segment" and w["start"] == w["end"]:
            fail(f"walls.geometry.{k}: start and end are the same point {w['start']!r}")


def _inside(points, block, depth) -> np.ndarray:
    """Which points lie inside a fluid block's region (its box and its clips) by more than depth."""
    lo, hi = np.array(block["lo"], float), np.array(block["hi"], float)
    inside = np.all((points > lo + depth) & (points < hi - depth), axis=1)
    for cut in block.get("clip", []):
        n = np.asarray(cut["normal"], float)
        inside &= (points - np.asarray(cut["point"], float)) @ (n / np.linalg.norm(n)) > depth
    return inside


def _check_overlaps(s: dict, origin: str) -> None:
    """Fluid blocks may touch, not overlap: an overlap would hold two lattices, each particle with its
    full mass (a mass too large, particles a fraction of r0 apart).  Refused, naming both blocks;
    merging them silently would hide which phase or velocity the overlap was meant to have.

    Blocks without clips overlap where their boxes do (by more than round-off); a clipped block is
    checked by its lattice points (``particles.lattice_block``, what the run places): one of them
    strictly inside the other block's region is an overlap.  So complementary clips of one box (the
    stepped spillway's water under a plane, air above it) pass, and so do blocks that share a face.
    A clipped pair whose lattice exceeds CLIP_COUNT_LIMIT points is checked by its boxes alone.
    """
    blocks = s["fluid"]
    r0 = s["particles"]["spacing"]
    tol = 1e-9 * r0
    points = {}

    def lattice(k):
        if k not in points:
            b = blocks[k]
            lo, hi = np.array(b["lo"], float), np.array(b["hi"], float)
            with np.errstate(over="ignore"):
                count = float(np.prod(np.maximum(1.0, np.round((hi - lo) / r0))))
            points[k] = lattice_block(lo, hi, r0, b.get("clip"))[0] if count <= CLIP_COUNT_LIMIT else None
        return points[k]

    for i in range(len(blocks)):
        for j in range(i + 1, len(blocks)):
            a, b = blocks[i], blocks[j]
            lo = np.maximum(np.array(a["lo"], float), np.array(b["lo"], float))
            hi = np.minimum(np.array(a["hi"], float), np.array(b["hi"], float))
            if np.any(hi - lo <= tol):
                continue                                  # boxes apart, or touching
            if a.get("clip") or b.get("clip"):
                pa, pb = lattice(i), lattice(j)
                if pa is not None and pb is not None:
                    shared = int(_inside(pb, a, tol).sum() + _inside(pa, b, tol).sum())
                    if shared == 0:
                        continue
                    what = f"{shared} of their particles lie inside the other block"
                else:
                    what = "their boxes overlap"
            else:
                what = f"their boxes share {lo.tolist()!r}..{hi.tolist()!r}"
            raise SceneError(f"{origin}: fluid.{i} ({a['phase']}, {a['lo']!r}..{a['hi']!r}) and fluid.{j} "
                             f"({b['phase']}, {b['lo']!r}..{b['hi']!r}) overlap: {what}, which would place "
                             f"two particles where one belongs; make the blocks touch, not overlap")


# Peak resident memory of simulation.run per particle: in one process, a warm-up
# run of the scene as built in, then the peak (VmHWM, reset through
# /proc/self/clear_refs) minus the resident size before a run of 6 steps and two
# snapshots of laminar_channel at spacing 6.32e-5 m (2D, 200,028 particles: 503
# bytes each) and laminar_channel_3d at 2.52e-4 m (3D, 200,976 particles: 1255
# bytes each; the neighbour ranges grow with the 27 neighbour cells of 3D), both
# with the wall layer and LES on (the most per-particle arrays); rounded up.
# FIXED_BYTES: Python, Numba and the kernels, 210 MiB with a warm kernel cache,
# 400 MiB peak while compiling.  A link cell costs two int64 (cell start, range start).
# Measured before the neighbour list; the list adds 4 bytes per listed candidate,
# its stride (``list_stride``) 1.3 x the ball of radius 2h in spacings + 8 for the
# gather, 0.8 x + 8 for the half passes, and an 8-byte count (``list_bytes``); the
# half passes add their per-thread scratch rows (``scratch_bytes``).  Measured:
# docs/findings/solver.md ("The neighbour list's memory", "Each pair once").
BYTES_PER_PARTICLE = {2: 550, 3: 1300}
FIXED_BYTES = 400 * 2**20
BYTES_PER_CELL = 16
# beyond this count the int64 pair counts and the float positions stop making sense
MAX_PARTICLES = 1e12
# a clipped fluid block's points are counted up to this many lattice points (else its box)
CLIP_COUNT_LIMIT = 2e7


def list_stride(ball: float, pairs: str) -> int:
    """Entries per particle of the neighbour list for ``ball`` candidates per particle (the
    volume of the list's reach in particle volumes): 1.3 times it for the gather, which lists
    every candidate; for ``pairs: half``, which lists the candidates later in the sorted order
    (half on average, more for a cell's first particles), 0.8 times it.  A particle with more
    scans its cells and the list widens for the next chunk (sph/simulation.py)."""
    return int((0.8 if pairs == "half" else 1.3) * ball) + 8


def list_bytes(scene: dict) -> float:
    """Bytes per particle of the neighbour list (0 when numerics.neighbour_list is off)."""
    num = scene.get("numerics", {})
    if not num.get("neighbour_list", True):
        return 0.0
    reach = 2.0 * float(scene["particles"].get("h_over_spacing", 1.3))
    ball = math.pi * reach**2 if scene["dimension"] == 2 else 4.0 / 3.0 * math.pi * reach**3
    return 4.0 * list_stride(ball, num.get("pairs", DEFAULTS["numerics"]["pairs"])) + 8.0


def estimated_particles(scene: dict) -> float:
    """Particles the fluid blocks place (sph.particles.lattice_block), before walls remove any.

    A float, so that an absurd spacing gives a huge count (or inf) instead of overflowing.
    """
    r0 = float(scene["particles"]["spacing"])
    total = 0.0
    with np.errstate(over="ignore"):
        for block in scene["fluid"]:
            lo, hi = np.array(block["lo"], float), np.array(block["hi"], float)
            count = float(np.prod(np.maximum(1.0, np.round((hi - lo) / r0))))
            if block.get("clip") and count <= CLIP_COUNT_LIMIT:   # a clipped block: count its points
                count = float(len(lattice_block(lo, hi, r0, block["clip"])[0]))
            total += count
    return total


def estimated_cells(scene: dict) -> float:
    """Link cells of the domain (sph.neighbours.CellGrid without the skin: an upper bound)."""
    h = float(scene["particles"]["spacing"]) * float(scene["particles"].get("h_over_spacing", 1.3))
    k = scene.get("numerics", {}).get("cell_divisions", DEFAULTS["numerics"]["cell_divisions"])
    lo, hi = np.array(scene["domain"]["lo"], float), np.array(scene["domain"]["hi"], float)
    with np.errstate(over="ignore"):
        return float(np.prod(np.maximum(1.0, np.floor((hi - lo) * k / (2.0 * h)))))


def scratch_bytes(scene: dict, threads: int) -> float:
    """Bytes per particle of the passes' per-thread scratch rows (``numerics.pairs: half``, the
    larger of the two passes', sph/half_pairs.py), 0 for the gather; from the terms the scene
    switches on (a walled scene counted with the wall layer's gradient and moment)."""
    num = scene.get("numerics", {})
    if num.get("pairs", DEFAULTS["numerics"]["pairs"]) != "half":
        return 0.0
    phys, wl = scene.get("physics", {}), scene.get("walls", {})
    walled = bool(wl.get("geometry")) and wl.get("treatment") in ("wall_layer", "free_slip")
    shift = phys.get("shifting")
    les = (phys.get("les") or {}).get("model") not in (None, "none")
    fields = half_pairs.scratch_fields(
        scene["dimension"], gradient=walled or les or phys.get("lattice_correction") == "local",
        moment=walled and bool(wl.get("gradient_correction", True)), layer=walled and wl.get("wall_stress") == "layer",
        concentration=shift is not None, mirror=shift is not None and shift.get("region") == "wall_layer",
        pressure_part=walled)
    return 8.0 * max(1, int(threads)) * max(fields)


def estimated_memory_bytes(scene: dict, threads: int | None = None) -> float:
    """Peak resident memory of running the scene on ``threads`` Numba threads (None: one per
    core, Numba's default), in bytes (see BYTES_PER_PARTICLE)."""
    threads = (os.cpu_count() or 1) if threads is None else threads
    per_particle = BYTES_PER_PARTICLE[scene["dimension"]] + list_bytes(scene) + scratch_bytes(scene, threads)
    return FIXED_BYTES + estimated_particles(scene) * per_particle + estimated_cells(scene) * BYTES_PER_CELL


def available_memory_bytes() -> int:
    """This machine's memory (MemTotal), or a container's lower limit (cgroup v2 or v1)."""
    total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    for limit_file in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            limit = Path(limit_file).read_text().strip()
        except OSError:
            continue
        if limit.isdigit():   # "max": no limit
            total = min(total, int(limit))
    return total


def _check_memory(s: dict, origin: str) -> None:
    n, need, have = estimated_particles(s), estimated_memory_bytes(s), available_memory_bytes()
    if n > MAX_PARTICLES or need > have:
        gib = 2.0**30
        raise SceneError(f"{origin}: particles.spacing = {s['particles']['spacing']!r}: {n:.3g} particles "
                         f"need about {need / gib:.3g} GiB of memory, this machine has {have / gib:.3g} GiB")
