"""A run folder that protects itself: one run per folder, one process at a time, no leftovers.

``sph run`` writes its snapshots, ``run.json`` and the rest into one folder
(``docs/run_folders.md`` says what that guarantees).  ``RunFolder`` is the
part that guards the folder:

- a lock: an advisory ``fcntl.flock`` on ``DIR/.sph.lock``, held for the
  whole run and released by the kernel when the process ends however it
  ends (a SIGKILL included), so a second ``sph run`` on the same folder is
  refused with the holder's PID instead of writing into the first one's run;
- ``holds_run``: the folder already holds a run (run.json, a snapshot or a
  blown-up state), which a new run may replace only when told
  (``--overwrite``) or continue (``--resume``);
- ``clear``: the files a run writes (and ``sph export`` derives from them)
  removed before a new run, so a new run's snapshots never sit beside an
  old run's; other files in the folder (a workflow's own records) are left;
- ``remove_temporary``: the temporary files of writes cut short (a full
  disk, a kill during a write), removed before a run and after a failure.

Errors are one line (``RunFolderError``, a ``ValueError``: the CLI's exit 2).
"""
from __future__ import annotations

import errno
import fcntl
import os
import shutil
from pathlib import Path

from . import output

LOCK_NAME = ".sph.lock"
# what a run writes into its folder (sph/simulation.py, sph/callbacks.py, sph/run_statistics.py) and
# what `sph export` derives from it (sph/export.py): removed together when a run is replaced
RUN_FILES = ("run.json", "failed_state.nc", "statistics.nc", "statistics_state.npz")
RUN_FOLDERS = ("snapshots", "vtk")


class RunFolderError(ValueError):
    """The folder cannot take this run (in use, holds a run, cannot be written); one line."""


def os_reason(error: OSError) -> str:
    """An OSError as a phrase: the system's words and the file they are about."""
    text = error.strerror or str(error) or type(error).__name__
    return f"{text} ({error.filename})" if error.filename else text


class RunFolder:
    """``with RunFolder(path) as folder:`` creates the folder, takes its lock, releases it after."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.lock_path = self.path / LOCK_NAME
        self._fd = None

    # ------------------------------------------------------------------ lock
    def acquire(self) -> None:
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except FileExistsError:
            raise RunFolderError(f"run folder {self.path}: is a file, not a folder") from None
        except NotADirectoryError:
            raise RunFolderError(f"run folder {self.path}: a folder above it is a file") from None
        except OSError as e:
            raise RunFolderError(f"run folder {self.path}: cannot create it: {os_reason(e)}") from None
        if not self.path.is_dir():
            raise RunFolderError(f"run folder {self.path}: is not a folder")
        try:
            fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as e:
            raise RunFolderError(f"run folder {self.path}: cannot write in it: {os_reason(e)}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            holder = self._holder(fd)
            os.close(fd)
            if e.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise RunFolderError(f"run folder {self.path} is in use by another sph run (process {holder}); "
                                     f"wait for it to end, or choose another --out") from None
            raise RunFolderError(f"run folder {self.path}: cannot lock it: {os_reason(e)}") from None
        try:                        # the holder's PID, for the message of the next one refused
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
        except OSError:             # a full disk: the lock holds without the PID
            pass
        self._fd = fd

    @staticmethod
    def _holder(fd: int) -> str:
        try:
            text = os.pread(fd, 32, 0).decode(errors="replace").strip()
        except OSError:
            text = ""
        return text if text.isdigit() else "unknown"

    def release(self) -> None:
        """Release the lock (the lock file stays: removing it would race with a process opening it)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self):
        self.acquire()
        return self

    def __exit__(self, *exc):
        self.release()
        return False

    # ------------------------------------------------------------- contents
    def holds_run(self) -> str | None:
        """What shows that the folder holds a run (a phrase), or None."""
        if (self.path / "run.json").exists():
            return "run.json"
        snaps = output.snapshots(self.path)
        if snaps:
            return f"{len(snaps)} snapshot{'s' if len(snaps) > 1 else ''}"
        if (self.path / "failed_state.nc").exists():
            return "failed_state.nc"
        return None

    def clear(self) -> None:
        """Remove a previous run's files (RUN_FILES, RUN_FOLDERS) and any temporary file."""
        for name in RUN_FILES:
            try:
                (self.path / name).unlink()
            except FileNotFoundError:
                pass
        for name in RUN_FOLDERS:
            if (self.path / name).is_dir():
                shutil.rmtree(self.path / name)
        self.remove_temporary()

    def remove_temporary(self) -> list[Path]:
        """Remove the temporary files of writes cut short (``output.temporary_path``, the statistics'
        ``.NAME.PID.tmp.nc``), in the folder and in snapshots/; returns those removed."""
        removed = []
        for folder in (self.path, self.path / "snapshots"):
            try:
                entries = list(folder.iterdir())
            except OSError:
                continue
            for p in entries:
                if p.name.startswith(".") and ".tmp" in p.name and p.name != LOCK_NAME and p.is_file():
                    try:
                        p.unlink()
                        removed.append(p)
                    except OSError:
                        pass
        return removed
