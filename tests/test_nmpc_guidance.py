"""The NMPC's guidance round an obstacle its planner did not plan round."""

import numpy as np

from drake_nav.nmpc.guidance import Guidance, along
from drake_nav.planning import Path
from drake_nav.scenario import Bounds, Cylinder, Obstacle

BOUNDS = Bounds(min=[-10.0, -10.0], max=[10.0, 10.0])
BUCKET = Obstacle(cylinder=Cylinder(center=[3.0, 0.0], radius=0.3), modelled=False)
POST = Obstacle(cylinder=Cylinder(center=[3.0, 0.0], radius=0.3))
PATH = Path(np.array([[0.0, 0.0], [3.0, 0.2], [8.0, 0.0]]))


def _guidance(obstacles):
    return Guidance(obstacles, BOUNDS, 0.6, 0.665, 0.02, 2.25)


def test_a_clear_way_keeps_the_local_goal():
    goal = _guidance([BUCKET]).target([0.0, 3.0, 0.0], [8.0, 3.0, 0.0], PATH)
    np.testing.assert_array_equal(goal, [8.0, 3.0])
    # A modelled obstacle in the way: the planner planned round it, nothing changes.
    np.testing.assert_array_equal(_guidance([POST]).target([0.0, 0.0, 0.0], [3.0, 0.2, 0.0],
                                                           PATH), [3.0, 0.2])


def test_an_unplanned_obstacle_in_the_way_is_gone_round():
    guidance = _guidance([BUCKET])
    # The waypoint lies inside the bucket's clearance: head along a path round it.
    target = guidance.target([0.0, 0.0, 0.0], [3.0, 0.2, 0.0], PATH)
    assert abs(target[1]) > 0.3  # off the straight line through the bucket
    assert not guidance.in_the_way([0.0, 0.0], target)


def test_along():
    np.testing.assert_allclose(along([[0, 0], [1, 0], [1, 2]], 2.0), [1.0, 1.0])
    np.testing.assert_allclose(along([[0, 0], [1, 0]], 5.0), [1.0, 0.0])
