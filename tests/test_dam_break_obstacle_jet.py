"""The jet measures of validation/benchmarks/dam_break_obstacle_jet.py on shapes whose answers are known."""
import numpy as np
import xarray as xr

from validation.benchmarks import dam_break_obstacle_jet as J

CX, CY = J.CORNER


def test_a_jet_leaving_straight_up_reads_90_degrees_and_one_along_the_top_0():
    s = np.linspace(0.0, 0.1, 51)
    up = np.c_[CX + 0.0 * s, CY + s]
    along = np.c_[CX + s, CY + 0.001 + 0.0 * s]
    assert abs(J.underside_angle(up) - 90.0) < 1e-9
    assert J.underside_angle(along) < 3.0
    assert abs(J.angle_from_corner(CX + 0.1, CY + 0.1) - 45.0) < 1e-9


def test_the_underside_is_the_lowest_of_the_points_leaving_the_corner():
    """Water surface points at 40 and 70 degrees from the corner: the underside is 40."""
    r = np.linspace(0.0, 0.06, 31)
    pts = np.r_[np.c_[CX + r * np.cos(np.radians(40)), CY + r * np.sin(np.radians(40))],
                np.c_[CX + r * np.cos(np.radians(70)), CY + r * np.sin(np.radians(70))]]
    assert abs(J.underside_angle(pts) - 40.0) < 1e-6


def test_the_tip_is_the_highest_water_in_the_jet_region_and_no_lone_droplet():
    r0 = 0.005
    sheet = np.array([[0.30 + r0 * i, 0.05 + r0 * j] for i in range(3) for j in range(20)])
    droplet = np.array([[0.35, 0.40]])
    column = np.array([[0.05, 0.25]])          # upstream of the jet region: not the tip
    p = np.r_[sheet, droplet, column]
    x, y = J.particle_tip(p[:, 0], p[:, 1], r0)
    assert np.isclose(y, sheet[:, 1].max()) and x >= J.X_JET
    assert J.contour_tip(np.r_[sheet, column])[1] == sheet[:, 1].max()


def test_the_jet_centroid_is_the_middle_of_the_water_above_the_cut():
    x = np.linspace(0.0, 0.584, 147)
    y = np.linspace(0.0, 0.584, 147)
    X, Y = np.meshgrid(x, y, indexing="ij")
    block = (X > 0.35) & (X < 0.45) & (Y > 0.15) & (Y < 0.25)
    low = (Y < 0.05)                             # water below the cut does not count
    a = xr.DataArray((block | low).astype(float), coords={"x": x, "y": y}, dims=("x", "y"))
    cx, cy, volume = J.jet_centroid(a)
    assert abs(cx - 0.40) < 0.005 and abs(cy - 0.20) < 0.005
    assert abs(volume - 0.01) < 0.001
