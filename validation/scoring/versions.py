"""What made the results: the code's commit, the Python packages' versions, OpenFOAM's.

The compare rule writes them into each benchmark's ``metrics.json``, the summary rule
into ``summary.json`` (``validation.scoring.baseline.build``); the pages show them
under "What made these results".
"""
from __future__ import annotations

import os
import platform
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _cmd(args) -> str:
    try:
        out = subprocess.run(args, capture_output=True, text=True, timeout=20, cwd=ROOT)
        return out.stdout.strip() if out.returncode == 0 else ""
    except (OSError, subprocess.TimeoutExpired):
        return ""


def openfoam_version(foam_info: dict | None = None) -> str:
    for key in ("openfoam_version", "foam_version", "version"):
        if foam_info and foam_info.get(key):
            return str(foam_info[key])
    if os.environ.get("WM_PROJECT_VERSION"):
        return os.environ["WM_PROJECT_VERSION"]
    deb = _cmd(["dpkg-query", "-W", "-f=${Version}", "openfoam"])
    return f"Debian openfoam {deb}" if deb else "unknown"


def versions(foam_info: dict | None = None) -> dict:
    """Versions of what made the results: code commit, Python packages, OpenFOAM."""
    import importlib.metadata as md

    out = {"python": platform.python_version(), "platform": platform.platform()}
    for pkg in ("sph-les-workbench", "numpy", "numba", "xarray", "netCDF4", "matplotlib", "meshio", "foamlib", "snakemake"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = "not installed"
    commit = _cmd(["git", "rev-parse", "--short", "HEAD"])
    dirty = _cmd(["git", "status", "--porcelain", "--untracked-files=no"])
    out["git_commit"] = (commit + ("+uncommitted changes" if dirty else "")) if commit else "unknown"
    out["openfoam"] = openfoam_version(foam_info)
    return out
