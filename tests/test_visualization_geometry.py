"""The shapes the views draw: inflated outlines and the meshes made from polygons."""

import numpy as np
import pytest
import shapely

from drake_nav.scenario import Cylinder, Obstacle
from drake_nav.visualization.meshcat_geometry import flat_mesh, prism_mesh, ribbon_mesh
from drake_nav.visualization.outlines import inflated_outlines

SQUARE = Obstacle(polygon=[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
L_SHAPE = shapely.Polygon([[0, 0], [4, 0], [4, 1], [1, 1], [1, 4], [0, 4]])


def triangle_areas(vertices, faces):
    a, b, c = (vertices.T[faces[k], :2] for k in range(3))
    u, v = b - a, c - a
    return 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])


@pytest.mark.parametrize("obstacle", [
    SQUARE, Obstacle(cylinder=Cylinder(center=[2.0, -1.0], radius=0.3))],
    ids=["polygon", "cylinder"])
def test_inflation_is_a_tight_outer_approximation(obstacle):
    radius = 0.6
    (outline,) = inflated_outlines([obstacle], radius)
    exact = obstacle.shape() if obstacle.polygon else shapely.Point(
        obstacle.cylinder.center).buffer(obstacle.cylinder.radius, 4096)
    # Every point of the outline's boundary is at least `radius` from the obstacle...
    boundary = outline.exterior.segmentize(0.01)
    distances = shapely.distance(exact, shapely.points(np.asarray(boundary.coords)))
    assert distances.min() >= radius - 1e-9
    # ...and the outline is hardly larger than the exact Minkowski sum.
    assert outline.area == pytest.approx(exact.buffer(radius, 4096).area, rel=0.01)


def test_obstacles_that_touch_after_inflation_merge():
    near = Obstacle(polygon=[[1.5, 0.0], [2.5, 0.0], [2.5, 1.0], [1.5, 1.0]])  # 0.5 m apart
    far = Obstacle(polygon=[[5.0, 0.0], [6.0, 0.0], [6.0, 1.0], [5.0, 1.0]])
    assert len(inflated_outlines([SQUARE, near, far], 0.3)) == 2
    assert len(inflated_outlines([SQUARE, near, far], 0.2)) == 3
    assert inflated_outlines([], 0.6) == []


def test_prism_of_a_non_convex_polygon():
    vertices, faces = prism_mesh(L_SHAPE, 0.3)
    assert vertices.shape[0] == 3 and faces.shape[0] == 3 and faces.dtype == np.int32
    top = np.all(vertices[2, faces] == 0.3, axis=0)
    assert triangle_areas(vertices, faces[:, top]).sum() == pytest.approx(L_SHAPE.area)
    assert (~top).sum() == 2 * (len(L_SHAPE.exterior.coords) - 1)  # two per side wall


def test_flat_mesh_respects_holes():
    ring = shapely.Polygon([[0, 0], [3, 0], [3, 3], [0, 3]], [[[1, 1], [2, 1], [2, 2], [1, 2]]])
    vertices, faces = flat_mesh(ring, 0.01)
    assert triangle_areas(vertices, faces).sum() == pytest.approx(8.0)
    assert np.all(vertices[2] == 0.01)


def test_ribbon_has_constant_width_along_a_turn():
    points = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    vertices, faces = ribbon_mesh(points, 0.1, 0.2)
    left, right = vertices[:2, 0::2].T, vertices[:2, 1::2].T
    assert np.linalg.norm(left - right, axis=1) == pytest.approx([0.1, 0.1, 0.1])
    assert (left + right) / 2 == pytest.approx(points)  # centred on the polyline
    assert faces.shape == (3, 4)
