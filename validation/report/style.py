"""One palette for every figure and page of the report.

Colours: one per solver (SPH blue, OpenFOAM orange) and one per phase (water,
air), everywhere: benchmark figures, the studies, the animation. Resolutions of
one solver are shades of its colour (``shade``); the reference (theory,
experiment) is black; published methods and variants take ``OTHER``.

The words (a metric's label, what each kind is scored against, the solvers'
names) are ``validation.vocabulary``'s: the summary writes them too.
"""
from __future__ import annotations

import matplotlib.colors as mcolors

SOLVER_COLOUR = {"sph": "#1f77b4", "foam": "#ff7f0e"}  # SPH blue, OpenFOAM orange
PHASE_COLOUR = {"water": "#1f5f99", "air": "#b8b8b8"}  # SPH particles by phase; speed maps use viridis
SPEED_CMAP = "viridis"
REFERENCE_COLOUR = "k"  # theory, experiment
BAND_COLOUR = "0.88"  # the reference's own spread
PASS_BAND = "#d9f2d9"  # the region of a figure that passes the threshold
# published methods and solver variants: no solver colour among them
OTHER = ("tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray")
GEOMETRY_COLOUR = "0.2"  # walls, obstacles, steps


def shade(solver: str, i: int, n: int) -> tuple:
    """The solver's colour for resolution i of n: the finest (i = n - 1) full, coarser ones lighter."""
    base = mcolors.to_rgb(SOLVER_COLOUR.get(solver, "0.3"))
    if n <= 1:
        return base
    f = 0.55 * (n - 1 - i) / (n - 1)  # 0 for the finest, up to 0.55 towards white
    return tuple(c + (1 - c) * f for c in base)


def res_colour(solver: str, res: str, n: int) -> tuple:
    """``shade`` for a resolution label r0, r1, ...; a variant (v_...) gets OTHER's first colour."""
    if not res.startswith("r"):
        return mcolors.to_rgb(OTHER[0])
    return shade(solver, int(res[1:]), n)


def label_colour(label: str, i: int = 0, n: int = 1, variant: int = 0) -> tuple:
    """A curve's colour from its label: OpenFOAM / VOF orange, SPH blue (shade i of n), a variant of
    the SPH scene (``variant`` > 0: the second, third ... SPH group) one of OTHER."""
    if label.startswith(("VOF", "OpenFOAM", "foam")):
        return shade("foam", i, n)
    if variant > 0:
        return mcolors.to_rgb(OTHER[(variant - 1) % len(OTHER)])
    return shade("sph", i, n)
