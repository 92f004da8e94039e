#!/usr/bin/env bash
# Installs everything the project needs on a fresh Debian 12 machine:
# OpenFOAM v1912 from Debian's packages, and a virtual environment (.venv)
# with the Python dependencies from pyproject.toml and the project itself.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v blockMesh >/dev/null 2>&1; then
    echo "setup: installing OpenFOAM (Debian package 'openfoam')"
    SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    $SUDO apt-get update -qq || true
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq openfoam
fi

if [ ! -x .venv/bin/python ]; then
    echo "setup: creating .venv"
    python3 -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -e ".[test]"
echo "setup: done"
