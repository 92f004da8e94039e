"""Wall geometry: distances, normals and the inside-a-wall test."""
import numpy as np

from sph import walls


def geometry(points, wall_list, h=0.01):
    segs, planes, boxes = walls.pack(wall_list, 2)
    x = np.ascontiguousarray(points[:, 0])
    y = np.ascontiguousarray(points[:, 1])
    out = [np.zeros(len(x)) for _ in range(7)]
    walls.geometry(x, y, None, segs, planes, boxes, h, walls.support_table(2),
                   out[0], out[1], out[2], None, out[4], out[5], None, out[6])
    return out[0], out[1], out[2], out[6]        # rn, nx, ny, signed


def test_tank_polyline_distances_and_normals():
    tank = [{"type": "polyline", "points": [[0, 1], [0, 0], [1, 0], [1, 1]]}]
    rn, nx, ny, signed = geometry(np.array([[0.5, 0.1], [0.05, 0.5], [0.5, -0.02]]), tank)
    assert np.allclose(rn, [0.1, 0.05, 0.02])
    assert np.allclose(np.c_[nx, ny][:2], [[0, 1], [1, 0]])
    assert signed[0] > 0 and signed[1] > 0 and signed[2] < 0     # below the floor: inside the wall


def test_inside_an_obstacle_on_the_floor_is_inside_even_near_the_floor():
    """A point inside a box standing on the floor is nearer the floor than the box's faces."""
    scene_walls = [{"type": "polyline", "points": [[0, 1], [0, 0], [1, 0], [1, 1]]},
                   {"type": "box", "lo": [0.4, -0.1], "hi": [0.5, 0.2]}]
    rn, nx, ny, signed = geometry(np.array([[0.45, 0.01], [0.6, 0.01], [0.45, 0.25]]), scene_walls)
    assert signed[0] < 0                                          # in the box, 0.01 above the floor
    assert signed[1] > 0 and np.isclose(rn[1], 0.01)              # fluid beside it: the floor is nearest
    assert signed[2] > 0 and np.isclose(rn[2], 0.05) and np.isclose(ny[2], 1.0)
