"""Property test of the dynamic layer (hypothesis): on random maps with 1-5 random
added disks and convex polygons, ``with_obstacles(...).plan`` answers exactly as a
from-scratch build on the union map: the same length (1e-9 relative) or the same
typed error."""

import numpy as np
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from drake_nav.bench.maps import random_convex_polygons
from drake_nav.planning import VeshpPlanner
from drake_nav.scenario import Cylinder, Obstacle
from test_planning_replan import SIZE, assert_same_outcome, outcome

coordinate = st.floats(0.5, SIZE - 0.5, allow_nan=False)


@st.composite
def detection(draw):
    center = [draw(coordinate), draw(coordinate)]
    size = draw(st.floats(0.1, 1.5))
    if draw(st.booleans()):
        return Obstacle(cylinder=Cylinder(center, size / 2))
    offsets = draw(st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)),
                            min_size=3, max_size=6))
    hull = shapely.MultiPoint(np.asarray(center) + size / 2 * np.asarray(offsets)).convex_hull
    if hull.geom_type != "Polygon" or hull.area < 1e-3:
        return Obstacle(cylinder=Cylinder(center, size / 2))
    return hull


@settings(max_examples=20, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(seed=st.integers(0, 50), count=st.integers(4, 14), radius=st.sampled_from([0.0, 0.3]),
       detections=st.lists(detection(), min_size=1, max_size=5),
       queries=st.lists(st.tuples(coordinate, coordinate, coordinate, coordinate),
                        min_size=1, max_size=4))
def test_with_obstacles_answers_as_a_rebuild(seed, count, radius, detections, queries):
    obstacles = random_convex_polygons(count, seed, SIZE)
    base = VeshpPlanner.build(obstacles, [0, 0], [SIZE, SIZE], radius)
    dynamic = base.with_obstacles(detections)
    rebuilt = VeshpPlanner.build(obstacles + detections, [0, 0], [SIZE, SIZE], radius)
    for x0, y0, x1, y1 in queries:
        got, _ = outcome(dynamic, [x0, y0], [x1, y1])
        expected, _ = outcome(rebuilt, [x0, y0], [x1, y1])
        assert_same_outcome(got, expected)
