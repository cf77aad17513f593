"""NmpcController, one system at a time (fixed inputs -> expected update)."""

import dataclasses as dc

import numpy as np
import pytest

from drake_nav.nmpc import NmpcParameters
from drake_nav.scenario import Bounds, Cylinder, Obstacle, load_robot_model
from drake_nav.systems import NmpcController
from drake_nav.systems.nmpc_controller import BRAKE, FRESH, PREVIOUS_PLAN, SOLVE_INFO

HUSKY = load_robot_model("husky_a200")
BOUNDS = Bounds(min=[-10.0, -10.0], max=[10.0, 10.0])
POST = Obstacle(cylinder=Cylinder(center=[3.0, 0.0], radius=0.3))


def _controller(pose, goal, obstacles=(POST,), params=NmpcParameters()):
    controller = NmpcController(HUSKY, list(obstacles), BOUNDS, params)
    context = controller.CreateDefaultContext()
    controller.GetInputPort("pose").FixValue(context, pose)
    controller.GetInputPort("local_goal").FixValue(context, [*goal, 0.0])
    return controller, context


def _step(controller, context):
    context.SetDiscreteState(controller.EvalUniquePeriodicDiscreteUpdate(context))


def test_ports_and_initial_state():
    controller, context = _controller([0.0, 0.0, 0.0], [5.0, 0.0])
    assert [controller.get_input_port(i).get_name() for i in range(2)] == ["pose", "local_goal"]
    np.testing.assert_array_equal(controller.GetOutputPort("command").Eval(context), [0, 0])
    assert controller.GetOutputPort("solve_info").size() == len(SOLVE_INFO) - 2  # no times
    assert controller.plan(context) is None
    # With no plan yet, the prediction is standing still.
    predicted = controller.GetOutputPort("predicted_poses").Eval(context).reshape(-1, 3)
    np.testing.assert_array_equal(predicted, np.tile([0.0, 0.0, 0.0], (26, 1)))
    assert controller.GetUniquePeriodicDiscreteUpdateAttribute().period_sec() == 1 / 40


def test_one_update_commands_towards_the_goal_and_keeps_the_plan():
    controller, context = _controller([0.0, 0.0, 0.0], [5.0, 0.0])
    _step(controller, context)
    v, omega = controller.GetOutputPort("command").Eval(context)
    assert v == pytest.approx(0.9)  # (1 − δ_u) v_max: the goal is far ahead
    assert abs(omega) <= 1.8
    info = controller.info(context)
    assert info["fallback"] == FRESH and info["code"] == 1
    step_ms, solve_ms, *state = controller.update_log.values()[-1]
    assert step_ms >= solve_ms > 0  # in the log, not in the state
    assert state == list(info.values())
    assert info["failures"] == info["rejections"] == info["brakes"] == 0
    poses, inputs = controller.plan(context)
    np.testing.assert_allclose(poses[0], [0.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(inputs[0], [v, omega])
    np.testing.assert_allclose(
        controller.GetOutputPort("predicted_poses").Eval(context), poses.ravel())
    # The plan swerves around the post on the straight line to the goal.
    assert np.min(np.linalg.norm(poses[:, :2] - [3.0, 0.0], axis=1)) >= (
        0.3 + controller.problem.clearance - 1e-6)


def test_at_the_goal_it_stays_put():
    controller, context = _controller([1.0, 1.0, 0.4], [1.0, 1.0])
    for _ in range(3):
        _step(controller, context)
    np.testing.assert_allclose(controller.GetOutputPort("command").Eval(context), [0, 0],
                               atol=1e-4)


def test_solver_failure_falls_back_to_the_previous_plan(monkeypatch):
    controller, context = _controller([0.0, 0.0, 0.0], [5.0, 0.0])
    _step(controller, context)
    first_plan = controller.plan(context)
    solve = controller.problem.solve
    monkeypatch.setattr(controller.problem, "solve",
                        lambda *a, **k: dc.replace(solve(*a, **k), success=False, code=32))
    _step(controller, context)
    info = controller.info(context)
    assert info["fallback"] == PREVIOUS_PLAN and info["failures"] == 1
    # The previous plan's input a quarter step later: 3/4 of u_0 and 1/4 of u_1.
    expected = 0.75 * first_plan[1][0] + 0.25 * first_plan[1][1]
    np.testing.assert_allclose(controller.GetOutputPort("command").Eval(context), expected)


def test_a_cold_start_that_fails_brakes():
    # One SQP iteration is not enough from rest: SNOPT stops at its iteration limit.
    controller, context = _controller([0.0, 0.0, 0.0], [5.0, 0.0],
                                      params=NmpcParameters(max_iterations=1))
    _step(controller, context)
    info = controller.info(context)
    assert info["code"] == 32 and info["fallback"] == BRAKE
    assert info["failures"] == 1 and info["brakes"] == 1
    np.testing.assert_array_equal(controller.GetOutputPort("command").Eval(context), [0, 0])
    assert controller.plan(context) is None  # the next solve starts cold again


def test_an_unsafe_solution_is_rejected(monkeypatch):
    # 1 cm from the post and facing it: a "successful" solution that drives on is
    # rejected by the exact check, and with no previous plan the robot brakes.
    pose = [3.0 - 0.3 - HUSKY.radius - 0.01, 0.0, 0.0]
    controller, context = _controller(pose, [5.0, 0.0])
    solve = controller.problem.solve

    def reckless(*args, **kwargs):
        solution = solve(*args, **kwargs)
        inputs = np.tile([0.9, 0.0], (len(solution.inputs), 1))
        return dc.replace(solution, inputs=inputs, success=True)

    monkeypatch.setattr(controller.problem, "solve", reckless)
    _step(controller, context)
    info = controller.info(context)
    assert info["rejections"] == 1 and info["failures"] == 0
    assert info["fallback"] == BRAKE
    np.testing.assert_array_equal(controller.GetOutputPort("command").Eval(context), [0, 0])


def test_the_period_must_be_shorter_than_the_prediction_step():
    with pytest.raises(ValueError, match="shorter than the step"):
        NmpcController(HUSKY, [], BOUNDS, NmpcParameters(step=0.02), period=1 / 40)


def test_step_statistics_skip_the_rows_before_the_first_update():
    from drake_nav.systems.nmpc_controller import step_statistics

    log = np.zeros((5, len(SOLVE_INFO)))
    log[1:, 0] = [2.0, 4.0, 6.0, 8.0]          # step_ms
    log[1:, 1] = [1.0, 3.0, 5.0, 7.0]          # solve_ms
    log[-1, 4:] = [2, 1, 1]                    # failures, rejections, brakes so far
    stats = step_statistics(log)
    assert stats["steps"] == 4
    assert stats["step_ms_median"] == 5.0 and stats["solve_ms_median"] == 4.0
    assert stats["step_ms_p95"] == pytest.approx(np.percentile([2, 4, 6, 8], 95))
    assert stats["step_ms_max"] == 8.0
    assert (stats["failures"], stats["rejections"], stats["brakes"]) == (2, 1, 1)


def test_the_obstacles_input_replaces_what_it_avoids_before_each_solve():
    from drake_nav.geometry import ObstacleSet

    # Built knowing the post on the way; told (input) that it knows nothing: the plan
    # runs straight through where the post is, and swerves again once it is known.
    controller, context = _controller([0.0, 0.0, 0.0], [5.0, 0.0])
    port = controller.GetInputPort("obstacles")
    port.FixValue(context, ObstacleSet([]))
    _step(controller, context)
    poses, _ = controller.plan(context)
    np.testing.assert_allclose(poses[:, 1], 0.0, atol=1e-6)
    assert len(controller.problem.obstacles.obstacles) == 0
    port.FixValue(context, ObstacleSet([POST]))
    _step(controller, context)
    poses, _ = controller.plan(context)
    assert np.min(np.linalg.norm(poses[:, :2] - [3.0, 0.0], axis=1)) >= (
        0.3 + controller.problem.clearance - 1e-6)


def test_with_the_laser_the_diagram_feeds_the_map_and_forbids_backing_up():
    from diagrams import MakeNavigationDiagram
    from drake_nav.scenario import load_scenario

    scenario = load_scenario("construction_site")
    unmodelled = [o for o in scenario.obstacles if not o.modelled]
    assert unmodelled
    for perception, reverse in (("lidar", False), ("oracle", True)):
        diagram = MakeNavigationDiagram(scenario, "veshp+nmpc", perception=perception)
        nmpc = diagram.GetSubsystemByName("nmpc")
        assert nmpc.problem.params.reverse is reverse
        context = diagram.CreateDefaultContext()
        known = nmpc.GetInputPort("obstacles").Eval(nmpc.GetMyContextFromRoot(context))
        # At t = 0 the laser has mapped nothing: the unmodelled obstacles are not known.
        assert any(o in known.obstacles for o in unmodelled) is (perception == "oracle")
