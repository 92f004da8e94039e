"""Time statistics on a grid while a run goes (eq. (18) + streaming moments).

A scene with a ``statistics`` section::

    statistics:
      grid: {x: [lo, hi, n], y: [lo, hi, n], z: [lo, hi, n]}   # sph.grid spec
      start: 2.0          # s, skip the spin-up
      interval: 0.01      # s between samples
      normalisation: shepard   # none (18 as printed) | shepard | linear

makes the run interpolate the particles onto the grid every ``interval``
from ``start`` on (``sph.interpolation``) and feed the fields to
``sph.statistics.StreamingStatistics``: means, RMS and <u'v'> (and the w
pairs in 3D) without keeping the snapshots.  ``DIR/statistics.nc`` is
rewritten at every snapshot (same names and units as the workflow's
gridded statistics), with its accumulator in ``DIR/statistics_state.npz``
so that ``--resume`` continues the same averages.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import xarray as xr

from .callbacks import schedule
from .grid import grid_coords, grid_points
from .interpolation import interpolate_to_points
from .statistics import StreamingStatistics

UNITS = {"u": "m s-1", "v": "m s-1", "w": "m s-1", "p": "Pa", "rho": "kg m-3", "alpha_water": "1"}


class RunStatistics:
    """The in-run accumulator of one scene."""

    def __init__(self, settings: dict, dim: int, h: float, periodic: dict, kernel_name: str = "cubic_spline"):
        self.settings = settings
        self.coords = grid_coords(settings["grid"])
        if len(self.coords) != dim:
            raise ValueError(f"statistics.grid has {len(self.coords)} axes; the scene is {dim}D")
        self.points = grid_points(settings["grid"])
        self.shape = tuple(len(c) for c in self.coords.values())
        self.h = h
        self.periodic = periodic
        self.kernel_name = kernel_name     # the run's particles.kernel: (18) sums with it
        self.velocity = ["u", "v", "w"][:dim]
        self.names = self.velocity + ["p", "rho", "alpha_water"]
        pairs = [("u", "v")] + ([("u", "w"), ("v", "w")] if dim == 3 else [])
        self.stats = StreamingStatistics(self.names, self.shape, pairs, settings["start"], settings["interval"])

    def sample_times(self, t_end: float) -> np.ndarray:
        # decimal multiples, as the output times: a time both name is landed on once
        return schedule(self.settings["interval"], t_end, start=self.settings["start"], first=0)

    def sample(self, sim, time: float) -> None:
        pos = np.stack([c for c in (sim.x, sim.y, sim.z) if c is not None], axis=1)
        fields = sim.fields()
        values = np.stack([fields[n] for n in self.velocity + ["p", "rho"]], axis=1)
        water = (sim.phase == 0).astype(float)
        out, _, alpha = interpolate_to_points(self.points, pos, sim.mass, sim.rho, values, self.h, water=water,
                                              normalisation=self.settings["normalisation"],
                                              periodic=self.periodic, kernel_name=self.kernel_name)
        gridded = {n: out[:, k].reshape(self.shape) for k, n in enumerate(self.velocity + ["p", "rho"])}
        gridded["alpha_water"] = alpha.reshape(self.shape)
        self.stats.update(gridded, time)

    def write(self, out_dir: Path) -> None:
        dims = tuple(self.coords)
        data = {}
        for name, values in self.stats.results().items():
            base = name.rsplit("_", 1)[0]
            if name.endswith("_rms"):
                attrs = {"units": UNITS[base], "long_name": f"RMS fluctuation of {base}"}
            elif base in UNITS:
                attrs = {"units": UNITS[base], "long_name": f"time mean of {base}"}
            else:
                attrs = {"units": "m2 s-2", "long_name": f"mean product of fluctuations <{base[0]}'{base[1]}'>"}
            data[name] = (dims, values, attrs)
        coords = {a: (a, c, {"units": "m"}) for a, c in self.coords.items()}
        attrs = {"source": "SPH, in-run statistics of eq. (18) on the grid", "samples": self.stats.samples,
                 "sample_times": json.dumps(self.stats.times), "grid": json.dumps(self.settings["grid"]),
                 "normalisation": self.settings["normalisation"], "smoothing_length_m": self.h}
        _atomic(out_dir / "statistics.nc", lambda p: xr.Dataset(data, coords=coords, attrs=attrs).to_netcdf(p))
        _atomic(out_dir / "statistics_state.npz", lambda p: np.savez(p, **self.stats.state()))

    def load(self, out_dir: Path) -> None:
        path = out_dir / "statistics_state.npz"
        if path.exists():
            with np.load(path) as st:
                self.stats = StreamingStatistics.from_state(dict(st))


def _atomic(path: Path, write) -> None:
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    write(tmp)
    os.replace(tmp, path)
