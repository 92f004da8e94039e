"""Inputs that used to end in a traceback: non-finite numbers, a spacing no machine
can hold, a bench too small or too stiff to run.  Each gives one line naming the key."""
import math

import pytest
import yaml

from sph import bench, cli, scene, simulation

NON_FINITE = ["time.end=nan", "time.end=inf", "time.end=.inf", "phases.water.c0=nan", "fluid.0.lo.1=-inf"]


@pytest.mark.parametrize("override", NON_FINITE)
def test_a_non_finite_number_is_refused_by_its_key(override):
    key, value = override.split("=")
    with pytest.raises(scene.SceneError) as info:
        scene.load("laminar_channel", [override])
    message = str(info.value)
    assert len(message.splitlines()) == 1, message
    assert f"{key} = " in message and "must be a finite number" in message, message
    assert value.lstrip("-.") in message, message


def test_a_non_finite_number_in_a_yaml_file_is_refused(tmp_path):
    raw = yaml.safe_load((scene.builtin_dir() / "laminar_channel.yaml").read_text())
    raw["time"]["output_interval"] = math.nan   # written as YAML's .nan
    path = tmp_path / "nan.yaml"
    path.write_text(yaml.safe_dump(raw))
    assert ".nan" in path.read_text()
    with pytest.raises(scene.SceneError, match=r"time\.output_interval = nan: must be a finite number"):
        scene.load(str(path))


def test_the_cli_exits_2_with_one_line_for_a_nan(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["run", "laminar_channel", "--set", "time.end=nan", "--out", str(tmp_path / "run"), "--quiet"])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "time.end = nan" in err


def test_the_particle_estimate_counts_the_lattice_of_the_fluid_blocks():
    s = scene.load("laminar_channel")
    assert scene.estimated_particles(s) == 800 == simulation.Simulation(s).n   # 40 x 20
    s3 = scene.load("laminar_channel_3d", ["particles.spacing=2e-4"])   # 200 x 100 x 20 = 400,000
    assert scene.estimated_particles(s3) == 400_000
    # a million 3D particles ran in about 1.3 GiB, Python and Numba included (docs/findings/solver.md),
    # before the neighbour list added ~0.45 GiB (475 bytes per particle measured at 200,976)
    # on two threads (the machine measured): the half passes' scratch rows where the gather's longer list was
    per_million = (scene.estimated_memory_bytes(s3, threads=2) - scene.FIXED_BYTES) / 0.4 / 2**30
    assert 1.4 < per_million < 1.9
    # the scratch rows are per thread; the gather has none
    assert scene.scratch_bytes(s3, 4) == 2 * scene.scratch_bytes(s3, 2) > 0
    assert scene.scratch_bytes(scene.load("laminar_channel_3d", ["numerics.pairs=gather"]), 4) == 0


def test_a_spacing_no_machine_can_hold_is_refused_before_allocating():
    with pytest.raises(scene.SceneError) as info:
        scene.load("laminar_channel", ["particles.spacing=1e-9"])
    message = str(info.value)
    assert len(message.splitlines()) == 1, message
    for word in ("particles.spacing = 1e-09", "8e+14 particles", "GiB"):
        assert word in message, (word, message)


def test_the_memory_limit_is_the_machines(monkeypatch):
    overrides = ["particles.spacing=1e-5"]   # 8 million 2D particles, ~4.5 GiB
    monkeypatch.setattr(scene, "available_memory_bytes", lambda: 1 * 2**30)
    with pytest.raises(scene.SceneError, match="this machine has 1 GiB"):
        scene.load("laminar_channel", overrides)
    monkeypatch.setattr(scene, "available_memory_bytes", lambda: 64 * 2**30)
    assert scene.estimated_particles(scene.load("laminar_channel", overrides)) == 8e6


def test_an_absurd_count_is_refused_even_with_memory_to_spare(monkeypatch):
    monkeypatch.setattr(scene, "available_memory_bytes", lambda: 1e30)
    for spacing in ("1e-9", "5e-324"):   # 8e14 particles; a count that overflows to inf
        with pytest.raises(scene.SceneError, match="particles.spacing"):
            scene.load("laminar_channel", [f"particles.spacing={spacing}"])


@pytest.mark.parametrize("argv, words", [
    (["--dim", "2", "--particles", "35"], ["--particles 35", "at least 36"]),
    (["--dim", "3", "--particles", "-1"], ["--particles -1", "at least 216"]),
    (["--dim", "2", "--particles", "100", "--steps", "0"], ["--steps 0"]),
    (["--dim", "2", "--particles", "100000000000000"], ["particles.spacing", "GiB"]),
])
def test_the_bench_refuses_what_it_cannot_run_in_one_line(capsys, argv, words):
    with pytest.raises(SystemExit) as info:
        cli.main(["bench", *argv])
    assert info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    for word in words:
        assert word in err, (word, err)


@pytest.mark.full
def test_every_bench_variant_runs_past_where_two_phase_blew_up():
    # with the pressure term of (8) and c0_air = c0_water the air left its band at step 26
    result = bench.run_bench(2, 3938, 40)
    assert result["steps"] == 40
    assert set(result["optional_terms"]) == {"les", "viscous_local", "wall_model", "two_phase", "shifting", "rkgc"}
    assert all(v["step_time_s"] > 0 for v in result["optional_terms"].values())


def test_the_two_phase_bench_has_the_base_particles_and_the_interface_remedy():
    base = bench.bench_scene(2, 3938, "base")
    two = bench.bench_scene(2, 3938, "two_phase")
    assert scene.estimated_particles(two) == scene.estimated_particles(base) == 63 * 63
    assert two["physics"]["pressure_gradient"] == "interface"
    ratio = two["phases"]["water"]["rho0"] / two["phases"]["air"]["rho0"]
    # the water's pressures rho_w u_max^2 compress the air by at most eps
    assert ratio * (bench.U_MAX / two["phases"]["air"]["c0"]) ** 2 == pytest.approx(bench.EPS_AIR)
