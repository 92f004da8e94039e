"""Scenes: every kind of mistake gives one clear line and exit status 2."""
import subprocess
import sys

import numpy as np
import pytest
import yaml

from sph import cli, particles, scene


def good():
    return yaml.safe_load((scene.builtin_dir() / "laminar_channel.yaml").read_text())


def write(tmp_path, raw):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(raw))
    return str(path)


def mutate(path_keys, value):
    raw = good()
    node = raw
    for k in path_keys[:-1]:
        node = node[k]
    if value is KeyError:
        del node[path_keys[-1]]
    else:
        node[path_keys[-1]] = value
    return raw


CASES = [
    # (mutation, words the message must contain)
    ((["numerics"], {"integrater": "euler"}), ["numerics", "unknown key 'integrater'", "integrator"]),
    ((["time", "end"], "soon"), ["time.end", "'soon'", "not of type 'number'"]),
    ((["numerics"], {"dt_factor": 9.0}), ["numerics.dt_factor", "9.0", "maximum of 4"]),
    ((["numerics"], {"integrator": "rk4"}), ["numerics.integrator", "'rk4'", "'euler'", "'symplectic'"]),
    ((["particles", "h_over_spacing"], 1.0), ["particles.h_over_spacing", "1.0", "less than or equal to the minimum of 1"]),
    ((["phases", "water", "c0"], -5.0), ["phases.water.c0", "-5.0"]),
    ((["time"], KeyError), ["'time' is a required property"]),
    ((["fluid", 0, "hi"], [0.05, 0.02]), ["fluid.0", "particles outside the domain"]),
    ((["fluid", 0, "phase"], "oil"), ["fluid.0.phase", "'oil'", "water"]),
    ((["domain", "lo"], [0.0, 0.0, 0.0]), ["domain.lo", "needs 2 entries"]),
    ((["walls", "treatment"], "sticky"), ["walls.treatment", "'sticky'", "'wall_layer'"]),
    ((["domain", "hi"], [0.002, 0.04]), ["periodic axis x", "shorter than the kernel support"]),
    ((["phases"], {"oil": {"rho0": 900.0, "mu": 1.0, "c0": 5.0}, "air": {"rho0": 1.2, "mu": 1e-5, "c0": 5.0}}),
     ["phases", "one must be named 'water'"]),
]


@pytest.mark.parametrize("mutation, words", CASES, ids=[w[0] for _, w in CASES])
def test_bad_scene_names_key_value_and_allowed(tmp_path, capsys, mutation, words):
    path = write(tmp_path, mutate(*mutation))
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["run", path, "--out", str(tmp_path / "run"), "--quiet"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    for word in words:
        assert word in err, (word, err)


def test_unknown_builtin_scene_lists_the_builtins(capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["run", "no_such_scene", "--quiet"])
    assert exit_info.value.code == 2
    assert "laminar_channel" in capsys.readouterr().err


def test_bad_override(capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["run", "laminar_channel", "--set", "numerics.dt_factor", "--quiet"])
    assert exit_info.value.code == 2
    assert "key.path=value" in capsys.readouterr().err


def test_overrides_parse_numbers_and_nested_keys():
    s = scene.load("laminar_channel", ["particles.spacing=2e-3", "numerics.integrator=symplectic"])
    assert s["particles"]["spacing"] == 0.002
    assert s["numerics"]["integrator"] == "symplectic"


def test_cli_exit_status_without_traceback(tmp_path):
    path = write(tmp_path, mutate(["numerics"], {"dt_factor": 9.0}))
    proc = subprocess.run([sys.executable, "-m", "sph.cli", "run", path, "--quiet"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.startswith("sph: error: ")


def test_scenes_names_lists_every_builtin_without_building_one(capsys, monkeypatch):
    """`sph scenes --names` (what the workflow asks at parse time) builds no scene: the full
    listing counts each scene's particles, which compiles the wall geometry on a cold cache."""
    from sph import cli, simulation

    def refuse(*a, **k):
        raise AssertionError("--names built a Simulation")

    monkeypatch.setattr(simulation, "Simulation", refuse)
    assert cli.main(["scenes", "--names"]) == 0
    assert capsys.readouterr().out.split() == scene.builtin_names()


def test_every_builtin_scene_loads():
    for name in scene.builtin_names():
        s = scene.load(name)
        assert s["name"] == name


def _without(s, *keys):
    return {k: v for k, v in s.items() if k not in keys}


def test_a_scene_with_a_base_is_the_base_with_its_own_keys_over_it(tmp_path):
    """``base``: the built-in's keys first, mappings merged key by key, lists replaced whole; the
    name and the prose are the variant's own, and --set applies on top of both."""
    raw = {"name": "finer", "base": "laminar_channel", "particles": {"spacing": 0.0015},
           "time": {"end": 0.5}}
    path = tmp_path / "finer.yaml"
    path.write_text(yaml.safe_dump(raw))
    derived = scene.load(path, ["numerics.integrator=symplectic"])
    plain = scene.load("laminar_channel", ["particles.spacing=0.0015", "time.end=0.5",
                                           "numerics.integrator=symplectic"])
    assert derived["name"] == "finer" and derived["base"] == "laminar_channel"
    assert derived["description"] == ""                  # not the base's prose
    assert derived["time"]["output_interval"] == plain["time"]["output_interval"]   # merged, not replaced
    assert _without(derived, "name", "base", "description") == _without(plain, "name", "description")


def test_the_resolved_channel_is_the_turbulent_channel_with_its_wider_kernel():
    """turbulent_channel_resolved carries no copy of the channel: what it changes is h alone."""
    resolved, channel = scene.load("turbulent_channel_resolved"), scene.load("turbulent_channel")
    assert resolved["particles"]["h_over_spacing"] == 1.8 != channel["particles"]["h_over_spacing"]
    resolved["particles"]["h_over_spacing"] = channel["particles"]["h_over_spacing"]
    assert _without(resolved, "name", "base", "description") == _without(channel, "name", "description")


@pytest.mark.parametrize("base, words", [("no_such_scene", ["base: 'no_such_scene'", "laminar_channel"]),
                                         (3, ["base: 3", "not a built-in scene"])])
def test_a_base_that_is_not_a_builtin_scene_is_named(tmp_path, capsys, base, words):
    path = write(tmp_path, {"name": "x", "base": base})
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["run", path, "--out", str(tmp_path / "run"), "--quiet"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1, err
    for word in words:
        assert word in err, (word, err)


def test_built_in_scenes_whose_bases_go_round_are_refused(tmp_path, monkeypatch):
    for name, base in (("a", "b"), ("b", "a")):
        (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump({"name": name, "base": base}))
    monkeypatch.setattr(scene, "builtin_dir", lambda: tmp_path)
    with pytest.raises(scene.SceneError, match=r"extends itself \(a -> b -> a\)"):
        scene.load("a")


def _both_tiers(name):
    """Fast tier: interpreted (no kernel set compiled per scene). Full tier: compiled, the three
    single-phase dam breaks (the same kernels) on one xdist worker, so the second and third load
    what the first compiled instead of compiling it beside it."""
    group = "dam_break" if name in ("dam_break", "dam_break_obstacle", "dam_break_gate") else name
    return [pytest.param(name, marks=pytest.mark.interpreted, id=f"{name}-interpreted"),
            pytest.param(name, marks=[pytest.mark.full, pytest.mark.xdist_group(group)], id=f"{name}-compiled")]


# the fields the step's passes write: each must hold what they wrote, not its fill (a parallel
# loop whose writes Numba dropped leaves the fill: sph/forces.py, "Numba's parallel loops")
WRITTEN = ("pairs", "drho", "listed", "nu_t", "layer_depth", "visc_c", "div_t", "apx", "apy", "gcx", "gmx",
           "rn", "signed")


def _steps_tiers(name):
    """A scene over a base steps in the full tier only: the fast tier steps its base, and
    test_the_resolved_channel_... says what it changes."""
    tiers = _both_tiers(name)
    return tiers[1:] if "base" in yaml.safe_load((scene.builtin_dir() / f"{name}.yaml").read_text()) else tiers


@pytest.mark.parametrize("name", [p for n in scene.builtin_names() for p in _steps_tiers(n)])
def test_every_builtin_scene_steps(name, request):
    """Each built-in scene, as shipped, takes three steps compiled, two interpreted (the second
    from the state the first left; an interpreted step of the largest scenes takes 10-15 s), and
    stays finite (so none rots)."""
    from sph import integrators, simulation

    wanted = 2 if request.node.get_closest_marker("interpreted") else 3
    sim = simulation.Simulation(scene.load(name))
    status, bad, steps = sim.advance(1.0, wanted)
    assert status == integrators.RUNNING and steps == wanted, sim.failure_message(status, bad)
    assert np.all(np.isfinite(sim.u)) and np.all(np.isfinite(sim.rho))
    for field in WRITTEN:
        values = sim.state.get(field)
        if values is not None:
            assert np.any(values != particles.BY_NAME[field].fill), f"{name}: {field} never written"
