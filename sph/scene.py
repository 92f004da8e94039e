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
from importlib import resources
from pathlib import Path

import jsonschema
import numpy as np
import yaml

from . import boundaries, integrators

NUMBER = {"type": "number"}
POSITIVE = {"type": "number", "exclusiveMinimum": 0}
VECTOR = {"type": "array", "items": NUMBER, "minItems": 2, "maxItems": 3}
POINT2 = {"type": "array", "items": NUMBER, "minItems": 2, "maxItems": 2}


def _object(properties: dict, required=(), **extra) -> dict:
    return {"type": "object", "properties": properties, "required": list(required),
            "additionalProperties": False, **extra}


WALL = {
    "oneOf": [
        _object({"type": {"const": "segment"}, "start": POINT2, "end": POINT2}, ["type", "start", "end"]),
        _object({"type": {"const": "polyline"}, "points": {"type": "array", "items": POINT2, "minItems": 2}},
                ["type", "points"]),
        _object({"type": {"const": "plane"}, "point": VECTOR, "normal": VECTOR}, ["type", "point", "normal"]),
        _object({"type": {"const": "box"}, "lo": VECTOR, "hi": VECTOR}, ["type", "lo", "hi"]),
    ]
}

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
                 "hydrostatic_surface": NUMBER},
                ["phase", "lo", "hi"],
            ),
        },
        "gravity": _object({"magnitude": {"type": "number", "minimum": 0},
                            "slope_deg": {"type": "number", "minimum": -90, "maximum": 90}}),
        "walls": _object(
            {"treatment": {"enum": list(boundaries.TREATMENTS)},
             "geometry": {"type": "array", "items": WALL},
             "repulsive_strength": POSITIVE},
        ),
        "physics": _object(
            {"les": {"oneOf": [{"type": "null"},
                               _object({"model": {"const": "smagorinsky"},
                                        "C_S": {"type": "number", "exclusiveMinimum": 0, "maximum": 1}},
                                       ["model"])]},
             "artificial_viscosity": {"oneOf": [{"type": "null"},
                                                _object({"alpha": {"type": "number", "exclusiveMinimum": 0,
                                                                   "maximum": 10}}, ["alpha"])]},
             "lattice_correction": {"enum": ["lattice", "sheared", "none"]},
             # stability options, see sph/density_diffusion.py
             "density_diffusion": {"oneOf": [{"type": "null"},
                                             _object({"delta": {"type": "number", "exclusiveMinimum": 0,
                                                                "maximum": 1},
                                                      "hydrostatic": {"type": "boolean"}}, ["delta"])]},
             "density_floor": {"type": "boolean"},
             "continuity": {"enum": [None, "mass", "volume"]},
             # the pressure term of (8); "interface": Colagrossi & Landrini (2003), see sph/forces.py
             "pressure_gradient": {"enum": ["symmetric", "interface"]}},
        ),
        "numerics": _object(
            {"integrator": {"enum": list(integrators.INTEGRATORS)},
             "dt_factor": {"type": "number", "exclusiveMinimum": 0, "maximum": 4},
             "density_band": {"type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1},
             "cell_divisions": {"type": "integer", "minimum": 1, "maximum": 4}},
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
    "walls": {"treatment": "wall_layer", "geometry": []},
    "physics": {"les": None, "artificial_viscosity": None, "lattice_correction": "lattice",
                # None: the paper's mass form (9) for one phase, the volume form for two
                "continuity": None,
                # the paper's p_a/rho_a^2 + p_b/rho_b^2; "interface" for density ratios (sph/forces.py)
                "pressure_gradient": "symmetric",
                # stability options (sph/density_diffusion.py), off as in the paper
                "density_diffusion": None, "density_floor": False},
    "statistics": None,   # in-run grid statistics (sph/run_statistics.py), off by default
    "numerics": {"integrator": "euler", "dt_factor": 1.0, "density_band": 0.3, "cell_divisions": 2},
}
PHASE_DEFAULTS = {"gamma": 7.0}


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


def parse_override(text: str) -> tuple[list[str], object]:
    """'key.path=value' -> (['key', 'path'], value parsed as YAML)."""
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
    return resolve(raw, origin=path.stem)


def resolve(raw: dict, origin: str = "scene") -> dict:
    """Validate a raw scene mapping and fill in the defaults."""
    errors = sorted(jsonschema.Draft202012Validator(SCHEMA).iter_errors(raw), key=lambda e: e.path)
    if errors:
        raise SceneError(f"{origin}: {_format(errors[0])}")
    s = _merge(DEFAULTS, raw)
    for name, ph in s["phases"].items():
        s["phases"][name] = {**PHASE_DEFAULTS, **ph}
    _check_facts(s, origin)
    return s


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
    for k, w in enumerate(s["walls"]["geometry"]):
        for key in ("point", "normal", "lo", "hi"):
            if key in w and len(w[key]) != d:
                fail(f"walls.geometry.{k}.{key} = {w[key]!r}: needs {d} entries for dimension {d}")
        if w["type"] == "plane" and math.hypot(*w["normal"]) == 0:
            fail(f"walls.geometry.{k}.normal = {w['normal']!r}: must not be zero")
        if w["type"] == "segment" and w["start"] == w["end"]:
            fail(f"walls.geometry.{k}: start and end are the same point {w['start']!r}")
