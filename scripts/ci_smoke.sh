#!/usr/bin/env bash
# CI smoke: the whole validation workflow on the tiny profile (config/smoke.yaml),
# then fail unless it made the report's index page and the PDF, and fail when a
# metric that passed in the stored baseline (validation/baselines/smoke.json)
# does not pass now (results/smoke/summary.json; validation/scoring/baseline.py).
# A few minutes on two cores from a clean results/ (see workflow/README.md).
set -euo pipefail
cd "$(dirname "$0")/.."

export WM_PROJECT_DIR="${WM_PROJECT_DIR:-/usr/share/openfoam}"
start=$(date +%s)
.venv/bin/snakemake validate --cores 2 --configfile config/smoke.yaml

missing=0
for out in reports/html/smoke/index.html reports/validation_smoke.pdf; do
    if [ ! -s "$out" ]; then
        echo "ci_smoke: $out is missing or empty" >&2
        missing=1
    fi
done
[ "$missing" -eq 0 ] || exit 1
.venv/bin/python -m validation.scoring.baseline check smoke
echo "ci_smoke: report and PDF made in $(( $(date +%s) - start )) s"
