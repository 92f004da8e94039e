#!/usr/bin/env bash
# Installs everything the project needs on a fresh Debian 12 machine:
# OpenFOAM v1912 and the PDF's libraries from Debian's packages, and a virtual environment (.venv)
# with the Python dependencies from pyproject.toml and the project itself.
set -euo pipefail
cd "$(dirname "$0")/.."

# Debian packages: OpenFOAM; Pango and a font for WeasyPrint (the PDF report); poppler-utils
# (pdftotext, with which the tests read the PDF back; pdftoppm to look at its pages)
APT=()
command -v blockMesh >/dev/null 2>&1 || APT+=(openfoam)
ldconfig -p | grep 'libpangoft2-1.0.so.0' >/dev/null || APT+=(libpango-1.0-0 libpangoft2-1.0-0 fonts-dejavu-core)
command -v pdftotext >/dev/null 2>&1 || APT+=(poppler-utils)
if [ ${#APT[@]} -gt 0 ]; then
    echo "setup: installing Debian packages ${APT[*]}"
    SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    $SUDO apt-get update -qq || true
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${APT[@]}"
fi

if [ ! -x .venv/bin/python ]; then
    echo "setup: creating .venv"
    python3 -m venv .venv
fi
# uv (from PyPI) resolves and installs the dependencies in seconds where pip takes about a
# minute, most of the test command's set-up on a fresh clone; pip stays the fallback.
if .venv/bin/python -m pip install -q --disable-pip-version-check uv; then
    .venv/bin/python -m uv pip install -q --python .venv/bin/python -e ".[test]"
else
    .venv/bin/python -m pip install -q --upgrade pip
    .venv/bin/python -m pip install -q -e ".[test]"
fi
echo "setup: done"
