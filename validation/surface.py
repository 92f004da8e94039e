"""Free surfaces and surge fronts from gridded fields (SPH or VOF alike).

The free surface is the 0.5 level of the water volume fraction
(``alpha_water``): in OpenFOAM that is the VOF interface; for SPH in single
phase the unnormalised interpolated indicator falls to 0.5 at the surface;
with air particles it is the density-midpoint surface of the paper when
``alpha_water`` is replaced by (rho - rho_air)/(rho_water - rho_air)
(:func:`density_fraction`).  Everything here works on 2D (x, y) slices.
"""
from __future__ import annotations

import contourpy
import numpy as np
import xarray as xr


def density_fraction(rho: xr.DataArray, rho_water: float, rho_air: float) -> xr.DataArray:
    """(rho - rho_air)/(rho_water - rho_air): its 0.5 level is the density midpoint."""
    return ((rho - rho_air) / (rho_water - rho_air)).clip(0.0, 1.0)


def contour(alpha: xr.DataArray, level: float = 0.5) -> np.ndarray:
    """Points (n, 2) in (x, y) of the ``level`` iso-line of a 2D field on (x, y)."""
    a = alpha.transpose("x", "y")
    gen = contourpy.contour_generator(a["x"].values, a["y"].values, np.nan_to_num(a.values.T, nan=0.0))
    lines = gen.lines(level)
    if not lines:
        return np.zeros((0, 2))
    return np.concatenate(lines, axis=0)


def front_position(alpha: xr.DataArray, level: float = 0.5, rows: int = 1) -> xr.DataArray:
    """Largest x where alpha >= level in the lowest ``rows`` grid rows (per time)."""
    low = alpha.isel(y=slice(0, rows)).max("y")
    wet = low >= level
    x = xr.broadcast(alpha["x"], low)[0]
    return x.where(wet).max("x")


def column_height(alpha: xr.DataArray, level: float = 0.5, columns: int = 1) -> xr.DataArray:
    """Largest y where alpha >= level in the first ``columns`` grid columns (per time)."""
    col = alpha.isel(x=slice(0, columns)).max("x")
    y = xr.broadcast(alpha["y"], col)[0]
    return y.where(col >= level).max("y")


def water_volume(alpha: xr.DataArray) -> xr.DataArray:
    """Integral of alpha over the grid (m^d per unit span in 2D)."""
    cell = 1.0
    for a in ("x", "y", "z"):
        if a in alpha.dims:
            c = alpha[a].values
            cell *= float(c[1] - c[0]) if len(c) > 1 else 1.0
    space = [d for d in alpha.dims if d in ("x", "y", "z")]
    return alpha.sum(space) * cell
