"""VESHP equals a brute-force full visibility graph + Dijkstra (docs/design.md), on random maps."""

import numpy as np
import pytest

from drake_nav.bench.maps import random_convex_polygons, random_queries, random_rectangles
from drake_nav.planning import NoPathError, VeshpPlanner
from planning_helpers import (
    assert_clear_of,
    assert_same_length,
    brute_force,
    brute_force_length,
)

SIZE = 20.0
MAPS = {
    "convex": lambda seed: random_convex_polygons(18, seed, SIZE),
    "rotated_rectangles": lambda seed: random_rectangles(18, seed, SIZE),
    "touching": lambda seed: random_rectangles(18, seed, SIZE, touching=True),
}


def _plan_length(planner, start, goal):
    try:
        path = planner.plan(start, goal)
    except NoPathError:
        return float("inf"), None
    return path.length, path


@pytest.mark.parametrize("radius", [0.0, 0.35])
@pytest.mark.parametrize("kind", sorted(MAPS))
@pytest.mark.parametrize("seed", [0, 1])
def test_random_maps_equal_the_brute_force(kind, seed, radius):
    obstacles = MAPS[kind](seed)
    planner = VeshpPlanner.build(obstacles, [0, 0], [SIZE, SIZE], radius)
    reference = brute_force(planner)
    for start, goal in random_queries(12, seed + 50, obstacles, SIZE, clearance=radius + 0.05):
        length, path = _plan_length(planner, start, goal)
        assert_same_length(length, brute_force_length(reference, planner, start, goal))
        if path is not None:
            assert np.array_equal(path.waypoints[0], start)
            assert np.array_equal(path.waypoints[-1], goal)
            assert_clear_of(path, obstacles, [0, 0], [SIZE, SIZE], radius)


@pytest.mark.parametrize("radius", [0.0, 0.35])
def test_goals_exactly_on_corners(radius):
    """Goals (and starts) on the corners of the inflated obstacles — the corners of the
    polygons themselves for a point robot — where extremitypathfinder 2.7.2 returns a
    longer path."""
    obstacles = random_convex_polygons(12, 7, SIZE)
    planner = VeshpPlanner.build(obstacles, [0, 0], [SIZE, SIZE], radius)
    reference = brute_force(planner)
    corners = np.concatenate([np.asarray(o.exterior.coords)[:-1] for o in planner.obstacles])
    inside = np.all((corners > radius) & (corners < SIZE - radius), axis=1)
    corners = corners[inside][::5][:12]
    starts = random_queries(len(corners), 8, obstacles, SIZE, clearance=radius + 0.05)[:, 0]
    for start, corner in zip(starts, corners):
        for a, b in ((start, corner), (corner, start), (corner, corners[0])):
            length, path = _plan_length(planner, a, b)
            assert_same_length(length, brute_force_length(reference, planner, a, b))
            assert_clear_of(path, obstacles, [0, 0], [SIZE, SIZE], radius)


def test_goal_on_a_corner_of_a_square():
    """The hand-made case: goal on the far corner of a square in the way."""
    square = [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]
    planner = VeshpPlanner.build([square], [0, 0], [10, 10])
    path = planner.plan([5.0, 2.0], [5.0, 8.0])
    assert path.length == pytest.approx(2 * np.hypot(1, 2) + 2, rel=1e-12)
    corner = planner.plan([2.0, 5.0], [6.0, 6.0])  # around (4, 6), then along the edge
    assert corner.length == pytest.approx(np.hypot(2, 1) + 2, rel=1e-12)
    assert np.allclose(corner.waypoints, [[2, 5], [4, 6], [6, 6]])


@pytest.mark.parametrize("shift", [1.0e4, 5.6e6])
def test_far_coordinates_give_the_same_answers(shift):
    """UTM-like coordinates (pyvisgraph 0.2.1 crosses obstacles above 10 000)."""
    obstacles = random_rectangles(15, 3, SIZE)
    queries = random_queries(10, 4, obstacles, SIZE, clearance=0.4)
    near = VeshpPlanner.build(obstacles, [0, 0], [SIZE, SIZE], 0.3)
    far = VeshpPlanner.build([o + shift for o in obstacles], [shift, shift],
                             [shift + SIZE, shift + SIZE], 0.3)
    for start, goal in queries:
        expected = near.plan(start, goal).length
        path = far.plan(start + shift, goal + shift)
        assert path.length == pytest.approx(expected, rel=1e-9)
        local = type(path)(path.waypoints - shift)
        assert_clear_of(local, obstacles, [0, 0], [SIZE, SIZE], 0.3, tol=1e-5)


def test_overlapping_obstacles_are_never_crossed():
    """pyvisgraph 0.2.1 crosses obstacles that overlap; here they are merged."""
    cross = [[[2, 4.5], [8, 4.5], [8, 5.5], [2, 5.5]], [[4.5, 2], [5.5, 2], [5.5, 8], [4.5, 8]],
             [[3, 3], [7, 7], [6.5, 7.5], [2.5, 3.5]]]
    planner = VeshpPlanner.build(cross, [0, 0], [10, 10], 0.2)
    reference = brute_force(planner)
    for start, goal in [([2, 8], [8, 2]), ([1, 5], [9, 5]), ([2, 2], [8, 8]), ([3.5, 7], [7, 3.5])]:
        path = planner.plan(start, goal)
        assert_same_length(path.length, brute_force_length(reference, planner, start, goal))
        assert_clear_of(path, cross, [0, 0], [10, 10], 0.2)


def test_shapely_polygons_are_accepted():
    import shapely

    square = [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]
    a = VeshpPlanner.build([shapely.Polygon(square)], [0, 0], [10, 10], 0.2)
    b = VeshpPlanner.build([np.array(square)], [0, 0], [10, 10], 0.2)
    assert a.plan([5, 2], [5, 8]) == b.plan([5, 2], [5, 8])


def test_start_equal_to_goal():
    planner = VeshpPlanner.build([[[1, 1], [2, 1], [2, 2]]], [0, 0], [5, 5])
    path = planner.plan([3.0, 3.0], [3.0, 3.0])
    assert path.length == 0.0 and len(path.waypoints) == 2
