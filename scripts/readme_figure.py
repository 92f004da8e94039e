#!/usr/bin/env python3
"""Render the README's picture, docs/img/dam_break_snapshots.png, with the workflow's own
snapshot figure (``validation.report.figures.fig_snapshots``) from one SPH run of dam_break:

    .venv/bin/sph run dam_break --out runs/db20 --set particles.spacing=0.0073
    .venv/bin/python scripts/readme_figure.py runs/db20 docs/img/dam_break_snapshots.png

The report's page draws the same figure from the benchmark's finest run, with the
OpenFOAM twin's interface over it; here the SPH run alone (no twin needed).
The committed picture was rendered from a run of commit 0808039.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from validation.report import figures  # noqa: E402


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    run_dir, out = args
    figures.fig_snapshots({"benchmark": "dam_break"}, {"snapshot_times": [0.2, 0.4, 0.6]}, run_dir, None, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
