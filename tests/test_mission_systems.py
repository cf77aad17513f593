"""GoalSequencer, PlannerSystem and WaypointSelector, one system at a time."""

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.systems.analysis import Simulator

from drake_nav.planning import Path, PlanningError, StraightLinePlanner
from drake_nav.systems import GoalSequencer, PlannerSystem, WaypointSelector


def _discrete_step(system, context):
    state = system.EvalUniquePeriodicDiscreteUpdate(context)
    context.SetDiscreteState(state)


def _simulator(system, context):
    """A simulator of the system alone; its initialization events have run."""
    simulator = Simulator(system, context)
    simulator.Initialize()
    return simulator


def _step(simulator):
    """Advances by one period: the system's periodic update fires once."""
    simulator.AdvanceTo(simulator.get_context().get_time() + 1 / 40)


def test_goal_sequencer_advances_in_order_within_tolerance():
    goals = GoalSequencer([[1.0, 0.0], [2.0, 0.0]], tolerance=0.1)
    context = goals.CreateDefaultContext()
    goals.GetInputPort("pose").FixValue(context, [0.5, 0.0, 0.0])
    _discrete_step(goals, context)
    np.testing.assert_array_equal(goals.GetOutputPort("goal").Eval(context), [1.0, 0.0])
    goals.GetInputPort("pose").FixValue(context, [1.05, 0.05, 0.0])
    _discrete_step(goals, context)
    np.testing.assert_array_equal(goals.GetOutputPort("goal").Eval(context), [2.0, 0.0])
    assert goals.GetOutputPort("goals_reached").Eval(context)[0] == 1
    assert not goals.mission_complete(context)
    # The second goal is not counted while the robot is still at the first.
    _discrete_step(goals, context)
    assert goals.goals_reached(context) == 1
    goals.GetInputPort("pose").FixValue(context, [2.0, 0.09, 0.0])
    _discrete_step(goals, context)
    assert goals.mission_complete(context)
    np.testing.assert_array_equal(goals.GetOutputPort("goal").Eval(context), [2.0, 0.0])


class _CountingPlanner:
    def __init__(self, fail=False):
        self.calls, self.fail = [], fail

    def plan(self, start, goal):
        self.calls.append((tuple(start), tuple(goal)))
        if self.fail:
            raise PlanningError("start is inside an inflated obstacle")
        mid = (np.asarray(start) + np.asarray(goal)) / 2 + [0.0, 1.0]
        return Path([start, mid, goal])


def _planner(planner, goal, pose):
    system = PlannerSystem(planner)
    context = system.CreateDefaultContext()
    system.GetInputPort("goal").FixValue(context, goal)
    system.GetInputPort("pose").FixValue(context, pose)
    simulator = _simulator(system, context)
    return system, simulator.get_mutable_context(), simulator


def test_planner_system_plans_only_when_the_goal_changes():
    planner = _CountingPlanner()
    system, context, simulator = _planner(planner, [4.0, 0.0], [0.0, 0.0, 0.0])
    assert len(planner.calls) == 1  # at initialization
    for _ in range(3):
        _step(simulator)
    assert len(planner.calls) == 1
    path = system.GetOutputPort("path").Eval(context)
    np.testing.assert_allclose(path.waypoints, [[0, 0], [2, 1], [4, 0]])
    system.GetInputPort("goal").FixValue(context, [0.0, 0.0])
    system.GetInputPort("pose").FixValue(context, [4.0, 0.0, 0.0])
    _step(simulator)
    assert planner.calls[-1] == ((4.0, 0.0), (0.0, 0.0))
    assert [p.length for p in system.planned_paths(context)] == pytest.approx(
        [2 * math.sqrt(5)] * 2)


def test_planner_system_falls_back_to_a_straight_line_and_keeps_the_error():
    system, context, _ = _planner(_CountingPlanner(fail=True), [4.0, 0.0], [0.0, 1.0, 0.0])
    np.testing.assert_allclose(system.GetOutputPort("path").Eval(context).waypoints,
                               [[0, 1], [4, 0]])
    assert "inflated obstacle" in system.errors(context)[0]


def test_straight_line_planner():
    path = StraightLinePlanner().plan([0.0, 0.0], [3.0, 4.0])
    assert path.length == 5.0
    assert path == Path([[0, 0], [3, 4]])


def _selector(path, tracked, **settings):
    selector = WaypointSelector(tolerance=0.1, **settings)
    context = selector.CreateDefaultContext()
    selector.GetInputPort("path").FixValue(context, AbstractValue.Make(path))
    selector.GetInputPort("tracked_pose").FixValue(context, tracked)
    simulator = _simulator(selector, context)  # picks up the path
    return selector, simulator.get_mutable_context(), simulator


def test_waypoint_selector_passes_one_waypoint_at_a_time():
    path = Path([[0, 0], [2, 0], [2, 2], [0, 2]])
    selector, context, simulator = _selector(path, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(selector.GetOutputPort("local_goal").Eval(context), [2, 0, 0])
    _step(simulator)  # not there yet
    assert selector.current(context)[1] == 1
    selector.GetInputPort("tracked_pose").FixValue(context, [1.95, 0.05, 0.0])
    _step(simulator)
    np.testing.assert_allclose(selector.GetOutputPort("local_goal").Eval(context),
                               [2, 2, math.pi / 2])
    _step(simulator)  # held while the tracked point is away from it
    assert selector.current(context)[1] == 2
    selector.GetInputPort("tracked_pose").FixValue(context, [2.0, 2.0, 0.0])
    _step(simulator)
    selector.GetInputPort("tracked_pose").FixValue(context, [0.0, 2.0, 0.0])
    for _ in range(2):  # the goal is held
        _step(simulator)
    assert selector.current(context)[1] == 3
    np.testing.assert_allclose(selector.GetOutputPort("local_goal").Eval(context),
                               [0, 2, math.pi])


def test_waypoint_selector_resets_on_a_new_path():
    selector, context, simulator = _selector(Path([[0, 0], [2, 0], [4, 0]]), [2.0, 0.0, 0.0])
    _step(simulator)
    assert selector.current(context)[1] == 2
    selector.GetInputPort("path").FixValue(context, AbstractValue.Make(
        Path([[4, 0], [4, 3], [0, 3]])))
    _step(simulator)
    np.testing.assert_allclose(selector.GetOutputPort("local_goal").Eval(context),
                               [4, 3, math.pi / 2])


@pytest.mark.parametrize("skip_radius, expected", [(0.0, [4.01, 0.0]), (0.02, [4.01, 3.0]),
                                                   (5.0, [0.0, 3.0])])
def test_a_new_paths_waypoints_within_the_skip_radius_of_its_start_are_passed(
        skip_radius, expected):
    # A replanned path that starts with a 1 cm hop (out of a grown detection).
    path = Path([[4, 0], [4.01, 0], [4.01, 3], [0, 3]])
    selector, context, _ = _selector(path, [4.0, 0.0, 0.0], skip_radius=skip_radius)
    np.testing.assert_allclose(selector.GetOutputPort("local_goal").Eval(context)[:2], expected)


def test_waypoint_selector_with_a_single_point_keeps_the_tracked_heading():
    selector, context, _ = _selector(Path([[1.0, 1.0]]), [1.0, 1.0, 0.7])
    np.testing.assert_allclose(selector.GetOutputPort("local_goal").Eval(context), [1, 1, 0.7])
