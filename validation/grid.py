"""The shared sampling grid: defined in ``sph.grid`` (the solver's in-run
statistics use it too); re-exported here for the validation code."""
from sph.grid import AXES, axis_points, grid_coords, grid_points  # noqa: F401
