"""PlannerSystem: replans from q_v when a detection blocks the path; blocked when no path
exists in the known map. Fixed inputs, expected outputs (one system at a time)."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_nav.planning import VeshpPlanner
from drake_nav.scenario import Cylinder, Obstacle, load_scenario
from drake_nav.systems import PlannerSystem
from drake_nav.systems.planner_system import remaining_path_blocked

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
