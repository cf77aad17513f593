"""Bad input raises a typed PlanningError naming the point and the obstacle (docs/design.md),
including the cases where peer planners fail silently."""

import numpy as np
import pytest

from drake_nav.errors import InputError
from drake_nav.planning import (
    InsideObstacleError,
    InvalidGeometryError,
    InvalidQueryError,
    NoPathError,
    OutsideWorkspaceError,
    PlanningError,
    VeshpPlanner,
)
from drake_nav.scenario import Cylinder, Obstacle, load_scenario

SQUARE = [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]


@pytest.fixture(scope="module")
def site():
    return VeshpPlanner.from_scenario(load_scenario("construction_site"))


@pytest.mark.parametrize("point", [[1.0], [1.0, 2.0, 3.0], "ab", None, [np.nan, 0.0],
                                   [0.0, np.inf], [[0.0, 1.0]]])
def test_malformed_points(site, point):
    with pytest.raises(InvalidQueryError, match="start"):
        site.plan(point, [7.0, -2.0])


def test_start_inside_an_obstacle_names_it(site):
    """extremitypathfinder 2.7.2 and pyvisgraph 0.2.1 both accept this start."""
    with pytest.raises(InsideObstacleError, match=r"start: \[1\.0, -5\.0\] is inside obstacle "
                                                  r"container"):
        site.plan([1.0, -5.0], [7.0, -2.0])


def test_goal_in_the_inflation_margin_names_the_obstacle(site):
    # 0.3 m from the scaffold wall: free for a point, not for the 0.6 m robot.
    with pytest.raises(InsideObstacleError, match=r"goal: .*scaffold_wall.*0\.6 m"):
        site.plan([-8.0, -6.0], [3.2, 5.0])


def test_goal_outside_the_workspace(site):
    message = r"goal: \[9\.8, 0\.0\] is outside the workspace \[-9\.4, -9\.4\]\.\.\[9\.4, 9\.4\]"
    with pytest.raises(OutsideWorkspaceError, match=message):
        site.plan([-8.0, -6.0], [9.8, 0.0])


def test_unreachable_goal_names_the_enclosing_obstacles():
    walls = [[[2, 2], [8, 2], [8, 3], [2, 3]], [[2, 7], [8, 7], [8, 8], [2, 8]],
             [[2, 3], [3, 3], [3, 7], [2, 7]], [[7, 3], [8, 3], [8, 7], [7, 7]]]
    obstacles = [Obstacle(polygon=w, name=f"wall_{k}") for k, w in enumerate(walls)]
    planner = VeshpPlanner.from_obstacles(obstacles, [0, 0], [10, 10], 0.2)
    with pytest.raises(NoPathError, match=r"no admissible path from start \[1\.0, 1\.0\] to "
                                          r"goal \[5\.0, 5\.0\].*wall_0, wall_1, wall_2, wall_3"):
        planner.plan([1.0, 1.0], [5.0, 5.0])
    assert planner.plan([4.0, 4.0], [6.0, 6.0]).length == pytest.approx(np.hypot(2, 2))


@pytest.mark.parametrize("obstacle, message", [
    (Obstacle(polygon=[[0, 0], [2, 2], [2, 0], [0, 2]], name="bowtie"), "bowtie: .*not simple"),
    (Obstacle(polygon=[[0, 0], [1, 1]]), r"obstacles\[0\]: .*at least 3 distinct"),
    (Obstacle(polygon=[[0, 0], [1, 1], [2, 2]]), "no area"),
    (Obstacle(polygon=[[0, 0], [1, np.nan], [2, 0]]), "must be finite"),
    (Obstacle(cylinder=Cylinder(center=[1, 1], radius=-0.3)), "radius must be positive"),
    (Obstacle(polygon=[[0, 0], [1, "a"], [2, 0]]), "must be numbers"),
])
def test_invalid_geometry(obstacle, message):
    with pytest.raises(InvalidGeometryError, match=message):
        VeshpPlanner.from_obstacles([obstacle], [-5, -5], [5, 5])


@pytest.mark.parametrize("bounds, radius, message", [
    (([0, 0], [-1, 5]), 0.0, "must be below"),
    (([0, 0], [1, 5]), 0.6, "narrower than the robot"),
    (([0, np.nan], [1, 5]), 0.0, "must be finite"),
    (([0, 0], [10, 10]), -1.0, "not negative"),
])
def test_invalid_workspace(bounds, radius, message):
    with pytest.raises(InvalidGeometryError, match=message):
        VeshpPlanner.from_obstacles([SQUARE], *bounds, radius)


def test_every_error_is_an_input_error():
    for error in (InvalidGeometryError, InvalidQueryError, OutsideWorkspaceError,
                  InsideObstacleError, NoPathError):
        assert issubclass(error, PlanningError) and issubclass(error, InputError)


def test_snap_joins_a_start_in_the_margin_to_the_free_space():
    planner = VeshpPlanner.from_obstacles([SQUARE], [0, 0], [10, 10], 0.5)
    with pytest.raises(InsideObstacleError):
        planner.plan([3.6, 5.0], [1.0, 5.0])
    path = planner.with_snap(0.2).plan([3.6, 5.0], [1.0, 5.0])
    assert np.allclose(path.waypoints, [[3.6, 5.0], [3.5, 5.0], [1.0, 5.0]])
    with pytest.raises(InsideObstacleError):  # deeper than the snap distance
        planner.with_snap(0.2).plan([4.2, 5.0], [1.0, 5.0])
