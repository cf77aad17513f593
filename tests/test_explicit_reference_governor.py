"""The ExplicitReferenceGovernor system alone: ports, initialisation, the optional
position_std input, and a reference that runs ahead of a robot that does not move."""

import dataclasses
import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.systems.analysis import Simulator

from drake_nav.geometry import ObstacleSet
from drake_nav.scenario import Cylinder, Obstacle, load_robot_model
from drake_nav.systems import ExplicitReferenceGovernor

HUSKY = load_robot_model("husky_a200")
PILLAR = Obstacle(cylinder=Cylinder([3.0, 0.0], 0.4))


def _governor(pose, goal, obstacles=(), std=None):
    governor = ExplicitReferenceGovernor(HUSKY, (-10, -10), (10, 10))
    context = governor.CreateDefaultContext()
    governor.GetInputPort("pose").FixValue(context, pose)
    governor.GetInputPort("local_goal").FixValue(context, [*goal, 0.0])
    governor.GetInputPort("obstacles").FixValue(
        context, AbstractValue.Make(ObstacleSet(list(obstacles))))
    if std is not None:
        governor.GetInputPort("position_std").FixValue(context, [std])
    simulator = Simulator(governor, context)
    simulator.Initialize()
    return governor, simulator


def test_paused_holds_q_v():
    """The station's ``paused`` (e-stop, remote stop): q_v holds, and moves on after."""
    governor, simulator = _governor([1.0, 2.0, 0.5], [5.0, 2.0])
    context = simulator.get_mutable_context()
    governor.GetInputPort("paused").FixValue(context, [1.0])
    simulator.AdvanceTo(0.5)
    np.testing.assert_array_equal(governor.GetOutputPort("reference").Eval(context), [1, 2, 0.5])
    governor.GetInputPort("paused").FixValue(context, [0.0])
    simulator.AdvanceTo(1.0)
    assert governor.GetOutputPort("reference").Eval(context)[0] > 1.0


def test_ports_and_initialisation_at_the_pose():
    governor, simulator = _governor([1.0, 2.0, 0.5], [5.0, 2.0])
    context = simulator.get_context()
    inputs = [governor.get_input_port(i).get_name() for i in range(governor.num_input_ports())]
    assert inputs == ["pose", "local_goal", "obstacles", "position_std", "paused"]
    np.testing.assert_allclose(governor.GetOutputPort("reference").Eval(context), [1, 2, 0.5])
    # At rest: Δu = 0.9 sets Δ_T; the margins are [Δp capped, Δu, Δo capped].
    np.testing.assert_allclose(governor.GetOutputPort("margins").Eval(context), [2.0, 0.9, 2.0])
    assert governor.GetOutputPort("dsm").Eval(context)[0] == pytest.approx(0.9)
    assert governor.GetOutputPort("stuck").Eval(context)[0] == 0.0


def test_reference_moves_towards_the_goal_and_stops_where_the_inputs_bind():
    """The robot does not move: q_v runs ahead along the field until the predicted
    v = k1 ρ reaches the tightened limit, then holds; every step it took was safe."""
    governor, simulator = _governor([0.0, 0.0, 0.0], [5.0, 0.0])
    core = governor.governor
    context = simulator.get_context()
    for k in range(240):
        simulator.AdvanceTo((k + 1) / 40)
        q_v = governor.GetOutputPort("reference").Eval(context)
        assert core.safety.margins([0, 0, 0], q_v, ObstacleSet([])).dsm(core.params) > 0
    assert q_v[1] == pytest.approx(0.0) and q_v[2] == pytest.approx(0.0)
    assert 1.0 < q_v[0] < 0.9 / 0.8  # k1 ρ < (1 − δ_u) v_max, approached asymptotically
    assert governor.GetOutputPort("dsm").Eval(context)[0] < 0.05


def test_position_std_is_optional_and_makes_the_reference_slower():
    behind = Obstacle(cylinder=Cylinder([0.3, 0.0], 0.4))  # clearance 0.2 m, behind
    near_pillar = ([1.5, 0.0, 0.0], [5.0, 0.0], [behind])
    exact, sim_exact = _governor(*near_pillar)
    blurred, sim_blurred = _governor(*near_pillar, std=0.03)
    for simulator in (sim_exact, sim_blurred):
        simulator.AdvanceTo(0.5)
    margins = [g.GetOutputPort("margins").Eval(s.get_context())
               for g, s in ((exact, sim_exact), (blurred, sim_blurred))]
    assert margins[1][2] < margins[0][2]
    travelled = [g.GetOutputPort("reference").Eval(s.get_context())[0] - 1.5
                 for g, s in ((exact, sim_exact), (blurred, sim_blurred))]
    assert 0 < travelled[1] < travelled[0]


def test_theta_v_turns_first_when_the_goal_is_behind():
    """Goal behind the robot: θ_v turns (continuously, governed) before p_v moves."""
    governor, simulator = _governor([0.0, 0.0, 0.0], [-4.0, 0.0])
    context = simulator.get_context()
    simulator.AdvanceTo(0.25)
    q_v = governor.GetOutputPort("reference").Eval(context)
    assert abs(q_v[0]) < 1e-9 and 0 < abs(q_v[2]) < math.pi / 2


def test_stuck_is_not_hidden_by_jitter_turning_or_circling():
    """The stuck test: p_v jittering by 5 cm is stuck after ``stuck_time`` (after
    ``loop_time`` while θ_v spins); p_v circling on a 0.8 m circle after ``loop_time``;
    p_v moving on is not stuck, nor is p_v crawling towards the goal at 1.5 cm/s
    (through a narrow passage: it stays within ``loop_radius`` for more than
    ``loop_time``)."""
    from drake_nav.governor import GovernorParameters, GovernorState, ReferenceGovernor
    from drake_nav.scenario import load_robot_model

    params = GovernorParameters()
    governor = ReferenceGovernor(load_robot_model("husky_a200"), (-10, -10), (10, 10),
                                 params=params)
    goal = (9.0, 0.0)

    def run(path, duration):
        state = GovernorState((0.0, 0.0, 0.0), None, 0.0, goal=goal)
        times = np.arange(0.0, duration, 0.025)
        for t in times:
            q_v = path(t)
            anchor, loop, stuck, closest = governor._stuck_test(state, q_v, goal, t)
            if stuck:
                return t
            state = dataclasses.replace(state, q_v=q_v, anchor=anchor, loop_anchor=loop,
                                        closest=closest)
        return None

    rng = np.random.default_rng(0)
    jitter = run(lambda t: (*rng.uniform(-0.025, 0.025, 2), 0.0), 60.0)
    assert jitter == pytest.approx(params.stuck_time, abs=0.05)
    # θ_v turning on the spot is progress (a robot turning round in place, slowly near
    # a wall), but spinning for ever is caught as a loop.
    spinning = run(lambda t: (*rng.uniform(-0.025, 0.025, 2), 3.0 * t), 60.0)
    assert spinning == pytest.approx(params.loop_time, abs=0.05)
    circling = run(lambda t: (0.8 * math.cos(0.5 * t), 0.8 * math.sin(0.5 * t), 0.5 * t), 60.0)
    assert circling == pytest.approx(params.loop_time, abs=0.05)
    assert run(lambda t: (0.2 * t, 0.0, 0.0), 45.0) is None
    assert run(lambda t: (0.015 * t, 0.0, 0.0), 60.0) is None
