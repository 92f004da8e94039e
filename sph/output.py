"""Snapshots: one netCDF file per output time, written atomically.

Layout (the contract other tools read; extend, never change):
``DIR/snapshots/snap_NNNNNN.nc`` with dimension ``particle`` and variables
``x y [z] u v [w] rho p mass phase id``, SI units, each with ``units`` and
``long_name``; global attributes ``time`` (s), ``step``, ``kind``
("scheduled" or "interrupt"), ``scene`` and ``phases`` (names in phase-index
order), and the open boundaries' cumulative ``mass_in`` and ``mass_out``
(kg, per metre of depth in 2D).  Further variables are the rest of the
persistent fields of ``sph.particles`` (what a resume needs: ``ax ay [az]``,
``nu_t`` with LES, ``kind u_b v_b [w_b] rho_b`` with open boundaries).
Since issue 25 each snapshot also carries ``scene_json`` (the resolved scene,
canonical JSON), its ``scene_sha256`` and ``sph_version``, so a resume can
check what it continues without run.json.
A file is written to a temporary name in the same folder, flushed to disk
(fsync) and then renamed, the folder flushed after, so a kill or a power cut
leaves either the old file or the new one whole, never half of one.  The
index has six digits and more past a million; ``snapshots`` sorts by its
number (read the list from it, not from a sorted glob).
"""
from __future__ import annotations

import errno
import hashlib
import json
import os
import shutil
from pathlib import Path

import numpy as np
import xarray as xr

from .particles import FIELDS

# units and long names of every particle variable, from the registry of fields
VARIABLES = {f.name: (f.units, f.long_name) for f in FIELDS}


def snapshot_path(out_dir: Path, index: int) -> Path:
    return Path(out_dir) / "snapshots" / f"snap_{index:06d}.nc"


def snapshot_index(path: Path) -> int:
    """The number of ``snap_NNNNNN.nc`` (six digits or more)."""
    return int(Path(path).stem.split("_", 1)[1])


def canonical_json(scene: dict) -> str:
    """A resolved scene as canonical JSON (sorted keys, no spaces): what snapshots carry and hash."""
    return json.dumps(scene, sort_keys=True, separators=(",", ":"), default=float)


def scene_attrs(scene: dict) -> dict:
    """The snapshot attributes that say which scene a state belongs to."""
    text = canonical_json(scene)
    return {"scene_json": text, "scene_sha256": hashlib.sha256(text.encode()).hexdigest()}


def fsync_folder(folder: Path) -> None:
    """Flush a folder's entries (a rename) to disk; a no-op where folders cannot be opened."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _remove(path: Path) -> None:
    try:
        os.unlink(path)
    except FileNotFoundError:
        pass


def temporary_path(path: Path) -> Path:
    """Where ``path`` is written before its rename: hidden, with the writer's PID, ending in .tmp."""
    return path.with_name(f".{path.name}.{os.getpid()}.tmp")


def write_snapshot(path: Path, fields: dict[str, np.ndarray], attrs: dict, make_folder: bool = True) -> None:
    """Write one snapshot atomically (temporary file, fsync, rename, fsync of the folder).

    A failed write leaves no temporary file behind and raises OSError: the netCDF library's
    own errors (on a full disk it says "NetCDF: HDF error") become ENOSPC when the disk has less
    room left than the snapshot needs, otherwise EIO with the library's message.
    ``make_folder``: create ``snapshots/`` if missing (False in a run: a folder removed under a
    running solver is an error, not something to recreate).
    """
    path = Path(path)
    if make_folder:
        path.parent.mkdir(parents=True, exist_ok=True)
    data = {}
    for name, values in fields.items():
        units, long_name = VARIABLES[name]
        data[name] = ("particle", np.asarray(values), {"units": units, "long_name": long_name})
    ds = xr.Dataset(data, attrs=attrs)
    tmp = temporary_path(path)
    try:
        ds.to_netcdf(tmp)
        _fsync_file(tmp)
    except BaseException as e:
        error = e if isinstance(e, OSError) or not isinstance(e, Exception) else _write_error(path, ds, e)
        _remove(tmp)
        if error is e:
            raise
        raise error from e
    os.replace(tmp, path)
    fsync_folder(path.parent)


def _write_error(path: Path, ds: xr.Dataset, error: Exception) -> OSError:
    try:
        free = shutil.disk_usage(path.parent).free
    except OSError:
        free = None
    if free is not None and free < ds.nbytes + 2**20:
        return OSError(errno.ENOSPC, f"{os.strerror(errno.ENOSPC)} ({free / 2**20:.3g} MiB free, the snapshot "
                                     f"needs about {ds.nbytes / 2**20:.3g} MiB)", str(path))
    return OSError(errno.EIO, f"the netCDF library could not write it ({error})", str(path))


class DamagedSnapshot(ValueError):
    """A snapshot that cannot be read back (truncated, not netCDF, variables missing)."""


def read_snapshot(path: Path) -> xr.Dataset:
    """The snapshot, loaded; DamagedSnapshot (one line) where the file cannot be read whole."""
    try:
        with xr.open_dataset(path) as ds:
            return ds.load()
    except OSError as e:
        if (e.errno or 0) > 0:  # the system's error (no such file, permission, I/O), not the file's
            raise
        reason = " ".join(str(e).split())
        raise DamagedSnapshot(f"{path}: damaged snapshot ({reason[:200]})") from None
    except Exception as e:      # netCDF (errno < 0 above: its own codes), xarray's ValueError, KeyError...
        reason = " ".join(str(e).split()).split(". ")[0] or type(e).__name__
        raise DamagedSnapshot(f"{path}: damaged snapshot ({reason[:200]})") from None


def snapshots(out_dir: Path) -> list[Path]:
    """The run's snapshots in the order of their numbers (also past snap_999999)."""
    found = [p for p in (Path(out_dir) / "snapshots").glob("snap_*.nc") if p.stem[5:].isdigit()]
    return sorted(found, key=snapshot_index)


def write_json_atomic(path: Path, text: str) -> None:
    """Write a small text file atomically (temporary file, fsync, rename); no temporary file is left
    behind on failure."""
    path = Path(path)
    tmp = temporary_path(path)
    try:
        with open(tmp, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
    except OSError as e:
        _remove(tmp)
        if e.filename is None:   # a write's error names no file: name the one meant
            raise OSError(e.errno, e.strerror, str(path)) from e
        raise
    except BaseException:
        _remove(tmp)
        raise
    os.replace(tmp, path)
    fsync_folder(path.parent)
