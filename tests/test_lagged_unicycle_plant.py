"""The realistic plant: first-order velocity lag with acceleration limits."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_nav.scenario import load_robot_model, load_scenario
from drake_nav.simulation import simulate
from drake_nav.systems import LaggedUnicyclePlant

HUSKY = load_robot_model("husky_a200")


def _context(state, command):
    plant = LaggedUnicyclePlant(HUSKY)
    context = plant.CreateDefaultContext()
    context.SetContinuousState(state)
    plant.get_input_port().FixValue(context, command)
    return plant, context


def test_starts_at_rest_at_the_initial_pose():
    plant = LaggedUnicyclePlant(HUSKY, initial_pose=[1.0, 2.0, 0.5])
    context = plant.CreateDefaultContext()
    np.testing.assert_array_equal(plant.GetOutputPort("pose").Eval(context), [1, 2, 0.5])
    np.testing.assert_array_equal(plant.GetOutputPort("velocity").Eval(context), [0, 0])


def test_small_steps_follow_the_lag():
    plant, context = _context([0, 0, 0, 0.5, 0.0], [0.52, 0.05])
    derivatives = plant.EvalTimeDerivatives(context).CopyToVector()
    tau = HUSKY.velocity_lag
    np.testing.assert_allclose(derivatives, [0.5, 0.0, 0.0, 0.02 / tau, 0.05 / tau])


def test_large_steps_are_acceleration_limited_and_commands_saturated():
    plant, context = _context([0, 0, np.pi / 2, 0.0, 0.0], [5.0, -9.0])
    derivatives = plant.EvalTimeDerivatives(context).CopyToVector()
    np.testing.assert_allclose(derivatives, [0.0, 0.0, 0.0, HUSKY.accel_max, -HUSKY.alpha_max],
                               atol=1e-15)


def test_velocity_settles_at_the_saturated_command():
    builder = DiagramBuilder()
    plant = builder.AddSystem(LaggedUnicyclePlant(HUSKY))
    source = builder.AddSystem(ConstantVectorSource([3.0, 1.0]))
    builder.Connect(source.get_output_port(), plant.get_input_port())
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(0.2)  # 1 m/s at 3 m/s^2 takes 1/3 s: still accelerating
    context = plant.GetMyContextFromRoot(simulator.get_context())
    assert plant.GetOutputPort("velocity").Eval(context)[0] == pytest.approx(0.6, abs=1e-3)
    simulator.AdvanceTo(3.0)
    np.testing.assert_allclose(plant.GetOutputPort("velocity").Eval(context), [1.0, 1.0],
                               atol=1e-6)


def test_realistic_plant_in_the_navigation_diagram():
    summary = simulate(load_scenario("lab_single_cube"), "pd", plant="realistic").summary
    assert summary["reached_goal"]
