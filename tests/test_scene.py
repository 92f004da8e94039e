"""Scenes: every kind of mistake gives one clear line and exit status 2."""
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml

from sph import cli, scene
from step_scene import step_three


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


def test_every_builtin_scene_loads():
    for name in scene.builtin_names():
        s = scene.load(name)
        assert s["name"] == name


def _one_worker_per_kernel_set(name):
    """The three single-phase dam breaks compile the same kernels: one xdist worker runs them,
    so the second and third load what the first compiled instead of compiling it beside it."""
    group = "dam_break" if name in ("dam_break", "dam_break_obstacle", "dam_break_gate") else name
    return pytest.param(name, marks=pytest.mark.xdist_group(group), id=name)


def _check_three_steps(name, result):
    assert result["running"] and result["steps"] == 3, result["failure"]
    assert result["finite"], f"{name}: velocity or density not finite"
    assert not result["unwritten"], f"{name}: {result['unwritten']} never written"


@pytest.mark.parametrize("name", scene.builtin_names())
def test_every_builtin_scene_steps_interpreted(name):
    """Each built-in scene, as shipped, takes three steps with Numba's JIT off (the solver's own
    source run by Python, in a child process): the fast tier steps every scene without compiling
    a kernel set per scene; the full tier's twin below compiles them."""
    root = Path(__file__).resolve().parents[1]
    # bytecode kept outside the tree, so each child does not compile its imports from source again
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1", "PYTHONPATH": str(root),
           "PYTHONPYCACHEPREFIX": str(Path(tempfile.gettempdir()) / "sph-les-pycache")}
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    proc = subprocess.run([sys.executable, str(root / "tests" / "step_scene.py"), name], env=env, cwd=root,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    _check_three_steps(name, json.loads(proc.stdout.splitlines()[-1]))


@pytest.mark.full
@pytest.mark.parametrize("name", [_one_worker_per_kernel_set(n) for n in scene.builtin_names()])
def test_every_builtin_scene_steps(name):
    """Each built-in scene, as shipped, takes three steps with its kernel set compiled (so none
    rots, and no parallel loop's writes are dropped by the compiler)."""
    _check_three_steps(name, step_three(name))
