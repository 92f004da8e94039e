"""A run folder protects itself (issue 25): a second run into it is refused, a second process is
locked out, a resume checks what it continues, a damaged snapshot is passed over, and the
machine's failures (a full disk, a folder gone, a read-only disk) end in one line and an honest
run.json from which the run resumes.

One tiny scene (laminar_channel at r0 = 4 mm, 6 steps) for every test that steps, so Numba
compiles once; most tests refuse before the first step.
"""
import errno
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from sph import cli, output, run_folder, scene, simulation

# the tiny laminar channel's kernels, compiled once: these tests and the scene's own step on one xdist worker
pytestmark = pytest.mark.xdist_group("laminar_channel")

# end 0.0012 s in outputs of 0.0002 s: 6 x 0.0002 is 0.0012000000000000001 in floating point, so
# this is also the case of an end time the output times used to pass by a round-off step
BASE = ["particles.spacing=0.004", "time.output_interval=0.0002"]
END = ["time.end=0.0012"]
HALF = ["time.end=0.0006"]          # 3 x 0.0002 = 0.0006000000000000001: the same round-off


def sets(*groups):
    return [a for g in groups for s in g for a in ("--set", s)]


def run_cli(out, *extra, groups=(BASE, END)):
    return cli.main(["run", "laminar_channel", "--out", str(out), "--quiet", *sets(*groups), *extra])


def refused(capsys, argv, code=2):
    """Run the CLI, expect exit ``code`` with one line on stderr; return the line."""
    with pytest.raises(SystemExit) as info:
        cli.main(argv)
    assert info.value.code == code
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith("sph: error: "), err
    return err


def last_state(out):
    return output.read_snapshot(output.snapshots(out)[-1])


def same_state(a, b):
    for var in ("x", "y", "u", "v", "rho", "id"):
        assert np.array_equal(a[var].values, b[var].values), var
    assert a.attrs["time"] == b.attrs["time"] and a.attrs["step"] == b.attrs["step"]


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    """The uninterrupted run every other compares with."""
    out = tmp_path_factory.mktemp("straight") / "run"
    assert run_cli(out) == 0
    return out


def copy_of(straight, tmp_path):
    target = tmp_path / "copy"
    shutil.copytree(straight, target)
    return target


# ------------------------------------------------------------------ item 1: refusal, overwrite, lock
def test_a_second_run_into_a_folder_holding_one_is_refused_and_the_first_kept(straight, tmp_path, capsys):
    out = copy_of(straight, tmp_path)
    before = {p.name: p.read_bytes() for p in output.snapshots(out)}
    err = refused(capsys, ["run", "dam_break", "--out", str(out), "--quiet"])
    assert "already holds a run" in err and "--resume" in err and "--overwrite" in err, err
    assert {p.name: p.read_bytes() for p in output.snapshots(out)} == before


def test_overwrite_replaces_the_old_run_and_leaves_nothing_of_it(straight, tmp_path):
    out = copy_of(straight, tmp_path)
    (out / "failed_state.nc").write_bytes(b"an old blow-up")
    (out / "vtk").mkdir()
    (out / "vtk" / "snap_000009.vtu").write_text("old export")
    (out / "snapshots" / "snap_000009.nc").write_bytes(b"an old run's snapshot")
    (out / "snapshots" / ".snap_000010.nc.4242.tmp").write_bytes(b"half a write")
    (out / "workflow_resume.json").write_text("{}")            # not the run's: stays
    assert run_cli(out, "--overwrite", groups=(BASE, HALF)) == 0
    assert [p.name for p in output.snapshots(out)] == [f"snap_{k:06d}.nc" for k in range(4)]
    assert not (out / "failed_state.nc").exists() and not (out / "vtk").exists()
    assert not [p for p in (out / "snapshots").iterdir() if p.name.startswith(".")]
    assert (out / "workflow_resume.json").exists()
    assert json.loads((out / "run.json").read_text())["time"] == 0.0006


def test_a_folder_holding_only_other_files_takes_a_new_run(tmp_path):
    """The workflow's run.partial/: emptied, its own workflow_resume.json written, then sph run
    without --resume or --overwrite (workflow/scripts/sph_run.py)."""
    out = tmp_path / "run.partial"
    out.mkdir()
    (out / "workflow_resume.json").write_text("{}")
    assert run_folder.RunFolder(out).holds_run() is None
    assert run_cli(out, groups=(BASE, HALF)) == 0
    assert (out / "workflow_resume.json").exists() and len(output.snapshots(out)) == 4


def test_resume_and_overwrite_together_are_refused(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        run_cli(tmp_path / "run", "--resume", "--overwrite")
    assert info.value.code == 2
    assert "not allowed with" in capsys.readouterr().err


HOLDER = """
import sys, time
from sph.run_folder import RunFolder
folder = RunFolder(sys.argv[1])
folder.acquire()
print("locked", flush=True)
time.sleep(60)
"""


def test_a_folder_in_use_is_refused_naming_the_holder_and_freed_when_it_is_killed(tmp_path, capsys):
    out = tmp_path / "run"
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(out)], stdout=subprocess.PIPE, text=True,
                              env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    try:
        assert holder.stdout.readline().strip() == "locked"
        err = refused(capsys, ["run", "laminar_channel", "--out", str(out), "--quiet", *sets(BASE, END)])
        assert f"in use by another sph run (process {holder.pid})" in err, err
        assert not (out / "snapshots").exists()
    finally:
        holder.kill()                       # SIGKILL: the kernel releases the lock
        holder.wait()
    folder = run_folder.RunFolder(out)
    folder.acquire()
    folder.release()


# --------------------------------------------------------------------------- item 2: resume checks
def test_a_resume_without_run_json_checks_the_snapshot_own_scene(straight, tmp_path, capsys):
    out = copy_of(straight, tmp_path)
    (out / "run.json").unlink()
    last = last_state(out)
    assert last.attrs["sph_version"] and len(last.attrs["scene_sha256"]) == 64
    recorded = json.loads(last.attrs["scene_json"])
    assert recorded["particles"]["spacing"] == 0.004 and recorded["walls"]["treatment"] == "wall_layer"
    for change in (["walls.treatment=free_slip"], ["physics.les={model: smagorinsky}"]):
        err = refused(capsys, ["run", "laminar_channel", "--out", str(out), "--quiet", "--resume",
                               *sets(BASE, END, change)])
        assert "--resume" in err and "snap_000006.nc" in err and change[0].split("=")[0] in err, err
    # the same scene (only time.end may differ): accepted, nothing left to do
    assert run_cli(out, "--resume") == 0
    assert json.loads((out / "run.json").read_text())["status"] == "finished"


def test_a_resume_from_a_snapshot_that_names_no_scene_and_no_run_json_is_refused(straight, tmp_path, capsys):
    out = copy_of(straight, tmp_path)
    (out / "run.json").unlink()
    path = output.snapshots(out)[-1]
    ds = output.read_snapshot(path)
    for key in ("scene_json", "scene_sha256"):
        del ds.attrs[key]
    path.unlink()
    ds.to_netcdf(path)                      # as written before issue 25
    err = refused(capsys, ["run", "laminar_channel", "--out", str(out), "--quiet", "--resume", *sets(BASE, END)])
    assert "cannot be checked" in err and "--overwrite" in err, err


def test_a_truncated_last_snapshot_is_reported_and_the_one_before_resumed(straight, tmp_path, capsys):
    out = copy_of(straight, tmp_path)
    last = output.snapshots(out)[-1]
    with open(last, "r+b") as f:
        f.truncate(last.stat().st_size // 3)
    capsys.readouterr()
    assert run_cli(out, "--resume") == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("sph: warning: ") and "damaged snapshot" in err[0], err
    assert (out / "snapshots" / (last.name + ".damaged")).exists()
    same_state(last_state(out), last_state(straight))
    # sph export also passes it over with a warning instead of a traceback
    shutil.copy(out / "snapshots" / (last.name + ".damaged"), last)
    assert cli.main(["export", str(out), "--vtk"]) == 0
    captured = capsys.readouterr()
    assert "damaged snapshot" in captured.err and "left out of the export" in captured.err
    assert "snap_000005.vtu" in captured.out and "snap_000006.vtu" not in captured.out


def test_snapshot_names_sort_by_their_number_past_a_million(tmp_path):
    snaps = tmp_path / "snapshots"
    snaps.mkdir()
    for k in (999_998, 1_000_000, 999_999, 1_000_001):
        output.snapshot_path(tmp_path, k).write_bytes(b"")
    (snaps / "snap_000003.nc.damaged").write_bytes(b"")
    assert [output.snapshot_index(p) for p in output.snapshots(tmp_path)] == [999_998, 999_999, 1_000_000,
                                                                            1_000_001]
    assert output.snapshot_path(tmp_path, 1_000_000).name == "snap_1000000.nc"


def test_a_snapshot_is_fsynced_and_renamed_into_place(tmp_path, monkeypatch):
    """What is renamed has been flushed to disk first: a power cut leaves the old file or the new one."""
    synced, renamed = [], []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(output.os, "fsync", lambda fd: (synced.append(os.readlink(f"/proc/self/fd/{fd}")),
                                                         real_fsync(fd)))
    monkeypatch.setattr(output.os, "replace", lambda a, b: (renamed.append((str(a), str(b), list(synced))),
                                                            real_replace(a, b)))
    path = output.snapshot_path(tmp_path, 1)
    output.write_snapshot(path, {"x": np.zeros(3)}, {"time": 0.0})
    (tmp, final, synced_before), = renamed
    assert final == str(path) and tmp in synced_before and os.path.basename(tmp).startswith(".")
    assert str(path.parent) in synced          # the folder's entry after the rename
    assert output.read_snapshot(path).attrs["time"] == 0.0


# -------------------------------------------------------------- item 3: the machine's failures
def test_a_full_disk_mid_run_is_one_line_a_failed_record_no_temporaries_and_resumes(straight, tmp_path,
                                                                                  monkeypatch, capsys):
    """netCDF on a full disk raises RuntimeError('NetCDF: HDF error') and leaves a partial file (as
    measured on a 300 kB tmpfs); here the third snapshot's write does that, and run.json's atomic
    write fails too (no room for a new file), so the record is rewritten in place."""
    out = tmp_path / "run"
    real = xr.Dataset.to_netcdf
    calls = {"n": 0}

    def full_disk(self, path=None, *a, **k):
        calls["n"] += 1
        if calls["n"] >= 3:
            with open(path, "wb") as f:
                f.write(b"\x89HDF partial")
            raise RuntimeError("NetCDF: HDF error")
        return real(self, path, *a, **k)

    real_json = output.write_json_atomic

    def no_new_files(path, text):
        if calls["n"] >= 3:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        return real_json(path, text)

    with monkeypatch.context() as m:
        m.setattr(xr.Dataset, "to_netcdf", full_disk)
        m.setattr(output.shutil, "disk_usage", lambda p: shutil._ntuple_diskusage(10**9, 10**9, 0))
        m.setattr(output, "write_json_atomic", no_new_files)
        err = refused(capsys, ["run", "laminar_channel", "--out", str(out), "--quiet", *sets(BASE, END)], code=1)
    assert "No space left on device" in err and "snap_000002.nc" in err and "--resume" in err, err
    record = json.loads((out / "run.json").read_text())
    assert record["status"] == "failed" and "No space left on device" in record["message"], record
    assert "step" in record["message"]
    assert not [p for d in (out, out / "snapshots") for p in d.iterdir() if ".tmp" in p.name]
    assert [p.name for p in output.snapshots(out)] == ["snap_000000.nc", "snap_000001.nc"]
    # the cause gone, the run resumes and ends where the uninterrupted one did
    assert run_cli(out, "--resume") == 0
    same_state(last_state(out), last_state(straight))
    assert len(output.snapshots(out)) == len(output.snapshots(straight))


def test_a_run_folder_removed_mid_run_is_one_line(tmp_path):
    out = tmp_path / "run"
    s = scene.load("laminar_channel", BASE + END)
    remove = simulation.callbacks.Sampler([0.0004], lambda sim, t: shutil.rmtree(out))
    with pytest.raises(simulation.RunFailed) as info:
        simulation.run(s, out, progress=False, log=lambda *a: None, attach=[remove])
    message = str(info.value)
    assert info.value.code == 1 and len(message.splitlines()) == 1
    assert "No such file or directory" in message and "the run folder is gone" in message, message
    assert not out.exists()                 # not silently recreated


def test_out_naming_a_file_is_one_line(tmp_path, capsys):
    target = tmp_path / "a_file"
    target.write_text("not a folder")
    err = refused(capsys, ["run", "laminar_channel", "--out", str(target), "--quiet", *sets(BASE, END)])
    assert "is a file, not a folder" in err, err
    err = refused(capsys, ["run", "laminar_channel", "--out", str(target / "run"), "--quiet", *sets(BASE, END)])
    assert "a folder above it is a file" in err, err
    assert target.read_text() == "not a folder"


def test_a_read_only_folder_is_one_line(tmp_path, capsys, monkeypatch):
    """chmod does not stop root, so the read-only disk is the system call's EROFS where tests run as root."""
    out = tmp_path / "ro"
    out.mkdir()
    if os.geteuid() != 0:
        out.chmod(0o555)
    else:
        real_open = os.open

        def read_only(path, flags, *a, **k):
            if flags & os.O_CREAT and str(path).startswith(str(out)):
                raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(path))
            return real_open(path, flags, *a, **k)
        monkeypatch.setattr(run_folder.os, "open", read_only)
    try:
        err = refused(capsys, ["run", "laminar_channel", "--out", str(out), "--quiet", *sets(BASE, END)])
    finally:
        out.chmod(0o755)
    assert "cannot write in it" in err and ("Read-only" in err or "Permission denied" in err), err


def test_a_scene_path_that_is_a_folder_is_one_line(tmp_path, capsys):
    folder = tmp_path / "scene.yaml"
    folder.mkdir()
    err = refused(capsys, ["run", str(folder), "--out", str(tmp_path / "run"), "--quiet"])
    assert "is a folder, not a YAML file" in err, err


# ------------------------------------------------------------------ item 4: the end time once
def test_the_end_time_is_written_once_and_a_resumed_run_equals_a_straight_one(straight, tmp_path):
    """end 0.0012 s, outputs every 0.0002 s: one snapshot per output time, the last at exactly the
    end (not a step of 1e-19 s later at 0.0012000000000000001); a run to 0.0006 s resumed to the
    end is the uninterrupted run bit for bit."""
    times = [output.read_snapshot(p).attrs["time"] for p in output.snapshots(straight)]
    assert times == [0.0, 0.0002, 0.0004, 0.0006, 0.0008, 0.001, 0.0012]
    out = tmp_path / "run"
    assert run_cli(out, groups=(BASE, HALF)) == 0
    assert last_state(out).attrs["time"] == 0.0006
    assert run_cli(out, "--resume") == 0
    assert [p.name for p in output.snapshots(out)] == [p.name for p in output.snapshots(straight)]
    same_state(last_state(out), last_state(straight))


def test_output_times_are_decimal_multiples_ending_on_the_end_once():
    from sph.callbacks import output_times, schedule
    assert output_times(0.3, 0.05).tolist() == [0.05, 0.1, 0.15, 0.2, 0.25, 0.3]
    assert output_times(0.31, 0.05).tolist()[-2:] == [0.3, 0.31]
    assert output_times(0.01, 0.3).tolist() == [0.01]
    assert schedule(0.002, 0.012, start=0.004, first=0).tolist() == [0.004, 0.006, 0.008, 0.01, 0.012]
    # two callbacks' versions of one time are one landing, the end where it is one of them
    assert simulation._distinct(np.array([0.3, 6 * 0.05, 0.1]), 0.3).tolist() == [0.1, 0.3]
    assert simulation._distinct(np.array([0.30000000000000004, 0.3]), 0.3).tolist() == [0.3]


def test_the_lock_is_released_after_a_run(straight):
    folder = run_folder.RunFolder(straight)
    folder.acquire()
    folder.release()
    assert (straight / run_folder.LOCK_NAME).read_text().strip().isdigit()


def test_a_stale_lock_file_of_a_killed_run_does_not_block(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / run_folder.LOCK_NAME).write_text("99999999\n")  # left by a process that is gone: no flock on it
    with run_folder.RunFolder(out) as folder:
        assert folder.holds_run() is None


def test_a_failed_small_write_names_its_file_and_leaves_no_temporary(tmp_path, monkeypatch):
    """On a full disk run.json's write fails in write() or fsync(), errors that name no file."""
    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    monkeypatch.setattr(output.os, "fsync", full)
    with pytest.raises(OSError) as info:
        output.write_json_atomic(tmp_path / "run.json", "{}")
    assert info.value.errno == errno.ENOSPC and info.value.filename == str(tmp_path / "run.json")
    assert list(tmp_path.iterdir()) == []
