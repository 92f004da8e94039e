"""A fuzz test of our own (issue 25): random --set strings and random scene fields give nothing
but a clean one-line error (exit 2) or a scene that builds and runs, never a traceback.

Property-based (Hypothesis), bounded by max_examples.  The many examples go through the CLI's
parser, ``scene.load`` and the particle set-up with ``simulation.run`` replaced by the set-up
alone (no step); a handful run the solver for real, with options that keep Numba's compiled
specialisation (so one compilation serves them all).
"""
import contextlib
import io
import json
import math

import pytest
import yaml

from sph import cli, scene, simulation

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

pytestmark = pytest.mark.full

BASE_SCENE = "laminar_channel"
FUZZ = settings(max_examples=400, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)


def schema_paths(schema=scene.SCHEMA, prefix=(), depth=0) -> set[str]:
    """Dotted paths the schema knows (list index 0, a phase named water), sections and leaves."""
    out = set()
    if depth > 5 or not isinstance(schema, dict):
        return out
    for node in scene._branches(schema):
        for key, sub in node.get("properties", {}).items():
            path = prefix + (key,)
            out.add(".".join(path))
            out |= schema_paths(sub, path, depth + 1)
        if isinstance(node.get("additionalProperties"), dict):
            path = prefix + ("water",)
            out.add(".".join(path))
            out |= schema_paths(node["additionalProperties"], path, depth + 1)
        for key in ("items",):
            if isinstance(node.get(key), dict):
                path = prefix + ("0",)
                out.add(".".join(path))
                out |= schema_paths(node[key], path, depth + 1)
        for k, sub in enumerate(node.get("prefixItems", [])):
            out.add(".".join(prefix + (str(k),)))
    return out


PATHS = sorted(schema_paths())
WORDS = ["water", "air", "euler", "symplectic", "wall_layer", "free_slip", "smagorinsky", "plane", "box",
         "uniform", "parabola", "log_law", "inflow", "outflow", "0", "1", "5", "-1", "x", "", " ", "lo", "hi"]

numbers = st.one_of(
    st.integers(-10, 10), st.integers(-10**20, 10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(1e-6, 10.0), st.sampled_from([0, 1, 2, 3, 0.5, 1e-3, 2.0, 1e300, -0.0, 5e-324]))
scalars = st.one_of(numbers, st.booleans(), st.none(), st.sampled_from(WORDS), st.text(max_size=8))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                      st.dictionaries(st.sampled_from(WORDS + PATHS[:40]), inner,
                                                                      max_size=3)),
                      max_leaves=8)


def as_text(value) -> str:
    """A value as one would type it after --set KEY= (flow-style YAML)."""
    if isinstance(value, float) and math.isfinite(value):
        return repr(value)
    return yaml.safe_dump(value, default_flow_style=True, width=10**6).strip().removesuffix("...").strip()


keys = st.one_of(st.sampled_from(PATHS),
                 st.lists(st.sampled_from(WORDS + [p.split(".")[-1] for p in PATHS]), min_size=1, max_size=4)
                 .map(".".join),
                 st.text(max_size=12))
raw_values = st.one_of(values.map(as_text), st.text(max_size=16),
                       st.floats(allow_nan=False, allow_infinity=False).map(lambda v: f"{v:e}"),
                       st.sampled_from(["[0", "{a: 1, a: 2}", "1e-3", "1.0e3", "nan", ".inf", "[0, 0, 0]",
                                        "{", "]", "!!python/object:os.system", "*x", "&a 1", "'", "\"", ": :"]))

def numeric_leaves(node, prefix=()):
    """(dotted path, value) of every number and list of numbers in a resolved scene."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from numeric_leaves(v, prefix + (str(k),))
    elif isinstance(node, list) and node and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                 for v in node):
        yield ".".join(prefix), node
    elif isinstance(node, list):
        for k, v in enumerate(node):
            yield from numeric_leaves(v, prefix + (str(k),))
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield ".".join(prefix), node


LEAVES = sorted(numeric_leaves(scene.load("laminar_channel")), key=lambda kv: kv[0])
FACTORS = [0, -1, 0.5, 0.999, 1.001, 2, 10, 1e-3, 1e3, 1e-12]


def near(leaf, factor, drop):
    """A leaf of the built-in scene scaled (a list: one entry scaled, or one entry dropped)."""
    path, value = leaf
    if isinstance(value, list):
        new = list(value)
        k = drop % len(new)
        if factor == 1e-12:
            del new[k]
        else:
            new[k] = new[k] * factor
        return f"{path}={new!r}"
    scaled = value * factor
    return f"{path}={int(scaled) if isinstance(value, int) else scaled!r}"


near_valid = st.builds(near, st.sampled_from(LEAVES), st.sampled_from(FACTORS), st.integers(0, 5))
overrides = st.lists(st.one_of(near_valid, near_valid,
                               st.tuples(keys, raw_values).map(lambda kv: f"{kv[0]}={kv[1]}"),
                               st.text(max_size=12)), min_size=1, max_size=3)


def set_up_only(s, out, **kwargs):
    """simulation.run without the steps: the particles placed, as a run would place them first."""
    if scene.estimated_particles(s) > 20_000:       # a valid scene too large to set up in a fuzz loop
        return {"status": "finished", "particles": 0, "steps": 0, "time": 0.0, "wall_time_s": 0.0,
                "pair_interactions_per_second": 0.0}
    sim = simulation.Simulation(s)
    return {"status": "finished", "particles": sim.n, "steps": 0, "time": 0.0, "wall_time_s": 0.0,
            "pair_interactions_per_second": 0.0}


def clean(argv) -> tuple[int, str]:
    """Run the CLI; any exception but SystemExit(2) is a failure of the property."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = cli.main(argv)
        except SystemExit as e:
            code = e.code
    text = err.getvalue().strip()
    if code != 0:
        assert code == 2, (argv, code, text)
        assert len(text.splitlines()) == 1 and text.startswith("sph: error: "), (argv, text)
        assert "Traceback" not in text
    return code, text


@pytest.fixture
def no_steps(monkeypatch):
    monkeypatch.setattr(simulation, "run", set_up_only)


@FUZZ
@given(sets=overrides)
def test_random_set_strings_give_one_line_or_a_scene(no_steps, tmp_path_factory, sets):
    out = tmp_path_factory.mktemp("fuzz") / "run"
    argv = ["run", BASE_SCENE, "--out", str(out), "--quiet"]
    for text in sets:
        argv += ["--set", text]
    clean(argv)


def leaf_paths(node, prefix=()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield prefix + (k,)
            yield from leaf_paths(v, prefix + (k,))
    elif isinstance(node, list):
        for k, v in enumerate(node):
            yield prefix + (k,)
            yield from leaf_paths(v, prefix + (k,))


RAW = yaml.safe_load((scene.builtin_dir() / f"{BASE_SCENE}.yaml").read_text())
RAW_PATHS = sorted(leaf_paths(RAW), key=str)
mutations = st.lists(st.tuples(st.sampled_from(RAW_PATHS), st.sampled_from(["set", "delete", "add"]), values,
                               st.sampled_from(WORDS)), min_size=1, max_size=3)


def mutate(raw, mutation):
    path, action, value, word = mutation
    node = raw
    for k in path[:-1]:
        try:
            node = node[k]
        except (KeyError, IndexError, TypeError):
            return
    last = path[-1]
    if isinstance(node, dict):
        if action == "delete":
            node.pop(last, None)
        elif action == "add":
            node[word or "extra"] = value
        else:
            node[last] = value
    elif isinstance(node, list) and isinstance(last, int) and last < len(node):
        if action == "delete":
            del node[last]
        elif action == "add":
            node.append(value)
        else:
            node[last] = value


@FUZZ
@given(changes=mutations, line_edit=st.one_of(st.none(), st.tuples(st.integers(0, 200),
                                                                   st.sampled_from(["dup", "drop", "junk"]),
                                                                   st.text(max_size=6))))
def test_random_scene_fields_give_one_line_or_a_scene(no_steps, tmp_path_factory, changes, line_edit):
    raw = json.loads(json.dumps(RAW))
    for change in changes:
        mutate(raw, change)
    text = yaml.safe_dump(raw, sort_keys=False)
    if line_edit is not None:                       # the text itself: a line twice, one gone, junk
        k, what, junk = line_edit
        lines = text.splitlines()
        k %= max(len(lines), 1)
        if what == "dup":
            lines.insert(k, lines[k] if lines else "")
        elif what == "drop" and lines:
            del lines[k]
        else:
            lines.insert(k, junk)
        text = "\n".join(lines) + "\n"
    folder = tmp_path_factory.mktemp("fuzz")
    path = folder / "scene.yaml"
    path.write_text(text)
    clean(["run", str(path), "--out", str(folder / "run"), "--quiet"])


# options that leave the compiled specialisation as it is: numbers, not switches
RUNNABLE = st.lists(st.sampled_from(["numerics.dt_factor=0.5", "numerics.dt_factor=1.5", "phases.water.c0=1.2e1",
                                     "phases.water.mu=2e-3", "particles.spacing=5e-3", "time.output_interval=2e-4",
                                     "gravity.slope_deg=10", "particles.h_over_spacing=1.5"]),
                    min_size=0, max_size=3, unique=True)


@settings(max_examples=4, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
@given(sets=RUNNABLE)
def test_a_handful_of_valid_overrides_run_for_real(tmp_path_factory, sets):
    out = tmp_path_factory.mktemp("run") / "run"
    argv = ["run", BASE_SCENE, "--out", str(out), "--quiet", "--set", "particles.spacing=0.004",
            "--set", "time.end=0.0006", "--set", "time.output_interval=0.0003"]
    for text in sets:
        argv += ["--set", text]
    code, err = clean(argv)
    assert code == 0, err
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "finished" and record["time"] == 0.0006
