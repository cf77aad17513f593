"""Inflation is a conservative outer approximation of the Minkowski sum; obstacles
that touch after inflation leave no gap (docs/design.md)."""

import math

import numpy as np
import pytest
import shapely

from drake_nav.bench.maps import random_convex_polygons
from drake_nav.planning import NoPathError, VeshpPlanner
from drake_nav.planning.inflation import DEFAULT_ARC_STEP, inflate_obstacle
from drake_nav.scenario import Cylinder, Obstacle

NON_CONVEX = {
    "L": [[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]],
    "star": [[2 * math.cos(a) * (1 if k % 2 == 0 else 0.4),
              2 * math.sin(a) * (1 if k % 2 == 0 else 0.4)]
             for k, a in enumerate(np.linspace(0, 2 * math.pi, 10, endpoint=False))],
    "sliver": [[0, 0], [4, 0.2], [0, 0.4]],  # a 5.7° corner
}


def _assert_conservative(original: shapely.Polygon, inflated: shapely.Polygon, radius,
                         tight: bool = True):
    """original ⊕ disk(radius) ⊆ inflated ⟺ original ⊆ inflated and every boundary
    point of inflated is at least radius from original."""
    assert inflated.is_valid
    assert inflated.covers(original)
    assert shapely.distance(inflated.exterior, original) >= radius * (1 - 1e-12)
    if tight:  # ... and not much bigger: within radius / cos(step / 2) of the original.
        slack = radius / math.cos(DEFAULT_ARC_STEP / 2) - radius
        exact = original.buffer(radius, 64).exterior
        assert shapely.hausdorff_distance(inflated.exterior, exact) <= slack + 1e-3 * radius


@pytest.mark.parametrize("radius", [0.1, 0.6, 2.0])
def test_random_convex_polygons(radius):
    for vertices in random_convex_polygons(30, 11):
        inflated = inflate_obstacle(Obstacle(polygon=vertices.tolist()), radius, [0, 0])
        _assert_conservative(shapely.Polygon(vertices), inflated, radius)


@pytest.mark.parametrize("name", sorted(NON_CONVEX))
def test_non_convex_and_sharp_polygons(name):
    vertices = NON_CONVEX[name]
    inflated = inflate_obstacle(Obstacle(polygon=vertices), 0.5, [0, 0])
    _assert_conservative(shapely.Polygon(vertices), inflated, 0.5)


def test_cylinder_becomes_a_circumscribed_polygon():
    obstacle = Obstacle(cylinder=Cylinder(center=[3.0, -1.0], radius=0.4))
    inflated = inflate_obstacle(obstacle, 0.6, [0, 0])
    _assert_conservative(shapely.Point(3, -1).buffer(0.4, 256), inflated, 0.6, tight=False)
    assert len(inflated.exterior.coords) - 1 == 16
    # Its edges touch the circle of radius 1.0: the excess is only at the vertices.
    assert shapely.distance(shapely.Point(3, -1), inflated.exterior) == pytest.approx(1.0)


def test_local_frame_is_an_exact_translation():
    vertices = np.array([[5.6e6 + 1.25, 5.6e6 + 2.5], [5.6e6 + 3.0, 5.6e6 + 2.5],
                         [5.6e6 + 2.0, 5.6e6 + 4.0]])
    inflated = inflate_obstacle(Obstacle(polygon=vertices.tolist()), 0.3, [5.6e6, 5.6e6])
    reference = inflate_obstacle(Obstacle(polygon=(vertices - 5.6e6).tolist()), 0.3, [0, 0])
    assert shapely.equals_exact(inflated, reference, tolerance=0)


def test_obstacles_touching_after_inflation_leave_no_gap():
    """Two squares 2r apart (corner to corner, and side to side), and a square 2r from
    the wall: the robot exactly fits, and a zero-width gap is never a passage."""
    r = 0.5
    corner_to_corner = [[[2, 2], [4, 2], [4, 4], [2, 4]],
                        [[4 + 2 * r / math.sqrt(2) * 0, 4 + 2 * r], [6, 4 + 2 * r],
                         [6, 6 + 2 * r], [4, 6 + 2 * r]]]
    side_to_side = [[[2, 0], [4, 0], [4, 5], [2, 5]], [[2, 5 + 2 * r], [4, 5 + 2 * r],
                                                       [4, 10], [2, 10]]]
    to_wall = [[[2, 2 * r], [4, 2 * r], [4, 10], [2, 10]]]
    for obstacles in (side_to_side, to_wall):
        planner = VeshpPlanner.build(obstacles, [0, 0], [10, 10], r)
        with pytest.raises(NoPathError):
            planner.plan([1, 3], [6, 3])
    planner = VeshpPlanner.build(corner_to_corner, [0, 0], [10, 10], r)
    path = planner.plan([3.0, 5.5], [4.5, 4.5])  # the straight line runs through the contact
    assert path.length > np.hypot(1.5, 1.0) + 0.5
    assert len(planner.free_space.region.interiors) == 1  # one merged obstacle


def test_corner_to_corner_squares_for_a_point_robot():
    squares = [[[1, 1], [2, 1], [2, 2], [1, 2]], [[2, 2], [3, 2], [3, 3], [2, 3]]]
    planner = VeshpPlanner.build(squares, [0, 0], [4, 4])
    path = planner.plan([2.5, 1.5], [1.5, 2.5])
    assert path.length > math.sqrt(2) + 0.5  # around, not through the touching corners


def test_bounds_are_shrunk_by_the_radius():
    planner = VeshpPlanner.build([], [0, 0], [10, 4], 0.6)
    assert planner.plan([0.6, 0.6], [9.4, 3.4]).length == pytest.approx(math.hypot(8.8, 2.8))
    assert np.allclose(planner.free_space.lo + planner.free_space.origin, [0.6, 0.6])
