"""Run the OpenFOAM twin of a benchmark: copy its case, set its parameters, run it.

Every benchmark has a native OpenFOAM case in ``foam_cases/<name>/`` (same
name as its SPH scene).  A case keeps all per-run knobs (cell counts, end
time, write interval, MPI ranks and the physical parameters that must match
the SPH scene) in one file, ``system/caseParameters``, which the other
dictionaries ``#include``; its ``Allrun`` is the one list of the steps
(blockMesh, topoSet/subsetMesh, setFields, decomposePar, the solver, ...),
so a case runs the same by hand (``./Allrun``) and from here.

:func:`run_case` copies the case to a work folder, rewrites the values in
``system/caseParameters``, runs ``Allrun`` and records cells, time steps,
wall time and the OpenFOAM version in ``foam_run.json`` beside the results.
A failed step raises :class:`FoamRunError`, naming the utility and its log.

OpenFOAM is Debian's ``openfoam`` package (v1912).  Its binaries need
``WM_PROJECT_DIR`` (the package's ``share/openfoam``); :func:`foam_environment`
sets it when it is unset.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

from foamlib import FoamCase, FoamFile

CASES_DIR = Path(__file__).resolve().parents[2] / "foam_cases"
CASE_NAMES = (
    "laminar_channel",
    "open_channel",
    "turbulent_channel",
    "dam_break",
    "dam_break_obstacle",
    "stepped_spillway",
)
DEBIAN_WM_PROJECT_DIR = "/usr/share/openfoam"
INSTALL_HINT = (
    "OpenFOAM was not found: blockMesh is not on the PATH. Install Debian's "
    "package with `sudo apt-get install openfoam` (or run `make setup`)."
)
# Parameters that take one of a few words; every other parameter is a number.
CHOICES = {"LESModel": ("Smagorinsky", "WALE"), "turbulence": ("RAS", "LES")}
# Parameters that are counts (cells, MPI ranks): whole numbers.
COUNTS = ("nx", "ny", "nz", "nProcs")
RECORD_NAME = "foam_run.json"


class OpenFOAMNotFound(RuntimeError):
    """OpenFOAM is not installed, or its environment cannot be found."""


class FoamRunError(RuntimeError):
    """An OpenFOAM utility failed; ``utility`` and ``log`` say which and where."""

    def __init__(self, utility: str, log: Path, detail: str = ""):
        self.utility = utility
        self.log = Path(log)
        message = f"OpenFOAM step '{utility}' failed; see its log {self.log}"
        if detail:
            message += f"\n{detail}"
        super().__init__(message)


def foam_environment() -> dict[str, str]:
    """The process environment with ``WM_PROJECT_DIR`` set (Debian's default when unset)."""
    env = dict(os.environ)
    env.setdefault("WM_PROJECT_DIR", DEBIAN_WM_PROJECT_DIR)
    return env


def check_openfoam() -> None:
    """Raise :class:`OpenFOAMNotFound`, saying how to install it, unless OpenFOAM is usable.

    Also sets ``WM_PROJECT_DIR`` in this process when it is unset, so that
    foamlib's own calls of OpenFOAM utilities work too.
    """
    if shutil.which("blockMesh") is None:
        raise OpenFOAMNotFound(INSTALL_HINT)
    project_dir = Path(foam_environment()["WM_PROJECT_DIR"])
    if not (project_dir / "etc" / "controlDict").is_file():
        raise OpenFOAMNotFound(
            f"OpenFOAM's etc/controlDict is not under WM_PROJECT_DIR={project_dir}; "
            f"point WM_PROJECT_DIR at the package's share/openfoam folder "
            f"(Debian: {DEBIAN_WM_PROJECT_DIR}), or reinstall with "
            "`sudo apt-get install openfoam`."
        )
    os.environ.setdefault("WM_PROJECT_DIR", str(project_dir))


def case_source(case_name: str) -> Path:
    """The folder of a case in ``foam_cases/``; an unknown name lists the known ones."""
    if case_name not in CASE_NAMES:
        raise ValueError(f"unknown case {case_name!r}; the cases are: {', '.join(CASE_NAMES)}")
    return CASES_DIR / case_name


def read_parameters(case_dir: str | Path) -> dict:
    """The entries of a case's ``system/caseParameters``, read with foamlib."""
    return dict(FoamFile(Path(case_dir) / "system" / "caseParameters").as_dict())


_ENTRY = re.compile(r"^(?P<key>[A-Za-z_]\w*)(?P<gap>\s+)(?P<value>[^;/]*?)(?P<end>\s*;.*)$")


def write_parameters(case_dir: str | Path, parameters: dict) -> dict:
    """Set values in ``system/caseParameters``, keeping its layout and comments.

    Only keys already in the file can be set (an unknown key raises and lists
    the known ones); words listed in :data:`CHOICES` are checked.  The file is
    read back with foamlib and the parameters now in force are returned.
    """
    path = Path(case_dir) / "system" / "caseParameters"
    known = read_parameters(case_dir)
    unknown = sorted(set(parameters) - set(known))
    if unknown:
        raise ValueError(
            f"{path.parent.parent.name} has no parameter {', '.join(unknown)}; "
            f"its parameters are: {', '.join(known)}"
        )
    for key, value in parameters.items():
        if key in CHOICES and value not in CHOICES[key]:
            raise ValueError(f"{key} must be one of {', '.join(CHOICES[key])}, got {value!r}")
        if isinstance(known[key], (int, float)) and not isinstance(value, (int, float)):
            raise ValueError(f"{key} must be a number, got {value!r}")
        if key in COUNTS and not (float(value).is_integer() and value >= 1):
            raise ValueError(f"{key} must be a whole number >= 1, got {value!r}")
    lines = path.read_text().splitlines(keepends=True)
    for i, line in enumerate(lines):
        match = _ENTRY.match(line)
        if match and match["key"] in parameters:
            value = parameters[match["key"]]
            if match["key"] in COUNTS:
                value = int(value)
            text = str(value)
            gap = match["gap"] if len(match["gap"]) > 1 else " "
            # keep the comment column where it was when the new value fits
            width = len(match["value"])
            lines[i] = f"{match['key']}{gap}{text.ljust(width)}{match['end']}\n"
    path.write_text("".join(lines))
    in_force = read_parameters(case_dir)
    for key, value in parameters.items():
        if in_force[key] != value and not (
            isinstance(value, (int, float)) and float(in_force[key]) == float(value)
        ):
            raise RuntimeError(f"could not set {key} = {value!r} in {path}")
    return in_force


def _copy_case(source: Path, workdir: Path) -> None:
    if workdir.exists():
        leftovers = [p for p in workdir.iterdir()]
        if leftovers and not (workdir / "Allrun").exists():
            raise FileExistsError(
                f"{workdir} exists and is not an OpenFOAM case folder; give an empty or new folder"
            )
        shutil.rmtree(workdir)
    shutil.copytree(
        source,
        workdir,
        ignore=shutil.ignore_patterns("log.*", "processor*", "postProcessing", "polyMesh", "__pycache__"),
    )


def _fatal_logs(workdir: Path) -> list[Path]:
    return sorted(p for p in workdir.glob("log.*") if "FOAM FATAL" in p.read_text(errors="replace"))


def _tail(path: Path, n: int = 15) -> str:
    lines = path.read_text(errors="replace").splitlines()
    for i, line in enumerate(lines):
        if "FOAM FATAL" in line:
            return "\n".join(lines[i : i + n])
    return "\n".join(lines[-n:])


def _count_cells(workdir: Path) -> int:
    """Cells of the final mesh, from the ``note`` in the header of polyMesh/owner."""
    note = FoamFile(workdir / "constant" / "polyMesh" / "owner")["FoamFile"]["note"]
    return int(re.search(r"nCells:\s*(\d+)", str(note)).group(1))


def _solver_log_facts(log: Path) -> dict:
    text = log.read_text(errors="replace")
    build = re.search(r"^Build\s*:\s*(.+)$", text, re.M)
    version = re.search(r"OPENFOAM=(\d+)", build.group(1)) if build else None
    exec_times = re.findall(r"^ExecutionTime = ([0-9.eE+-]+) s\s+ClockTime = ([0-9.eE+-]+) s", text, re.M)
    return {
        "time_steps": len(re.findall(r"^Time = ", text, re.M)),
        "openfoam_version": f"v{version.group(1)}" if version else None,
        "openfoam_build": build.group(1).strip() if build else None,
        "solver_execution_time_s": float(exec_times[-1][0]) if exec_times else None,
        "solver_clock_time_s": float(exec_times[-1][1]) if exec_times else None,
    }


def run_case(case_name: str, workdir: str | Path, parameters: dict | None = None, parallel: int = 1) -> dict:
    """Run the OpenFOAM twin ``case_name`` in ``workdir`` and return its run record.

    ``workdir`` becomes a copy of ``foam_cases/<case_name>`` (a previous run
    there is replaced) with ``parameters`` written into
    ``system/caseParameters``; then the case's ``Allrun`` runs every step,
    each into its own ``log.<utility>`` in ``workdir``.  With ``parallel`` > 1
    the solver runs on that many MPI ranks (decomposePar, ``mpirun -np N
    --oversubscribe``, plus ``--allow-run-as-root`` as root, reconstructPar;
    simple decomposition); the processor folders are removed once
    reconstructed, so the case reads as a serial one.  The workflow's
    ``foam_run`` passes its threads here.

    The record (also written to ``workdir/foam_run.json``) holds the case,
    the parameters in force, cells, time steps, wall time, the OpenFOAM
    version and the written times.  Raises :class:`FoamRunError` when a step
    exits non-zero or writes FOAM FATAL, :class:`OpenFOAMNotFound` when
    OpenFOAM is absent, ``ValueError`` for an unknown case or parameter.
    """
    check_openfoam()
    source = case_source(case_name)
    parameters = dict(parameters or {})
    if int(parallel) < 1:
        raise ValueError(f"parallel must be >= 1, got {parallel}")
    parameters["nProcs"] = int(parallel)
    workdir = Path(workdir).resolve()
    _copy_case(source, workdir)
    in_force = write_parameters(workdir, parameters)

    start = time.perf_counter()
    with open(workdir / "log.Allrun", "w") as allrun_log:
        proc = subprocess.run(
            ["bash", str(workdir / "Allrun")],
            cwd=workdir,
            env=foam_environment(),
            stdout=allrun_log,
            stderr=subprocess.STDOUT,
        )
    wall_time = time.perf_counter() - start

    fatal = _fatal_logs(workdir)
    if proc.returncode != 0 or fatal:
        allrun_text = (workdir / "log.Allrun").read_text(errors="replace")
        failed = re.search(r"Allrun: FAILED (\S+) .*see (\S+)", allrun_text)
        if failed:
            utility, log = failed.group(1), Path(failed.group(2))
        elif fatal:
            utility, log = fatal[0].name.removeprefix("log."), fatal[0]
        else:
            utility, log = "Allrun", workdir / "log.Allrun"
        detail = _tail(log) if log.is_file() else allrun_text[-2000:]
        raise FoamRunError(utility, log, detail)

    case = FoamCase(workdir)
    solver = str(case.application)
    record = {
        "case": case_name,
        "solver": solver,
        "parameters": in_force,
        "parallel": int(parallel),
        "cells": _count_cells(workdir),
        **_solver_log_facts(workdir / f"log.{solver}"),
        "wall_time_s": round(wall_time, 3),
        "times": [t.time for t in case],
        "logs": sorted(p.name for p in workdir.glob("log.*")),
        "finished": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    (workdir / RECORD_NAME).write_text(json.dumps(record, indent=2) + "\n")
    return record
