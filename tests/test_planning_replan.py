"""The dynamic layer (docs/perception.md): ``with_obstacles(...).plan`` equals a from-scratch
build on the map plus the added obstacles, and the brute force, on random maps."""

import numpy as np
import pytest
import shapely

from drake_nav.bench.maps import random_convex_polygons, random_queries, random_rectangles
from drake_nav.planning import (
    DynamicVeshpPlanner,
    FallbackPlanner,
    FreeStartPlanner,
    InsideObstacleError,
    NoPathError,
    PlanningError,
    StraightLinePlanner,
    VeshpPlanner,
    path_blocked,
)
from drake_nav.scenario import Cylinder, Obstacle
from planning_helpers import assert_clear_of, assert_same_length, brute_force, brute_force_length

SIZE = 20.0


def random_detections(rng, count, size=SIZE):
    """Disks (Obstacle cylinders) and convex polygons (shapely), 0.2-1.2 m."""
    detections = []
    for k in range(count):
        center = rng.uniform(1.5, size - 1.5, 2)
        if rng.random() < 0.5:
            detections.append(Obstacle(cylinder=Cylinder(center.tolist(),
                                                         float(rng.uniform(0.2, 0.6))),
                                       name=f"detection{k}"))
        else:
            points = center + rng.uniform(-0.6, 0.6, (6, 2))
            detections.append(shapely.MultiPoint(points).convex_hull)
    return detections


def outcome(planner, start, goal):
    """(length, path) or (error type, None)."""
    try:
        path = planner.plan(start, goal)
    except PlanningError as error:
        return (float("inf") if isinstance(error, NoPathError) else type(error)), None
    return path.length, path


def assert_same_outcome(a, b):
    if isinstance(a, type) or isinstance(b, type):
        assert a == b, (a, b)
    else:
        assert_same_length(a, b)


def check_against_rebuild(obstacles, detections, radius, queries, snap=0.0):
    base = VeshpPlanner.build(obstacles, [0, 0], [SIZE, SIZE], radius)
    dynamic = base.with_snap(snap).with_obstacles(detections) if snap else \
        base.with_obstacles(detections)
    rebuilt = VeshpPlanner.build(list(obstacles) + list(detections), [0, 0], [SIZE, SIZE],
                                 radius).with_snap(snap)
    reference = brute_force(rebuilt)
    found = 0
    for start, goal in queries:
        got, path = outcome(dynamic, start, goal)
        expected, _ = outcome(rebuilt, start, goal)
        assert_same_outcome(got, expected)
        if path is not None:
            found += 1
            assert np.array_equal(path.waypoints[0], start)
            assert np.array_equal(path.waypoints[-1], goal)
            if not snap:
                assert_same_length(got, brute_force_length(reference, rebuilt, start, goal))
                assert_clear_of(path, list(obstacles) + [_vertices(d) for d in detections],
                                [0, 0], [SIZE, SIZE], radius)
    return found


def _vertices(obstacle) -> np.ndarray:
    shape = obstacle.shape() if isinstance(obstacle, Obstacle) else obstacle
    return np.asarray(shape.exterior.coords)[:-1]


MAPS = {
    "convex": lambda seed: random_convex_polygons(18, seed, SIZE),
    "touching": lambda seed: random_rectangles(18, seed, SIZE, touching=True),
}


@pytest.mark.parametrize("radius", [0.0, 0.35])
@pytest.mark.parametrize("kind", sorted(MAPS))
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_added_obstacles_equal_a_rebuild_and_the_brute_force(kind, seed, radius):
    obstacles = MAPS[kind](seed)
    rng = np.random.default_rng(100 + seed)
    detections = random_detections(rng, 1 + seed % 5 + (radius > 0))
    queries = random_queries(12, seed + 50, obstacles, SIZE, clearance=radius + 0.05)
    assert check_against_rebuild(obstacles, detections, radius, queries) > 0


def test_detections_that_merge_with_modelled_obstacles():
    """Detections overlapping a modelled obstacle's corner, touching its edge, covering
    a static node, and overlapping each other."""
    square = np.array([[6.0, 6.0], [10.0, 6.0], [10.0, 10.0], [6.0, 10.0]])
    wall = np.array([[12.0, 2.0], [13.0, 2.0], [13.0, 16.0], [12.0, 16.0]])
    detections = [
        Obstacle(cylinder=Cylinder([10.0, 10.0], 0.5)),  # on a corner
        Obstacle(polygon=[[10.0, 7.0], [11.0, 7.0], [11.0, 8.0], [10.0, 8.0]]),  # on an edge
        shapely.Polygon([[13.0, 16.0], [14.0, 16.0], [14.0, 17.0]]),  # at the wall's corner
        Obstacle(cylinder=Cylinder([4.0, 14.0], 0.6)),
        Obstacle(cylinder=Cylinder([4.8, 14.3], 0.4)),  # overlaps the previous one
        Obstacle(polygon=[[15.0, 4.0], [16.0, 4.0], [16.0, 5.0], [15.0, 5.0]]),
        Obstacle(polygon=[[16.0, 5.0], [17.0, 5.0], [17.0, 6.0], [16.0, 6.0]]),  # a pinch
    ]
    queries = [([2.0, 2.0], [18.0, 18.0]), ([8.0, 3.0], [8.0, 13.0]), ([11.0, 4.0], [15.0, 17.0]),
               ([2.0, 14.0], [7.0, 14.0]), ([11.5, 9.0], [14.0, 9.0]), ([3, 18], [18, 3]),
               ([15.2, 5.8], [16.8, 4.2])]  # through the pinch (closed)
    for radius in (0.0, 0.3):
        assert check_against_rebuild([square, wall], detections, radius, queries) >= 4


@pytest.mark.parametrize("modelled", [[], [[[2.0, 2.0], [3.0, 2.0], [3.0, 3.0]]]])
def test_detections_touching_at_a_corner_leave_no_gap(modelled):
    """Two detections that touch at a corner, in the open: the pinch is closed."""
    base = VeshpPlanner.build(modelled, [0, 0], [SIZE, SIZE], 0.0)
    pinch = [Obstacle(polygon=[[15.0, 4.0], [16.0, 4.0], [16.0, 5.0], [15.0, 5.0]]),
             Obstacle(polygon=[[16.0, 5.0], [17.0, 5.0], [17.0, 6.0], [16.0, 6.0]])]
    rebuilt = VeshpPlanner.build(modelled + pinch, [0, 0], [SIZE, SIZE], 0.0)
    for planner in (base.with_obstacles(pinch), base.with_obstacles(pinch[:1])
                    .with_obstacles(pinch[1:]), rebuilt):
        path = planner.plan([15.2, 5.8], [16.8, 4.2])
        assert path.length > 2.5 and len(path.waypoints) > 2
        assert_same_length(path.length, rebuilt.plan([15.2, 5.8], [16.8, 4.2]).length)


def test_a_detection_that_closes_a_passage_leaves_no_path():
    walls = [np.array([[0.0, 9.0], [9.0, 9.0], [9.0, 10.0], [0.0, 10.0]]),
             np.array([[10.0, 9.0], [20.0, 9.0], [20.0, 10.0], [10.0, 10.0]])]
    base = VeshpPlanner.build(walls, [0, 0], [SIZE, SIZE], 0.2)
    assert base.plan([5, 5], [5, 15]).length > 10  # through the 1 m gap
    door = [Obstacle(cylinder=Cylinder([9.5, 9.5], 0.3))]
    for planner in (base.with_obstacles(door),
                    VeshpPlanner.build(walls + door, [0, 0], [SIZE, SIZE], 0.2)):
        with pytest.raises(NoPathError, match="separate free regions"):
            planner.plan([5, 5], [5, 15])


def test_a_start_inside_a_new_detection_raises_or_snaps():
    square = np.array([[8.0, 8.0], [12.0, 8.0], [12.0, 12.0], [8.0, 12.0]])
    base = VeshpPlanner.build([square], [0, 0], [SIZE, SIZE], 0.3)
    detection = Obstacle(cylinder=Cylinder([4.0, 4.0], 0.5), name="box")
    start, goal = [4.0, 4.6], [16.0, 16.0]  # 0.1 m from the disk: inside its 0.3 margin
    with pytest.raises(InsideObstacleError, match="inside obstacle box") as error:
        base.with_obstacles([detection]).plan(start, goal)
    assert error.value.field == "start"
    with pytest.raises(InsideObstacleError):  # beyond the snap
        base.with_snap(0.1).with_obstacles([detection]).plan(start, goal)
    snapped = base.with_snap(0.3).with_obstacles([detection])
    path = snapped.plan(start, goal)
    rebuilt = VeshpPlanner.build([square, detection], [0, 0], [SIZE, SIZE], 0.3).with_snap(0.3)
    assert_same_length(path.length, rebuilt.plan(start, goal).length)
    assert np.array_equal(path.waypoints[0], start)
    joined = path.waypoints[1]  # the nearest free point, out of the margin
    assert 0.19 < np.hypot(*(joined - start)) <= 0.3
    assert snapped.with_snap(0.0).snap == 0.0 and snapped.snap == 0.3


def test_with_obstacles_chains_and_shares_the_static_part():
    obstacles = random_convex_polygons(15, 4, SIZE)
    base = VeshpPlanner.build(obstacles, [0, 0], [SIZE, SIZE], 0.2)
    rng = np.random.default_rng(4)
    first, second = random_detections(rng, 2), random_detections(rng, 2)
    middle = base.with_obstacles(first)
    chained = middle.with_obstacles(second)
    once = base.with_obstacles(first + second)
    assert isinstance(chained, DynamicVeshpPlanner)
    # The chained layer reuses the inflated polygons of the obstacles it already had,
    # which are those a layer built at once inflates.
    n, k = len(base.free_space.inflated), len(first)
    assert all(a is b for a, b in zip(chained.free_space.inflated[n:n + k],
                                      middle.free_space.inflated[n:]))
    assert all(a.equals_exact(b, 0) for a, b in zip(chained.free_space.inflated,
                                                    once.free_space.inflated))
    assert chained.base is base and chained.layer.space is not base.free_space
    assert base.with_obstacles([]) is base and chained.with_obstacles([]) is chained
    before = [outcome(base, s, g)[0] for s, g in random_queries(10, 5, obstacles, SIZE, 0.3)]
    for (start, goal), static in zip(random_queries(10, 5, obstacles, SIZE, 0.3), before):
        assert_same_outcome(outcome(chained, start, goal)[0], outcome(once, start, goal)[0])
        assert_same_outcome(outcome(base, start, goal)[0], static)  # base unchanged
    assert len(chained.obstacles) >= 1 and chained.radius == base.radius


def test_the_wrappers_propagate_to_every_clearance():
    obstacles = random_convex_polygons(15, 6, SIZE)
    made = []

    def make(c):
        strict = VeshpPlanner.build(obstacles, [0, 0], [SIZE, SIZE], 0.2 + c)
        made.append(c)
        return strict.with_snap(c) if c == 0.1 else FreeStartPlanner(strict,
                                                                     strict.with_snap(c))

    fallback = FallbackPlanner(make, [0.5, 0.1])
    detections = [Obstacle(cylinder=Cylinder([10.0, 10.0], 0.5))]
    dynamic = fallback.with_obstacles(detections)
    assert made == []  # lazy, as the static planners
    start, goal = random_queries(1, 7, obstacles + [[[9, 9], [11, 9], [11, 11], [9, 11]]],
                                 SIZE, 0.8)[0]
    path = dynamic.plan(start, goal)
    expected = VeshpPlanner.build(obstacles + detections, [0, 0], [SIZE, SIZE], 0.7)
    assert_same_length(path.length, expected.plan(start, goal).length)
    wide = dynamic.planner(0.5)
    assert isinstance(wide, FreeStartPlanner)
    assert wide.snapped.layer is wide.strict.layer and wide.snapped.snap == 0.5
    assert isinstance(dynamic.planner(0.1), DynamicVeshpPlanner)
    assert dynamic.planner(0.1).snap == 0.1
    straight = StraightLinePlanner()
    assert straight.with_obstacles(detections) is straight


def test_path_blocked():
    path = np.array([[1.0, 1.0], [5.0, 1.0], [5.0, 5.0]])
    disk = Obstacle(cylinder=Cylinder([6.0, 3.0], 0.5))
    assert not path_blocked(path, [disk], 0.3)  # 0.5 m from the path
    assert path_blocked(path, [disk], 0.6)
    assert path_blocked(path, [shapely.box(2.0, 0.9, 2.2, 1.1)], 0.0)  # on the path
    assert not path_blocked(path, [], 1.0) and not path_blocked(path[:1], [disk], 0.3)
    assert path_blocked([[5.5, 4.0]], [disk], 1.5)  # a path of one point inside the margin
    # Touching the inflated boundary is admissible (the replanned paths do).
    square = [[2.0, 2.0], [3.0, 2.0], [3.0, 3.0], [2.0, 3.0]]
    assert not path_blocked([[0.0, 3.0], [4.0, 3.0]], [square], 0.0)
    assert path_blocked([[0.0, 2.9], [4.0, 2.9]], [square], 0.0)
    planner = VeshpPlanner.build([], [0, 0], [10, 10], 0.6)
    assert planner.blocks(path, [disk]) and not planner.blocks(path[:2], [disk])


def test_construction_site_detection_on_the_path():
    """The replan of the stack: a detection on the planned path, a new start q_v along
    it (inside the detection's margin too, with the snap the diagram uses)."""
    from drake_nav.scenario import load_scenario

    scenario = load_scenario("construction_site")
    base = VeshpPlanner.from_scenario(scenario)
    start, goal = scenario.start[:2], scenario.goals[0]
    line = shapely.LineString(base.plan(start, goal).waypoints)
    lo, hi, radius = scenario.bounds.min, scenario.bounds.max, scenario.robot_model.radius
    for fraction, size in ((0.3, 0.3), (0.5, 0.5), (0.7, 0.4)):
        center = np.asarray(line.interpolate(fraction, normalized=True).coords[0])
        detection = Obstacle(cylinder=Cylinder(center.tolist(), size / 2), name="seen")
        q_v = np.asarray(line.interpolate(line.project(shapely.Point(center)) - 1.5)
                         .coords[0])
        assert base.blocks(np.vstack([q_v, center, goal]), [detection])
        rebuilt = VeshpPlanner.build(list(scenario.modelled_obstacles) + [detection], lo, hi,
                                     radius)
        path = base.with_obstacles([detection]).plan(q_v, goal)
        assert_same_length(path.length, rebuilt.plan(q_v, goal).length)
        assert_same_length(path.length, brute_force_length(brute_force(rebuilt), rebuilt,
                                                           q_v, goal))
        assert not base.blocks(path, [detection])
        # q_v inside the detection's margin (by 0.1 m) when it is first seen.
        along = line.project(shapely.Point(center)) - (size / 2 + radius - 0.1)
        inside = np.asarray(line.interpolate(along).coords[0])
        with pytest.raises(InsideObstacleError, match="seen"):
            base.with_obstacles([detection]).plan(inside, goal)
        snapped = base.with_snap(0.2).with_obstacles([detection]).plan(inside, goal)
        assert_same_length(snapped.length, rebuilt.with_snap(0.2).plan(inside, goal).length)


@pytest.mark.parametrize("radius", [0.0, 0.35])
def test_goals_exactly_on_corners(radius):
    """Starts and goals on corners of the inflated map: modelled ones and detections'."""
    obstacles = random_convex_polygons(12, 7, SIZE)
    detections = random_detections(np.random.default_rng(7), 3)
    base = VeshpPlanner.build(obstacles, [0, 0], [SIZE, SIZE], radius)
    dynamic = base.with_obstacles(detections)
    rebuilt = VeshpPlanner.build(obstacles + detections, [0, 0], [SIZE, SIZE], radius)
    corners = np.concatenate([np.asarray(o.exterior.coords)[:-1] for o in dynamic.obstacles])
    inside = np.all((corners > radius) & (corners < SIZE - radius), axis=1)
    corners = corners[inside][::4][:14]
    starts = random_queries(len(corners), 8, obstacles, SIZE, clearance=radius + 0.05)[:, 0]
    for start, corner in zip(starts, corners):
        for a, b in ((start, corner), (corner, start), (corner, corners[0])):
            assert_same_outcome(outcome(dynamic, a, b)[0], outcome(rebuilt, a, b)[0])
