"""The governor behind a planner: each piece of veshp+erg one at a time — the
segment distance, the path-following field, the selector's bisector plane, the
fallback planner, the cruise clearance and the departure rule."""

import functools
import math

import numpy as np
import pytest
import shapely
from pydrake.common.value import AbstractValue
from pydrake.systems.analysis import Simulator

from diagrams.navigation import ERG_WAYPOINT_TOLERANCE
from drake_nav.geometry import ObstacleSet
from drake_nav.governor import GovernorParameters, NavigationField, ReferenceGovernor
from drake_nav.governor.parameters import governor_parameters, with_profile
from drake_nav.planning import FallbackPlanner, NoPathError, Path, PlanningError, VeshpPlanner
from drake_nav.scenario import Cylinder, Obstacle, load_scenario
from drake_nav.systems import WaypointSelector

RADIUS = 0.6
PARAMS = GovernorParameters()
CUBE = Obstacle(polygon=[[-2.45, -0.45], [-1.55, -0.45], [-1.55, 0.45], [-2.45, 0.45]])
#: The cube as an obstacle the planner did not know (only those are engaged).
BUCKET_CUBE = Obstacle(polygon=CUBE.polygon, modelled=False)
NOTCH = Obstacle(polygon=[[0, 0], [1, 0], [1, 1], [0.5, 0.4], [0, 1]])  # not convex


def test_segment_distance_matches_shapely():
    obstacles = ObstacleSet([NOTCH, Obstacle(cylinder=Cylinder([3.0, 0.0], 0.5))])
    shapes = [shapely.Polygon(NOTCH.polygon), shapely.Point(3, 0).buffer(0.5, quad_segs=512)]
    rng = np.random.default_rng(7)
    for _ in range(500):
        a, b = rng.uniform(-1, 4, 2), rng.uniform(-1, 4, 2)
        segment = shapely.LineString([a, b])
        for i, shape in enumerate(shapes):
            assert obstacles.segment_distance(*a, *b, i) == pytest.approx(
                segment.distance(shape), abs=1e-5)
    # Inside, across, and into the notch (its vertex at (0.5, 0.4)).
    assert obstacles.segment_distance(0.5, 0.2, 0.6, 0.2, 0) == 0.0
    assert obstacles.segment_distance(-1.0, 0.5, 2.0, 0.5, 0) == 0.0
    assert obstacles.segment_distance(0.5, 0.9, 0.5, 0.5, 0) == pytest.approx(
        0.05 / math.hypot(0.5, 0.6))


def test_clear_way_is_the_exact_segment_distances_answer(monkeypatch):
    """clear_way's answer with the box bound is the one of the exact segment distance
    alone (the bound 0: always computed), latched or not."""
    field = NavigationField(RADIUS, (-9, -9), (9, 9), PARAMS, follow_path=True,
                            release_clearance=PARAMS.cruise_clearance(1.0))
    rng = np.random.default_rng(23)
    obstacles = ObstacleSet([NOTCH, CUBE, *(Obstacle(cylinder=Cylinder(
        rng.uniform(-4, 4, 2).tolist(), rng.uniform(0.1, 0.8))) for _ in range(6))])
    cases = [(rng.uniform(-5, 5, 2), rng.uniform(-5, 5, 2), rng.uniform(0, 0.2),
              bool(rng.integers(2))) for _ in range(300)]

    def answers():
        return [field.clear_way(field.terms(goal, obstacles), obstacles, *p_v, *goal, i,
                                extra, latched)
                for p_v, goal, extra, latched in cases for i in range(len(obstacles))]

    fast = answers()
    monkeypatch.setattr(ObstacleSet, "box_distance", lambda *args: 0.0)
    exact = answers()
    assert fast == exact and 0 < sum(exact) < len(exact)


def _follower(obstacles):
    field = NavigationField(RADIUS, (-9, -9), (9, 9), PARAMS, follow_path=True,
                            release_clearance=PARAMS.cruise_clearance(1.0))
    return field, ObstacleSet(list(obstacles))


def test_an_obstacle_beside_a_clear_way_does_not_act():
    """p_v 0.3 m from the cube's side (inside its influence, ε = 0.9 m), the goal
    straight ahead along it: the plain field pushes p_v off, the path-following field
    goes straight, as the planner's segment does."""
    goal = (-4.0, 0.45 + RADIUS + 0.3)
    start = (0.0, goal[1])
    field, obstacles = _follower([BUCKET_CUBE])
    plain = NavigationField(RADIUS, (-9, -9), (9, 9), PARAMS)
    (fx, fy), latches = field.evaluate((-1.8, start[1]), goal, obstacles, {}, heading=math.pi)
    assert (fx, fy) == pytest.approx((-1.0, 0.0)) and latches == {}
    (px, py), _ = plain.evaluate((-1.8, start[1]), goal, obstacles, {}, heading=math.pi)
    assert py > 0.05  # the plain field repels


def test_an_obstacle_in_the_way_is_gone_round_and_released_once_the_way_is_clear():
    """An (unmodelled) cube on the way: the field goes round it; the direction is
    released only when the way past it keeps the cruise clearance, not at δ_m."""
    field, obstacles = _follower([BUCKET_CUBE])
    goal = (-4.0, 0.0)
    (fx, fy), latches = field.evaluate((-0.8, 0.0), goal, obstacles, {}, heading=math.pi)
    assert latches  # engaged: the cube blocks the straight way
    assert abs(fy) > 0.3  # and p_v turns aside
    side = latches[0]
    # Beside the cube, the way to the goal clears it by more than δ_m but less than
    # the cruise clearance: still going round (hysteresis) ...
    x, y = -3.0, side * 1.35
    gap = obstacles.segment_distance(x, y, *goal, 0) - RADIUS
    assert PARAMS.cancellation < gap < PARAMS.cruise_clearance(1.0)
    _, held = field.evaluate((x, y), goal, obstacles, dict(latches), heading=math.pi)
    assert held == latches
    # ... whereas a direction not yet latched is not taken there: the way is clear.
    _, fresh = field.evaluate((x, y), goal, obstacles, {}, heading=math.pi)
    assert fresh == {}


def test_going_round_an_obstacle_does_not_push_p_v_into_its_neighbour():
    """An unmodelled drum in the way, a modelled wall beside it (the planner planned
    round the wall, so it is never engaged): going round the drum (clockwise:
    north), p_v heads for the wall, which acts only below its δ_m (defect 4's stiff
    part): p_v
    never comes closer to it than δ_m less an eighth of δ_m − δ per push, slides
    past and reaches the goal (two_rooms' doorway, the partition beside a drum)."""
    drum = Obstacle(cylinder=Cylinder([2.0, 0.0], 0.3), modelled=False)
    # 1.55 m north of the drum: 5 cm more than the field needs, 2 (r + δ_m).
    wall = Obstacle(polygon=[[0.0, 1.85], [2.6, 1.85], [2.6, 2.05], [0.0, 2.05]])
    goal = np.array([4.5, 0.0])
    field, obstacles = _follower([drum, wall])
    assert obstacles.segment_distance(0.9, 0.0, *goal, 1) - RADIUS > PARAMS.cancellation
    p, latches, heading = np.array([0.3, 0.3]), {}, 0.0
    lowest = math.inf
    for _ in range(2000):
        (fx, fy), latches = field.evaluate(p, goal, obstacles, latches, heading=heading)
        if np.linalg.norm(p - goal) < 0.03:
            break
        assert math.hypot(fx, fy) > 0.05  # no zero of the field on the way
        heading = math.atan2(fy, fx)
        p = p + 0.01 * np.array([fx, fy])
        lowest = min(lowest, obstacles.clearance([p], RADIUS)[0])
    assert np.linalg.norm(p - goal) < 0.03
    steep = PARAMS.cancellation - PARAMS.obstacle_margin
    assert lowest > PARAMS.cancellation - 2 * steep / 8 > PARAMS.obstacle_margin


def test_the_governor_follows_a_planned_corner_without_crawling():
    """q_v along a path around the cube (at the cruise clearance): every step is taken
    at (nearly) the full Δ_T, no waypoint or corner slows it below half the cruise
    speed, and q_v stays on the path's segments."""
    scenario = load_scenario("lab_single_cube")
    robot = scenario.robot_model
    params = governor_parameters(robot)
    governor = ReferenceGovernor(robot, (-10, -10), (10, 10), follow_path=True,
                                 params=params)
    assert params.cruise_speed(robot.v_max) == pytest.approx(0.45)
    assert params.cruise_clearance(robot.v_max) == pytest.approx(0.53)  # + 3 cm model
    clearance = params.cruise_clearance(robot.v_max)
    path = VeshpPlanner.from_scenario(scenario, clearance=clearance).plan([0, 0], [-4, 0])
    obstacles = ObstacleSet(scenario.obstacles)
    pose = np.array([0.0, 0.0, math.atan2(*(path.waypoints[1] - path.waypoints[0])[::-1])])
    state = governor.initial_state(pose, obstacles)
    index, speeds, off_path = 1, [], []
    segments = shapely.LineString(path.waypoints)
    for k in range(1200):
        waypoint = path.waypoints[index]
        state = governor.update(state, pose, waypoint, obstacles, time=k / 40)
        if math.dist(state.q_v[:2], waypoint) < ERG_WAYPOINT_TOLERANCE and (
                index < len(path.waypoints) - 1):
            index += 1
        # A perfect robot 0.56 m behind would be slower; here the robot is carried
        # with q_v at the cruise lag to isolate the field and the selector.
        speeds.append(state.dsm)
        off_path.append(segments.distance(shapely.Point(state.q_v[:2])))
        pose = np.array([*_behind(state.q_v, 0.45 / 0.8)])
        if state.q_v[:2] == tuple(path.waypoints[-1]):
            break
    assert state.q_v[:2] == pytest.approx(tuple(path.waypoints[-1]))
    assert max(off_path) < ERG_WAYPOINT_TOLERANCE
    assert min(speeds[40:-40]) > 0.2


def _behind(q_v, lag):
    x, y, theta = q_v
    return x - lag * math.cos(theta), y - lag * math.sin(theta), theta


def _selector(path, tracked, *, pass_plane):
    selector = WaypointSelector(tolerance=0.02, pass_plane=pass_plane)
    context = selector.CreateDefaultContext()
    selector.GetInputPort("path").FixValue(context, AbstractValue.Make(path))
    selector.GetInputPort("tracked_pose").FixValue(context, tracked)
    simulator = Simulator(selector, context)
    simulator.Initialize()
    return selector, simulator


@pytest.mark.parametrize("tracked, passed", [
    ([1.4, 0.5, 0.0], False),   # before the bisector of the corner at (2, 0)
    ([2.3, 0.5, 0.0], True),    # beside the waypoint, past the bisector
    ([2.6, -0.1, 0.0], True),   # past it on the outside of the turn
])
def test_the_selector_advances_past_a_waypoints_bisector_plane(tracked, passed):
    """Path (0,0) → (2,0) → (2,2): the corner's bisector is the line through (2, 0)
    at 45° (normal (1, 1)/√2); a reference held off the waypoint goes on once past it."""
    path = Path([[0, 0], [2, 0], [2, 2]])
    selector, simulator = _selector(path, tracked, pass_plane=True)
    simulator.AdvanceTo(1 / 40)
    assert selector.current(simulator.get_context())[1] == (2 if passed else 1)
    selector_off, simulator_off = _selector(path, tracked, pass_plane=False)
    simulator_off.AdvanceTo(1 / 40)
    assert selector_off.current(simulator_off.get_context())[1] == 1  # tolerance only


class _Planner:
    def __init__(self, error=None):
        self.error, self.calls = error, 0

    def plan(self, start, goal):
        self.calls += 1
        if self.error:
            raise self.error
        return Path([start, goal])


def test_fallback_planner_tries_the_clearances_widest_first_and_builds_lazily():
    built = {}

    def make(clearance):
        built[clearance] = _Planner(NoPathError("closed") if clearance > 0.1 else None)
        return built[clearance]

    planner = FallbackPlanner(make, [0.5, 0.05])
    path = planner.plan([0, 0], [1, 0])
    assert path == Path([[0, 0], [1, 0]]) and planner.last_clearance == 0.05
    assert built[0.5].calls == 1 and built[0.05].calls == 1
    only_wide = FallbackPlanner(lambda c: _Planner(), [0.5, 0.05])
    only_wide.plan([0, 0], [1, 0])
    assert only_wide.last_clearance == 0.5 and list(only_wide._planners) == [0.5]


def test_fallback_planner_raises_the_last_error_and_not_for_malformed_queries():
    planner = FallbackPlanner(lambda c: _Planner(NoPathError(f"closed at {c}")), [0.5, 0.05])
    with pytest.raises(NoPathError, match="0.05"):
        planner.plan([0, 0], [1, 0])
    bad = FallbackPlanner(lambda c: _Planner(PlanningError("not a point")), [0.5, 0.05])
    with pytest.raises(PlanningError, match="not a point"):
        bad.plan([0, 0], [1, 0])
    assert list(bad._planners) == [0.5]
    with pytest.raises(ValueError):
        FallbackPlanner(lambda c: _Planner(), [])


def test_the_reference_speed_along_a_path_is_capped_by_the_obstacle_margin_it_leaves():
    """s = κ_u (1 − δ_u) v_max / (1 + κ_u) = 0.45 m/s (paper's κ_u = 1); the margin
    at clearance c is c − δ − model_margin − 3 σ − (s / k1)² / (8 (R + c))."""
    params = GovernorParameters(kappa_o=2.0, model_margin=0.03)
    speed = functools.partial(params.path_speed, radius=0.6, v_max=1.0, k1=1.5,
                              position_std=0.01)
    cut = (0.45 / 1.5) ** 2 / (8 * (0.6 + 0.2))
    assert speed(0.2) == pytest.approx(2.0 * (0.2 - 0.05 - 0.03 - 0.03 - cut))
    assert speed(1.0) == pytest.approx(0.45)  # the cruise speed
    assert speed(0.1) == 0.0  # the margins leave nothing
    assert params.path_speed(0.2, 0.6, 1.0, 1.5, 0.0) > speed(0.2)  # σ costs speed


def _corner_path(clearance: float, detour: float = 0.0) -> Path:
    """A taut path round one right-angled corner at ``clearance`` (m): 10 m plus the
    arc's π/2 × clearance, and ``detour`` (m) more for another route."""
    leg = 5.0 + 0.25 * math.pi * clearance + 0.5 * detour
    return Path([[0.0, 0.0], [leg, 0.0], [leg, leg]])


class _RoutePlanner:
    def __init__(self, path):
        self.path, self.calls = path, 0

    def plan(self, start, goal):
        self.calls += 1
        if isinstance(self.path, PlanningError):
            raise self.path
        return self.path


def test_path_turning_is_the_sum_of_its_heading_changes():
    assert Path([[0, 0], [1, 0], [1, 1], [2, 1]]).turning == pytest.approx(math.pi)
    assert Path([[0, 0], [1, 0], [1, 0], [2, 0]]).turning == 0.0  # repeated point
    assert Path([[0, 0], [1, 0]]).turning == 0.0


def test_path_bisectors_and_arrival_headings_are_those_of_its_segments():
    """Computed once per path for the waypoint selector: per interior waypoint the sum of
    the unit directions arriving and leaving, per waypoint the heading of the last
    segment of non-zero length up to it, the same numbers as segment by segment."""
    rng = np.random.default_rng(3)
    waypoints = rng.normal(size=(12, 2)) * 7.0 + 4e5
    waypoints[4] = waypoints[3]  # a repeated point: a zero-length segment
    path = Path(np.vstack([waypoints[:1], waypoints]))  # a repeated start too
    w = path.waypoints

    def unit(vector):
        norm = np.hypot(*vector)
        return vector / norm if norm > 0 else np.zeros(2)

    for k in range(1, len(w) - 1):
        expected = unit(w[k] - w[k - 1]) + unit(w[k + 1] - w[k])
        assert path.bisectors[k - 1].tobytes() == expected.tobytes()
    assert path.arrival_headings[:2] == (None, None)
    for k in range(2, len(w)):
        last = max(j for j in range(1, k + 1) if (w[j] != w[j - 1]).any())
        dx, dy = w[last] - w[last - 1]
        assert path.arrival_headings[k] == math.atan2(dy, dx)
    assert Path([[1.0, 2.0]]).arrival_headings == (None,)
    assert Path([[1.0, 2.0]]).bisectors.shape == (0, 2)


def test_with_a_speed_the_fallback_planner_keeps_the_widest_clearance_of_a_route():
    """One route at every clearance (each path only longer by its arc): the widest,
    after planning only the widest and the narrowest."""
    built = {}

    def make(clearance):
        built[clearance] = _RoutePlanner(_corner_path(clearance))
        return built[clearance]

    planner = FallbackPlanner(make, [0.5, 0.3, 0.1], speed=lambda c: 1.0)
    assert planner.plan([0, 0], [1, 1]) == _corner_path(0.5)
    assert planner.last_clearance == 0.5 and sorted(built) == [0.1, 0.5]


@pytest.mark.parametrize("detour, slow, expected", [
    (4.0, False, 0.3),   # 0.5 closes the passage: 4 m round; 0.3 keeps it open
    (0.05, False, 0.5),  # another route but within ROUTE_TOLERANCE: the wider
    (4.0, True, 0.5),    # the open passage only at 0.1, where the reference crawls
])
def test_with_a_speed_the_fallback_planner_takes_the_quickest_route(detour, slow, expected):
    """The widest clearance's path goes round a longer way: a narrower clearance's
    route wins when it is quicker by the speed model, by more than the tolerance."""
    paths = {0.5: _corner_path(0.5, detour),
             0.3: _corner_path(0.3, detour if slow else 0.0), 0.1: _corner_path(0.1)}
    planner = FallbackPlanner(lambda c: _RoutePlanner(paths[c]), [0.5, 0.3, 0.1],
                              speed=lambda c: 0.01 if slow and c < 0.2 else 1.0)
    assert planner.plan([0, 0], [1, 1]) == paths[expected]
    assert planner.last_clearance == expected
    widest_first = FallbackPlanner(lambda c: _RoutePlanner(paths[c]), [0.5, 0.3, 0.1])
    assert widest_first.plan([0, 0], [1, 1]) == paths[0.5]


def test_with_a_speed_the_fallback_planner_skips_closed_clearances_and_raises_the_narrowest():
    closed = NoPathError("closed")
    paths = {0.5: closed, 0.3: _corner_path(0.3), 0.1: _corner_path(0.1)}
    planner = FallbackPlanner(lambda c: _RoutePlanner(paths[c]), [0.5, 0.3, 0.1],
                              speed=lambda c: 1.0)
    assert planner.plan([0, 0], [1, 1]) == paths[0.3]
    nowhere = FallbackPlanner(lambda c: _RoutePlanner(NoPathError(f"closed at {c}")),
                              [0.5, 0.1], speed=lambda c: 1.0)
    with pytest.raises(NoPathError, match="0.1"):
        nowhere.plan([0, 0], [1, 1])
    bad = {0.5: PlanningError("not a point"), 0.1: _corner_path(0.1)}
    with pytest.raises(PlanningError, match="not a point"):
        FallbackPlanner(lambda c: _RoutePlanner(bad[c]), [0.5, 0.1],
                        speed=lambda c: 1.0).plan([0, 0], [1, 1])


def test_the_governed_planner_replans_past_the_sensed_bucket_not_round_the_pallets():
    """construction_site with the fast profile, the bucket as the laser had mapped it
    (grown 0.2 m west, towards the foundation wall) when q_v was at the wall's end: at
    the cruise clearance the way past the bucket is closed and the widest clearance's
    path goes round pallets_b (> 17 m); 2 cm narrower it is open, and the diagram's
    planner (with the governor's speed model) takes it (< 15 m)."""
    from diagrams.navigation import PLANNERS, planning_scenario, reference_speed, waypoint_clearance

    scenario = with_profile(load_scenario("construction_site").without_unmodelled())
    planning = planning_scenario(scenario, "erg")
    clearances = waypoint_clearance(scenario, "erg")
    bucket = Obstacle(modelled=False, polygon=[
        [-1.88, 0.65], [-1.98, 0.75], [-1.98, 0.93], [-1.92, 1.1], [-1.81, 1.21],
        [-1.66, 1.31], [-1.35, 1.31], [-1.22, 1.18], [-1.22, 1.0], [-1.35, 0.87],
        [-1.74, 0.65]])
    start, goal = [-4.72, 2.74], scenario.goals[0]
    widest_first = PLANNERS["veshp"](planning, clearances).with_obstacles([bucket])
    assert widest_first.plan(start, goal).length > 17.0
    quickest = PLANNERS["veshp"](planning, clearances,
                                 speed=reference_speed(scenario)).with_obstacles([bucket])
    path = quickest.plan(start, goal)
    assert path.length < 15.0 and quickest.last_clearance == clearances[1]
    assert ObstacleSet([bucket]).clearance(path.waypoints[1:-1], RADIUS).min() >= (
        quickest.last_clearance - 1e-3)


def test_p_v_leaves_the_robot_only_along_a_direction_the_robot_faces():
    """Robot at rest facing +x, the goal at 30° (within θ_v's free alignment): θ_v
    turns, but p_v stays on the robot until the robot itself faces the goal."""
    robot = load_scenario("lab_single_cube").robot_model
    governor = ReferenceGovernor(robot, (-10, -10), (10, 10))
    obstacles = ObstacleSet([])
    pose = (0.0, 0.0, 0.0)
    goal = (2.0 * math.cos(0.9), 2.0 * math.sin(0.9))
    state = governor.initial_state(pose, obstacles)
    for k in range(40):
        state = governor.update(state, pose, goal, obstacles, time=k / 40)
    assert state.q_v[:2] == (0.0, 0.0) and state.q_v[2] > 0.5  # θ_v has turned
    facing = (0.0, 0.0, 0.9)
    for k in range(40, 50):
        state = governor.update(state, facing, goal, obstacles, time=k / 40)
    assert math.hypot(*state.q_v[:2]) > 0.05


def test_the_planner_clearances_for_the_governor_widest_first():
    """erg: the cruise clearance first, then narrower ones, down to just above δ_m
    (the field keeps p_v δ_m from every obstacle, so a waypoint nearer than that could
    not be reached); the fallback planner's path keeps the first clearance that has a
    path, which every wider one lacks, and its segments keep it from every obstacle."""
    from diagrams.navigation import PLANNERS, planning_scenario, waypoint_clearance

    for name in ("two_rooms", "construction_site", "lab_two_cubes"):
        scenario = load_scenario(name)
        robot = scenario.robot_model
        params = governor_parameters(robot)
        clearances = waypoint_clearance(scenario, "erg")
        assert clearances[0] == pytest.approx(params.cruise_clearance(robot.v_max))
        assert list(clearances) == sorted(clearances, reverse=True)
        assert params.cancellation < clearances[-1] < params.cancellation + 0.01
        assert waypoint_clearance(scenario, "pd") == 0.05
        planning = planning_scenario(scenario, "erg")
        planner = PLANNERS["veshp"](planning, clearances)
        path = planner.plan(scenario.start[:2], scenario.goals[0])
        used = planner.last_clearance
        for wider in clearances[:clearances.index(used)]:
            with pytest.raises(NoPathError):
                VeshpPlanner.from_scenario(planning, clearance=wider).plan(
                    scenario.start[:2], scenario.goals[0])
        line = shapely.LineString(path.waypoints)
        modelled = [o.shape() for o in scenario.modelled_obstacles]
        inner = shapely.LineString(path.waypoints[1:-1]) if len(path.waypoints) > 3 else None
        assert path.length >= math.dist(scenario.start[:2], scenario.goals[0]) - 1e-9
        if inner is not None:  # the ends may be joined to the free space
            gap = min(inner.distance(shape) for shape in modelled)
            assert gap >= robot.radius + used - 1e-3, (name, gap)
        assert line.length == pytest.approx(path.length)


def test_on_hardware_the_terminal_zone_is_sized_to_the_real_sensor():
    """Without a ``sensor`` the simulation's pose is perfect (a 2 cm zone), but the
    robot's camera is not: over LCM the stabilizer and the governor's prediction use
    the default camera's 1 cm noise (a 5 cm zone), which the fake Husky also adds."""
    from pydrake.lcm import DrakeLcm

    from diagrams import MakeNavigationDiagram
    from drake_nav.hardware import DEFAULT_SENSOR

    scenario = load_scenario("lab_two_cubes")
    assert scenario.sensor is None and DEFAULT_SENSOR.noise_xy_m == 0.01
    simulated = MakeNavigationDiagram(scenario, "veshp+erg")
    hardware = MakeNavigationDiagram(scenario, "veshp+erg", hardware=True,
                                     lcm=DrakeLcm("memq://"))
    for diagram, radius in ((simulated, 0.02), (hardware, 0.05)):
        assert diagram.GetSubsystemByName("stabilizer").gains.rho_stop == pytest.approx(radius)
        governor = diagram.GetSubsystemByName("governor").governor
        assert governor.gains.rho_stop == pytest.approx(radius)
        assert governor.field.follow_path


def test_an_obstacle_set_is_its_own_copy():
    """Immutable, so pydrake's deep copies of the abstract value are the set itself
    (BARN's 250 cylinders cost 3.5 ms per copy, at every step)."""
    import copy

    obstacles = ObstacleSet([CUBE, Obstacle(cylinder=Cylinder([3.0, 0.0], 0.5))])
    assert copy.deepcopy(obstacles) is obstacles and copy.copy(obstacles) is obstacles
    value = AbstractValue.Make(obstacles)
    assert value.Clone().get_value().fingerprint == obstacles.fingerprint


def test_a_start_inside_the_cruise_margin_plans_with_a_narrower_clearance():
    """A robot parked 0.25 m from a cube (inside the 0.53 m cruise margin) is not sent
    backwards to the margin's edge first: the narrower clearance plans from where it
    is. A goal inside the cruise margin keeps the cruise path, with a last short
    segment to the goal."""
    from diagrams.navigation import PLANNERS, waypoint_clearance
    import dataclasses as dc

    cube = Obstacle(polygon=[[-1.75, -0.45], [-0.85, -0.45], [-0.85, 0.45], [-1.75, 0.45]])
    scenario = dc.replace(load_scenario("lab_single_cube"), obstacles=[cube])
    planner = PLANNERS["veshp"](scenario, waypoint_clearance(scenario, "erg"))
    path = planner.plan([0.0, 0.0], [-4.0, 0.0])
    # The widest clearance the start (0.85 - R = 0.25 m from the cube) lies outside.
    assert planner.last_clearance == _widest_below(waypoint_clearance(scenario, "erg"), 0.25)
    assert path.waypoints[1][0] < 0.0  # straight on, not backwards first
    back = planner.plan([-4.0, 0.0], [0.0, 0.0])  # the goal inside the cruise margin
    assert planner.last_clearance == pytest.approx(0.53)
    np.testing.assert_allclose(back.waypoints[-1], [0.0, 0.0])


def test_a_robot_started_against_a_wall_turns_round_at_the_input_margins_rate():
    """Robot 0.12 m from a wall (obstacle margin ~0.07 m, so Δ_T ~0.07), facing it,
    the goal behind it: θ_v turns in place at the rate the input margin allows, not
    at Δ_T × 2 rad/s (which would take ~20 s to turn round, and the stuck test ends
    the run at 10 s), and p_v then leaves the wall."""
    robot = load_scenario("lab_single_cube").robot_model
    governor = ReferenceGovernor(robot, (-10, -10), (10, 10), follow_path=True)
    wall = ObstacleSet([Obstacle(polygon=[[0.72, -3], [1.0, -3], [1.0, 3], [0.72, 3]])])
    pose, goal = (0.0, 0.0, 0.0), (-4.0, 0.0)
    state = governor.initial_state(pose, wall)
    assert 0.0 < state.dsm < 0.1
    for k in range(4 * 40):  # 4 s, the robot following θ_v
        state = governor.update(state, pose, goal, wall, time=k / 40)
        pose = (*state.q_v[:2], state.q_v[2])
    assert abs(math.remainder(state.q_v[2] - math.pi, 2 * math.pi)) < 0.5
    assert state.q_v[0] < -0.05 and not state.stuck


def test_erg_paths_keep_their_clearance_from_the_governors_tightened_bounds():
    """construction_site (20 m yard): the governor's position bounds are 1 m in, more
    than the robot radius, so the erg planner's bounds are narrowed by 0.4 m and every
    planned point keeps its clearance from the tightened bounds; pd's are not."""
    from diagrams.navigation import bounds_margin, planning_scenario

    site = load_scenario("construction_site")
    assert bounds_margin(site, "erg") == pytest.approx([1.0, 1.0])
    assert bounds_margin(site, "pd") == 0.0 and planning_scenario(site, "pd") is site
    narrowed = planning_scenario(site, "erg")
    assert narrowed.bounds.min == pytest.approx([-9.6, -9.6])
    assert narrowed.bounds.max == pytest.approx([9.6, 9.6])
    assert site.bounds.min == [-10.0, -10.0]  # the scenario itself is unchanged
    planner = VeshpPlanner.from_scenario(narrowed, clearance=0.155)
    path = planner.plan([-8.0, -6.0], [8.6, 8.6])
    assert np.all(np.abs(path.waypoints) <= 9.0 - 0.155 + 1e-6)


def test_a_wall_is_felt_continuously_near_its_cancellation_clearance():
    """Following a path along the tightened bound y = 9: no wall term beyond 2 δ_m
    (the path is not pushed off), and none that switches on at δ_m: the field's
    direction is continuous there (a jump from 0 to 1 made q_v stall along the bounds
    between it and a bucket's vortex)."""
    field, obstacles = _follower([])
    goal, dm = (-5.0, 8.0), PARAMS.cancellation
    (fx, fy), _ = field.evaluate((0.0, 9.0 - 2.0 * dm - 1e-3), goal, obstacles, {})
    a = np.subtract(goal, (0.0, 9.0 - 2.0 * dm - 1e-3))
    assert (fx, fy) == pytest.approx(a / np.linalg.norm(a))
    above, _ = field.evaluate((0.0, 9.0 - dm - 1e-4), goal, obstacles, {})
    below, _ = field.evaluate((0.0, 9.0 - dm + 1e-4), goal, obstacles, {})
    assert np.linalg.norm(np.subtract(above, below)) < 0.01
    inside, _ = field.evaluate((0.0, 9.0 - 0.5 * dm), goal, obstacles, {})
    assert inside[1] < above[1] - 0.1  # and it does push back


def test_a_latched_obstacle_is_released_beside_a_goal_nearer_than_the_cruise_clearance():
    """A goal 0.3 m from the cube's side (below the cruise clearance, so the release
    is capped at the goal's clearance), p_v 5 mm closer to the cube just beside it:
    the way can never keep more than the goal's clearance, so the cube is released
    and p_v goes straight to the goal instead of being held off it by the radial
    term."""
    field, obstacles = _follower([BUCKET_CUBE])
    goal = (-2.0, 0.45 + RADIUS + 0.3)
    p_v = (-1.99, goal[1] - 0.005)
    (fx, fy), latches = field.evaluate(p_v, goal, obstacles, {0: 1}, heading=math.pi)
    assert latches == {}
    a = np.subtract(goal, p_v)
    assert (fx, fy) == pytest.approx(a / np.linalg.norm(a))


def test_a_replan_start_crowded_only_by_a_detection_keeps_the_wide_clearance():
    """A replan from q_v 0.3 m from a detection (inside the 0.53 m cruise margin, but
    free in the map without it): the path is joined to the cruise margin's free space
    rather than planned at q_v's own narrower clearance (each replan from a q_v a
    little closer to a growing detection would otherwise hug it down to δ_m). A start
    that the map itself crowds still moves on to a narrower clearance."""
    from diagrams.navigation import PLANNERS, waypoint_clearance
    import dataclasses as dc

    cube = Obstacle(polygon=[[-1.75, -0.45], [-0.85, -0.45], [-0.85, 0.45], [-1.75, 0.45]])
    scenario = dc.replace(load_scenario("lab_single_cube"), obstacles=[])
    planner = PLANNERS["veshp"](scenario, waypoint_clearance(scenario, "erg"))
    detection = Obstacle(polygon=cube.polygon, modelled=False)
    replanner = planner.with_obstacles([detection])
    path = replanner.plan([0.0, 0.0], [-4.0, 0.0])
    assert replanner.last_clearance == waypoint_clearance(scenario, "erg")[0]
    shapes = ObstacleSet([detection])
    inner = path.waypoints[1:-1]
    assert shapes.clearance(inner, RADIUS).min() >= replanner.last_clearance - 1e-3
    modelled = PLANNERS["veshp"](dc.replace(scenario, obstacles=[cube]),
                                 waypoint_clearance(scenario, "erg"))
    modelled.plan([0.0, 0.0], [-4.0, 0.0])
    assert modelled.last_clearance == _widest_below(waypoint_clearance(scenario, "erg"), 0.25)


def _widest_below(clearances, room: float) -> float:
    """The widest of the planner's ``clearances`` (m) below ``room`` (m)."""
    return max(c for c in clearances if c < room)


@pytest.mark.parametrize("seed", range(12))
def test_the_path_following_field_goes_round_any_drum_on_the_segment(seed):
    """Property (seeded): an unmodelled drum (r 0.2–0.6 m) anywhere on or near a planned
    segment, with a modelled wall beside the way at a passable distance or none: the
    field takes p_v round the drum to the waypoint, never to a zero of the field, and
    p_v keeps more than the prediction's margin δ from both."""
    rng = np.random.default_rng(seed)
    radius = rng.uniform(0.2, 0.6)
    drum = Obstacle(cylinder=Cylinder([rng.uniform(-1.0, 1.0), rng.uniform(-0.3, 0.3)],
                                      radius), modelled=False)
    obstacles = [drum]
    if seed % 2:  # a wall on one side, leaving 2 (r + δ_m) + 5 cm beside the drum
        side = rng.choice([-1.0, 1.0])
        edge = drum.cylinder.center[1] + side * (radius + 2 * (RADIUS + 0.15) + 0.05)
        far = edge + side * 0.2
        obstacles.append(Obstacle(polygon=[[-3.0, min(edge, far)], [3.0, min(edge, far)],
                                           [3.0, max(edge, far)], [-3.0, max(edge, far)]]))
    field, shapes = _follower(obstacles)
    goal = np.array([4.0, 0.0])
    p, latches, heading = np.array([-4.0, 0.0]), {}, 0.0
    for _ in range(4000):
        (fx, fy), latches = field.evaluate(p, goal, shapes, latches, heading=heading)
        if np.linalg.norm(p - goal) < 0.03:
            break
        assert math.hypot(fx, fy) > 0.02, p
        heading = math.atan2(fy, fx)
        p = p + 0.01 * np.array([fx, fy])
        assert shapes.clearance([p], RADIUS)[0] > PARAMS.obstacle_margin, p
    assert np.linalg.norm(p - goal) < 0.03
