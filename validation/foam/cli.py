"""The OpenFOAM twins of the benchmarks: run a case, sample it onto the grid.

Command line (for the workflow)::

    python -m validation.foam run CASE --out DIR [--set key=value ...] [--parallel N]
    python -m validation.foam sample DIR --grid '{"x": [0, 0.584, 146], "y": [0, 1.0, 250]}' \\
        --out file.nc [--time all|latest|t1,t2] [--interpolation cellPoint|cell]

``run`` prints the run record (also in ``DIR/foam_run.json``); both first
check that OpenFOAM is installed and say how to install it if not.

The same from Python::

    from validation.foam.run import run_case
    from validation.foam.read import sample_case, write_netcdf, surge_front, column_height, water_volume
    record = run_case("dam_break", "results/foam/dam_break", {"nx": 160, "ny": 274})
    ds = sample_case("results/foam/dam_break", {"x": [0, 0.584, 146], "y": [0, 1.0, 250]})
    write_netcdf(ds, "results/foam/dam_break.nc")
    x_front = surge_front(ds)
    volume = water_volume("results/foam/dam_break")   # sum of alpha.water * V, over time
"""
from __future__ import annotations

import argparse
import json
import sys

from validation.foam.read import INTERPOLATIONS, sample_case, write_netcdf
from validation.foam.run import CASE_NAMES, FoamRunError, OpenFOAMNotFound, check_openfoam, run_case


def _value(text: str):
    """A --set value: int, then float, else the word itself."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _assignments(items: list[str]) -> dict:
    parameters = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SystemExit(f"--set takes key=value, got {item!r}")
        parameters[key.strip()] = _value(value.strip())
    return parameters


def _times(text: str):
    return text if text in ("all", "latest") else [float(t) for t in text.split(",")]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m validation.foam", description=__doc__.split("\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)

    run = commands.add_parser("run", help="copy a case from foam_cases/, set its parameters, run it")
    run.add_argument("case", choices=CASE_NAMES)
    run.add_argument("--out", required=True, help="work folder; becomes the case (replaced if a previous run)")
    run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                     help="a system/caseParameters entry, e.g. nx=160 (repeat)")
    run.add_argument("--parallel", type=int, default=1, help="MPI ranks for the solver (default 1)")

    sample = commands.add_parser("sample", help="sample a finished run on a grid and write netCDF")
    sample.add_argument("case_dir")
    sample.add_argument("--grid", required=True, help='JSON grid spec, {"x": [lo, hi, n], "y": [...], ...}')
    sample.add_argument("--out", required=True, help="netCDF file to write")
    sample.add_argument("--time", default="all", help="all (default), latest, or t1,t2,... in seconds")
    sample.add_argument("--interpolation", default="cellPoint", choices=INTERPOLATIONS)

    args = parser.parse_args(argv)
    try:
        check_openfoam()
        if args.command == "run":
            record = run_case(args.case, args.out, _assignments(args.set), parallel=args.parallel)
            print(json.dumps(record, indent=2))
        else:
            ds = sample_case(args.case_dir, json.loads(args.grid), times=_times(args.time),
                             interpolation=args.interpolation)
            print(write_netcdf(ds, args.out))
    except (OpenFOAMNotFound, FoamRunError, ValueError) as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    return 0

