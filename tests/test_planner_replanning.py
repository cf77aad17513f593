"""PlannerSystem: replans from q_v when a detection blocks the path; blocked when no path
exists in the known map. Fixed inputs, expected outputs (one system at a time)."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_nav.planning import VeshpPlanner
from drake_nav.scenario import Cylinder, Obstacle, load_scenario
from drake_nav.systems import PlannerSystem
from drake_nav.systems.planner_system import remaining_path_blocked
from planning_helpers import FixedPlanner

WALL = Obstacle(polygon=[[-0.1, -10.0], [0.1, -10.0], [0.1, 10.0], [-0.1, 10.0]], name="x")


def _disk(x, y, r, name="detection_0"):
    return Obstacle(cylinder=Cylinder([x, y], r), modelled=False, name=name)


@pytest.fixture(scope="module")
def rooms():
    """two_rooms' planner (robot radius 0.6 m), its doorway at x = 0, |y| < 1.1."""
    return VeshpPlanner.from_scenario(load_scenario("two_rooms"))


def _system(planner, goal, pose, detections=()):
    system = PlannerSystem(planner, blocking_radius=0.6)
    context = system.CreateDefaultContext()
    system.GetInputPort("goal").FixValue(context, goal)
    system.GetInputPort("pose").FixValue(context, pose)
    system.GetInputPort("start").FixValue(context, pose)
    system.GetInputPort("detections").FixValue(context, list(detections))
    simulator = Simulator(system, context)
    simulator.Initialize()
    return system, simulator


def _advance(simulator, seconds=0.05):
    simulator.AdvanceTo(simulator.get_context().get_time() + seconds)


def test_a_detection_on_the_path_makes_it_replan_from_the_start_port(rooms):
    system, simulator = _system(rooms, [4.0, 1.5], [-4.0, -1.5, 0.0])
    context = simulator.get_mutable_context()
    first = system.GetOutputPort("path").Eval(context)
    q_v = np.array([-2.0, -0.75, 0.0])  # on the first path's straight line
    system.GetInputPort("start").FixValue(context, q_v)
    # Beside the path (farther than the blocking radius): no replan.
    system.GetInputPort("detections").FixValue(context, [_disk(2.0, -2.5, 0.3)])
    _advance(simulator)
    assert system.GetOutputPort("path").Eval(context) == first
    # On it: a replan from q_v round the detection, on the map plus the detections.
    drum = _disk(2.0, 0.75, 0.3, "detection_1")
    system.GetInputPort("detections").FixValue(context, [_disk(2.0, -2.5, 0.3), drum])
    _advance(simulator)
    path = system.GetOutputPort("path").Eval(context)
    np.testing.assert_allclose(path.waypoints[0], q_v[:2])
    np.testing.assert_allclose(path.waypoints[-1], [4.0, 1.5])
    assert not remaining_path_blocked(path.waypoints, q_v[:2], [drum], 0.6)
    expected = rooms.with_obstacles([_disk(2.0, -2.5, 0.3), drum]).plan(q_v[:2], [4.0, 1.5])
    assert path.length == pytest.approx(expected.length, rel=1e-12)
    assert system.memory(context).replans == 1
    assert system.GetOutputPort("blocked").Eval(context)[0] == 0.0


def test_no_path_in_the_known_map_is_blocked_and_holds_at_the_start(rooms):
    plug = _disk(0.0, 0.0, 1.2)  # fills the doorway
    system, simulator = _system(rooms, [4.0, 1.5], [-4.0, -1.5, 0.0])
    context = simulator.get_mutable_context()
    system.GetInputPort("start").FixValue(context, [-3.0, -1.0, 0.0])
    system.GetInputPort("detections").FixValue(context, [plug])
    _advance(simulator)
    np.testing.assert_allclose(system.GetOutputPort("path").Eval(context).waypoints,
                               [[-3.0, -1.0]])
    assert system.GetOutputPort("blocked").Eval(context)[0] == 1.0
    assert "[4.00, 1.50] is unreachable" in system.blocked(context)
    # A new goal in reach clears it.
    system.GetInputPort("goal").FixValue(context, [-4.0, 1.5])
    _advance(simulator)
    assert system.GetOutputPort("blocked").Eval(context)[0] == 0.0


def test_remaining_path_blocked_looks_only_ahead_of_the_start():
    waypoints = np.array([[0.0, 0.0], [10.0, 0.0]])
    behind, ahead = _disk(2.0, 0.0, 0.3), _disk(8.0, 0.0, 0.3)
    assert not remaining_path_blocked(waypoints, [5.0, 0.0], [behind], 0.6)
    assert remaining_path_blocked(waypoints, [5.0, 0.0], [ahead], 0.6)
    assert not remaining_path_blocked(waypoints, [5.0, 0.0], [_disk(8.0, 1.0, 0.3)], 0.6)


def test_cloned_contexts_plan_alike(rooms):
    system, simulator = _system(rooms, [4.0, 1.5], [-4.0, -1.5, 0.0])
    context = simulator.get_mutable_context()
    clone = context.Clone()
    for c in (context, clone):
        system.GetInputPort("detections").FixValue(c, [_disk(2.0, 0.75, 0.3)])
    _advance(simulator)
    other = Simulator(system, clone)
    other.AdvanceTo(simulator.get_context().get_time())
    assert (system.GetOutputPort("path").Eval(context)
            == system.GetOutputPort("path").Eval(other.get_context()))
    assert system.memory(context).replans == system.memory(other.get_context()).replans == 1


def _ladder(answers):
    from drake_nav.planning import FallbackPlanner

    # Speed 1 everywhere: the quickest route's widest clearance wins.
    return FallbackPlanner(lambda c: FixedPlanner(answers[c]), sorted(answers, reverse=True),
                           speed=lambda c: 1.0)


def _stall_system(planner):
    system = PlannerSystem(planner, blocking_radius=0.6, stall_retry=10.0)
    context = system.CreateDefaultContext()
    for name, value in (("goal", [10.0, 0.0]), ("pose", [0.0, 0.0, 0.0]),
                        ("start", [0.0, 0.0, 0.0]), ("stalled", [0.0])):
        system.GetInputPort(name).FixValue(context, value)
    simulator = Simulator(system, context)
    simulator.Initialize()
    return system, simulator


def test_a_stalled_governor_gets_a_path_at_a_wider_clearance_once_per_retry():
    from drake_nav.planning import Path

    short, detour = Path([[0, 0], [5, 0.1], [10, 0]]), Path([[0, 0], [5, 6], [10, 0]])
    system, simulator = _stall_system(_ladder({0.5: detour, 0.3: short, 0.1: short}))
    context = simulator.get_mutable_context()
    assert system.GetOutputPort("path").Eval(context) is short  # quicker than the detour
    assert system.memory(context).clearance == 0.3 and not system.pending(context)
    system.GetInputPort("stalled").FixValue(context, [1.0])
    assert system.pending(context)  # due: the monitor must not end the run yet
    _advance(simulator)
    memory = system.memory(context)
    assert system.GetOutputPort("path").Eval(context) is detour
    assert memory.clearance == 0.5 and memory.narrowest == 0.3 and memory.replans == 1
    # Still stalled, at the widest now: nothing more to try, and no retry before 10 s.
    assert system.pending(context)
    _advance(simulator, 10.5)
    assert len(system.planned_paths(context)) == 2 and not system.pending(context)
    # A new goal forgets the restriction.
    system.GetInputPort("stalled").FixValue(context, [0.0])
    system.GetInputPort("goal").FixValue(context, [10.0, 1.0])
    _advance(simulator)
    assert system.memory(context).narrowest is None
    assert system.memory(context).clearance == 0.3


def test_a_stall_where_no_wider_path_exists_is_blocked_and_says_why():
    from drake_nav.planning import NoPathError, Path

    short = Path([[0, 0], [5, 0.1], [10, 0]])
    closed = NoPathError("the doorway is closed at 0.5 m")
    system, simulator = _stall_system(_ladder({0.5: closed, 0.3: short, 0.1: short}))
    context = simulator.get_mutable_context()
    system.GetInputPort("stalled").FixValue(context, [1.0])
    _advance(simulator)
    message = system.blocked(context)
    assert "stalled on a path keeping 0.300 m" in message and "closed at 0.5" in message
    np.testing.assert_array_equal(system.GetOutputPort("blocked").Eval(context), [1.0])
    np.testing.assert_allclose(system.GetOutputPort("path").Eval(context).waypoints, [[0, 0]])


def test_a_stall_on_a_planner_without_clearances_changes_nothing(rooms):
    system, simulator = _system(rooms, [4.0, 1.5], [-4.0, -1.5, 0.0])
    context = simulator.get_mutable_context()
    first = system.GetOutputPort("path").Eval(context)
    system.GetInputPort("stalled").FixValue(context, [1.0])
    _advance(simulator)
    assert system.GetOutputPort("path").Eval(context) == first
    assert not system.pending(context) and system.memory(context).clearance is None
