"""Scenes: YAML files that declare geometry, phases, physics, numerics and output.

A scene is checked on load against ``SCHEMA`` (JSON Schema, via the
``jsonschema`` library) and then against the facts a schema cannot express
(vector lengths, phases that exist, particles inside the domain and outside
the walls).  Every mistake raises ``SceneError`` with one line naming the key
path, the bad value and what is allowed; the CLI prints it and exits 2.

Built-in scenes live in ``sph/scenes/`` and load by name.
"""
from __future__ import annotations

import copy
import math
import os
from importlib import resources
from pathlib import Path

import jsonschema
import numpy as np
import yaml

from . import boundaries, initial_velocity, integrators, shifting, walls

NUMBER = {"type": "number"}
POSITIVE = {"type": "number", "exclusiveMinimum": 0}
VECTOR = {"type": "array", "items": NUMBER, "minItems": 2, "maxItems": 3}
POINT2 = {"type": "array", "items": NUMBER, "minItems": 2, "maxItems": 2}


def _object(properties: dict, required=(), **extra) -> dict:
    return {"type": "object", "properties": properties, "required": list(required),
            "additionalProperties": False, **extra}


# A box that moves (a gate lifted, a sluice): velocity reached after a
# constant-acceleration ramp from `start`, held until `stop` (sph/walls.py).
MOTION = _object({"velocity": VECTOR, "start": {"type": "number", "minimum": 0},
                  "ramp": {"type": "number", "minimum": 0}, "stop": POSITIVE}, ["velocity"])

WALL = {
    "oneOf": [
        _object({"type": {"const": "segment"}, "start": POINT2, "end": POINT2}, ["type", "start", "end"]),
        _object({"type": {"const": "polyline"}, "points": {"type": "array", "items": POINT2, "minItems": 2}},
                ["type", "points"]),
        # a plane may be free-slip under the scene's wall_layer (a lid: sph/boundaries.py)
        _object({"type": {"const": "plane"}, "point": VECTOR, "normal": VECTOR,
                 "treatment": {"enum": ["wall_layer", "free_slip"]}}, ["type", "point", "normal"]),
        _object({"type": {"const": "box"}, "lo": VECTOR, "hi": VECTOR, "motion": MOTION}, ["type", "lo", "hi"]),
    ]
}

# A fluid block's initial velocity (sph/initial_velocity.py), one form per
# `profile` or a `file`.  The branch is picked by if/then on `profile`, not by
# oneOf: a oneOf error reports the branch that got furthest, which for a typo
# in a parabola is the uniform branch's "'uniform' was expected".
PERTURBATION = _object({"amplitude": POSITIVE, "seed": {"type": "integer", "minimum": 0},
                        "modes": {"type": "integer", "minimum": 1, "maximum": 256},
                        "wavelength": POSITIVE, "bed": NUMBER}, ["amplitude", "seed"])
_BED_PROFILE = {"depth": POSITIVE, "bed": NUMBER, "direction": VECTOR, "perturbation": PERTURBATION}
VELOCITY_FORMS = {
    "uniform": _object({"profile": {"const": "uniform"}, "value": VECTOR, "perturbation": PERTURBATION},
                       ["profile", "value"]),
    "parabola": _object({"profile": {"const": "parabola"}, "u_max": POSITIVE, **_BED_PROFILE},
                        ["profile", "depth", "bed"]),
    "log_law": _object({"profile": {"const": "log_law"}, "u_star": POSITIVE,
                        "roughness": {"type": "number", "minimum": 0}, "kappa": POSITIVE, "B": NUMBER,
                        **_BED_PROFILE}, ["profile", "depth", "bed"]),
}
VELOCITY = {
    "type": "object",
    "properties": {"profile": {"enum": list(VELOCITY_FORMS)}},
    "allOf": [{"if": {"required": ["file"]},
               "then": _object({"file": {"type": "string", "minLength": 1}, "perturbation": PERTURBATION},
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
    {"type": {"enum": ["inflow", "outflow"]}, "point": VECTOR, "normal": VECTOR, "width": POSITIVE,
     "span": POINT2, "phase": {"type": "string"}, "depth": POSITIVE, "velocity": VELOCITY,
     "density": {"enum": ["hydrostatic", "rest", "frozen", "zero_gradient"]}, "layers": {"type": "integer", "minimum": 1, "maximum": 20}},
    ["type", "point", "normal", "width"],
    allOf=[{"if": {"properties": {"type": {"const": "inflow"}}}, "then": {"required": ["velocity"]}}],
)

SCHEMA = _object(
    {
        "name": {"type": "string"},
        "description": {"type": "string"},
        "dimension": {"enum": [2, 3]},
        "domain": _object(
            {"lo": VECTOR, "hi": VECTOR, "periodic": {"type": "array", "items": {"type": "boolean"}}},
            ["lo", "hi"],
        ),
        "particles": _object(
            {"spacing": POSITIVE, "h_over_spacing": {"type": "number", "exclusiveMinimum": 1, "maximum": 3}},
            ["spacing"],
        ),
        "phases": {
            "type": "object",
            "minProperties": 1,
            "additionalProperties": _object(
                {"rho0": POSITIVE, "mu": {"type": "number", "minimum": 0}, "c0": POSITIVE,
                 "gamma": {"type": "number", "minimum": 1}},
                ["rho0", "mu", "c0"],
            ),
        },
        "fluid": {
            "type": "array",
            "minItems": 1,
            "items": _object(
                {"phase": {"type": "string"}, "lo": VECTOR, "hi": VECTOR,
                 "hydrostatic_surface": NUMBER,
                 "velocity": VELOCITY,
                 # half-planes that cut the box: points with (x - point).normal >= 0 are kept
                 # (normal into the fluid, as a plane wall's), e.g. water under a sloping surface
                 "clip": {"type": "array", "items": _object({"point": VECTOR, "normal": VECTOR},
                                                            ["point", "normal"])}},
                ["phase", "lo", "hi"],
            ),
        },
        # inflow and outflow buffers (sph/open_boundaries.py)
        "open_boundaries": {"type": "array", "items": OPENING},
        "gravity": _object({"magnitude": {"type": "number", "minimum": 0},
                            "slope_deg": {"type": "number", "minimum": -90, "maximum": 90}}),
        # m/s^2 added to gravity (sph/simulation.gravity_vector): drives a closed channel
        "body_force": VECTOR,
        "walls": _object(
            {"treatment": {"enum": list(boundaries.TREATMENTS)},
             "geometry": {"type": "array", "items": WALL},
             "repulsive_strength": POSITIVE,
             # the support and wall layer at corners (sph/walls.py)
             "corners": {"enum": list(walls.CORNERS)},
             # wall-layer options (sph/boundaries.py, issue 12), off by default
             "wall_stress": {"enum": list(boundaries.WALL_STRESS)},
             "friction": {"enum": list(boundaries.FRICTION)},
             "gradient_correction": {"type": "boolean"},
             # false: the tangential divergence from the printed sum (16) (sph/forces.py, raw_div_t)
             "divergence_correction": {"type": "boolean"},
             # the tangential part of the pressure gradient's wall correction (sph/boundaries.py)
             "tangential_pressure_correction": {"type": "boolean"},
             # where the wall law is solved: each particle's r_n, or max(r_n, r0/2) (sph/boundaries.py)
             "wall_law_height": {"enum": list(boundaries.WALL_LAW_HEIGHT)}},
        ),
        "physics": _object(
            {"les": {"oneOf": [{"type": "null"},
                               _object({"model": {"const": "smagorinsky"},
                                        "C_S": {"type": "number", "exclusiveMinimum": 0, "maximum": 1}},
                                       ["model"])]},
             "artificial_viscosity": {"oneOf": [{"type": "null"},
                                                _object({"alpha": {"type": "number", "exclusiveMinimum": 0,
                                                                   "maximum": 10}}, ["alpha"])]},
             "lattice_correction": {"enum": ["lattice", "sheared", "none", "local"]},
             # stability options, see sph/density_diffusion.py
             "density_diffusion": {"oneOf": [{"type": "null"},
                                             _object({"delta": {"type": "number", "exclusiveMinimum": 0,
                                                                "maximum": 1},
                                                      "hydrostatic": {"type": "boolean"}}, ["delta"])]},
             # true/false, or the phases it acts on (sph/density_diffusion.py)
             "density_floor": {"oneOf": [{"type": "boolean"},
                                         {"type": "array", "items": {"type": "string"}, "minItems": 1}]},
             # Pa added to every phase's pressure (sph/eos.py): closed scenes with air only
             "background_pressure": {"type": "number", "minimum": 0},
             "continuity": {"enum": [None, "mass", "volume"]},
             # the pressure term of (8); "interface": Colagrossi & Landrini (2003), see sph/forces.py
             "pressure_gradient": {"enum": ["symmetric", "interface", "difference"]},
             # particle shifting (sph/shifting.py); null: off
             "shifting": {"oneOf": [{"type": "null"}, _object(
                 {"coefficient": {"type": "number", "exclusiveMinimum": 0, "maximum": 10},
                  "surface_threshold": {"oneOf": [{"type": "null"},
                                                  {"type": "number", "exclusiveMinimum": 0, "maximum": 3}]},
                  # null (the resolved default): every phase
                  "phases": {"oneOf": [{"type": "null"},
                                       {"type": "array", "items": {"type": "string"}, "minItems": 1}]},
                  # all: every particle; wall_layer: the wall layer's particles only, against their mirror images
                  "region": {"enum": list(shifting.REGIONS)}})]}},
        ),
        "numerics": _object(
            {"integrator": {"enum": list(integrators.INTEGRATORS)},
             "dt_factor": {"type": "number", "exclusiveMinimum": 0, "maximum": 4},
             "density_band": {"type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1},
             "cell_divisions": {"type": "integer", "minimum": 1, "maximum": 4},
             # the momentum pass reuses the continuity pass's pairs (sph/forces.py)
             "neighbour_list": {"type": "boolean"}},
        ),
        "time": _object({"end": POSITIVE, "output_interval": POSITIVE}, ["end", "output_interval"]),
        "statistics": {"oneOf": [{"type": "null"}, _object(
            {"grid": _object({a: {"type": "array", "prefixItems": [NUMBER, NUMBER, {"type": "integer", "minimum": 1}],
                                  "minItems": 3, "maxItems": 3} for a in "xyz"}, ["x", "y"]),
             "start": {"type": "number", "minimum": 0},
             "interval": POSITIVE,
             "normalisation": {"enum": ["none", "shepard", "linear"]}},
            ["grid", "interval"])]},
    },
    ["name", "dimension", "domain", "particles", "phases", "fluid", "time"],
)

DEFAULTS = {
    "description": "",
    "particles": {"h_over_spacing": 1.3},          # the paper's h = 1.3 r0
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
                 "neighbour_list": True},
}
PHASE_DEFAULTS = {"gamma": 7.0}
# physics.shifting when given (sph/shifting.py); phases None: every phase
SHIFTING_DEFAULTS = {"coefficient": shifting.COEFFICIENT, "surface_threshold": None, "phases": None,
                     "region": "all"}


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


def _path(parts) -> str:
    return ".".join(str(p) for p in parts) or "(top level)"


def _format(err: jsonschema.ValidationError) -> str:
    """One line for the most specific schema error."""
    while err.context:  # oneOf: report the branch that got furthest
        err = max(err.context, key=lambda e: len(e.absolute_path))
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


def parse_override(text: str) -> tuple[list[str], object]:
    """'key.path=value' -> (['key', 'path'], value parsed as YAML).

    nan, inf, .nan, .inf and 1e999 all become floats here, so that resolve()
    refuses them by name as non-finite numbers.
    """
    if "=" not in text:
        raise SceneError(f"--set {text!r}: expected key.path=value")
    key, value = text.split("=", 1)
    parsed = yaml.safe_load(value)
    if isinstance(parsed, str):  # YAML 1.1 reads '1e-9' as a string
        try:
            parsed = float(parsed)
        except ValueError:
            pass
    return key.strip().split("."), parsed


def apply_override(raw: dict, keys: list[str], value) -> None:
    node = raw
    for k in keys[:-1]:
        if isinstance(node, list):
            node = node[int(k)]
            continue
        node = node.setdefault(k, {})
        if not isinstance(node, (dict, list)):
            raise SceneError(f"--set {'.'.join(keys)}: {k} is not a section")
    last = keys[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


def load(scene: str | Path, overrides: list[str] | tuple = ()) -> dict:
    """Read, override, validate and resolve a scene (built-in name or YAML path)."""
    path = Path(scene)
    if not path.suffix:
        path = builtin_dir() / f"{scene}.yaml"
        if not path.exists():
            raise SceneError(f"scene {scene!r}: no such built-in scene; built-in scenes: {', '.join(builtin_names())}")
    if not path.exists():
        raise SceneError(f"scene file {str(path)!r} does not exist")
    try:
        raw = yaml.safe_load(path.read_text())
    except yaml.YAMLError as e:
        raise SceneError(f"{path}: not valid YAML: {str(e).splitlines()[0]}") from None
    if not isinstance(raw, dict):
        raise SceneError(f"{path}: a scene is a mapping of keys, got {type(raw).__name__}")
    for text in overrides:
        apply_override(raw, *parse_override(text))
    s = resolve(raw, origin=path.stem)
    # velocity files are named relative to the scene file's folder: make them absolute
    for item in list(s["fluid"]) + list(s.get("open_boundaries") or []):
        spec = item.get("velocity")
        if spec and "file" in spec and not Path(spec["file"]).is_absolute():
            spec["file"] = str((path.parent / spec["file"]).resolve())
    return s


def resolve(raw: dict, origin: str = "scene") -> dict:
    """Validate a raw scene mapping and fill in the defaults."""
    # before the schema: NaN passes its range checks (nan > 0 is False, and so is nan <= 0)
    _check_finite(raw, [], origin)
    errors = sorted(jsonschema.Draft202012Validator(SCHEMA).iter_errors(raw), key=lambda e: e.path)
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
# its stride 1.3 x the ball of radius 2h in spacings + 8 (sph/simulation.py),
# and an 8-byte count: 35 x 4 + 8 = 148 bytes in 2D, 103 x 4 + 8 = 420 in 3D at
# h = 1.3 r0 (list_bytes below; measured in 3D at 200,976 particles: 475).
BYTES_PER_PARTICLE = {2: 550, 3: 1300}
FIXED_BYTES = 400 * 2**20
BYTES_PER_CELL = 16
# beyond this count the int64 pair counts and the float positions stop making sense
MAX_PARTICLES = 1e12
# a clipped fluid block's points are counted up to this many lattice points (else its box)
CLIP_COUNT_LIMIT = 2e7


def list_bytes(scene: dict) -> float:
    """Bytes per particle of the neighbour list (0 when numerics.neighbour_list is off)."""
    if not scene.get("numerics", {}).get("neighbour_list", True):
        return 0.0
    reach = 2.0 * float(scene["particles"].get("h_over_spacing", 1.3))
    ball = math.pi * reach**2 if scene["dimension"] == 2 else 4.0 / 3.0 * math.pi * reach**3
    return 4.0 * (1.3 * ball + 8) + 8.0


def estimated_particles(scene: dict) -> float:
    """Particles the fluid blocks place (sph.simulation.lattice_block), before walls remove any.

    A float, so that an absurd spacing gives a huge count (or inf) instead of overflowing.
    """
    r0 = float(scene["particles"]["spacing"])
    total = 0.0
    with np.errstate(over="ignore"):
        for block in scene["fluid"]:
            lo, hi = np.array(block["lo"], float), np.array(block["hi"], float)
            count = float(np.prod(np.maximum(1.0, np.round((hi - lo) / r0))))
            if block.get("clip") and count <= CLIP_COUNT_LIMIT:   # a clipped block: count its points
                from .simulation import lattice_block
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


def estimated_memory_bytes(scene: dict) -> float:
    """Peak resident memory of running the scene, in bytes (see BYTES_PER_PARTICLE)."""
    return (FIXED_BYTES + estimated_particles(scene) * (BYTES_PER_PARTICLE[scene["dimension"]] + list_bytes(scene))
            + estimated_cells(scene) * BYTES_PER_CELL)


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
