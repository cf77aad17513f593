import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd

from drake_nav.scenario import load_robot_model
from drake_nav.systems import UnicyclePlant, UnicyclePlant_

HUSKY = load_robot_model("husky_a200")


def _plant_context(pose, command):
    plant = UnicyclePlant(HUSKY, initial_pose=pose)
    context = plant.CreateDefaultContext()
    plant.get_input_port().FixValue(context, command)
    return plant, context


def test_derivatives_follow_eq7():
    plant, context = _plant_context([1.0, 2.0, np.pi / 3], [0.5, -0.7])
    derivatives = plant.EvalTimeDerivatives(context).CopyToVector()
    np.testing.assert_allclose(
        derivatives, [0.5 * np.cos(np.pi / 3), 0.5 * np.sin(np.pi / 3), -0.7], atol=1e-15
    )


@pytest.mark.parametrize(
    "command, applied",
    [([3.0, 0.0], [1.0, 0.0]), ([-3.0, 5.0], [-1.0, 2.0]), ([0.2, -9.0], [0.2, -2.0])],
)
def test_inputs_saturate_at_the_robot_limits(command, applied):
    plant, context = _plant_context([0.0, 0.0, 0.0], command)
    np.testing.assert_allclose(plant.GetOutputPort("velocity").Eval(context), applied)
    derivatives = plant.EvalTimeDerivatives(context).CopyToVector()
    np.testing.assert_allclose(derivatives, [applied[0], 0.0, applied[1]], atol=1e-15)


def test_wheel_speeds():
    plant, context = _plant_context([0.0, 0.0, 0.0], [0.5, 1.0])
    right, left = plant.GetOutputPort("wheel_speeds").Eval(context)
    half = HUSKY.track / 2
    assert right == pytest.approx((0.5 + half) / HUSKY.wheel_radius)
    assert left == pytest.approx((0.5 - half) / HUSKY.wheel_radius)


def test_pose_output_is_the_state():
    plant, context = _plant_context([4.0, -3.0, 0.25], [0.0, 0.0])
    np.testing.assert_array_equal(plant.GetOutputPort("pose").Eval(context), [4.0, -3.0, 0.25])


def test_scalar_conversion_to_autodiff():
    plant = UnicyclePlant(HUSKY, initial_pose=[0.0, 0.0, 0.3])
    ad_plant = plant.ToAutoDiffXd()
    assert isinstance(ad_plant, UnicyclePlant_[AutoDiffXd])
    context = ad_plant.CreateDefaultContext()
    ad_plant.get_input_port().FixValue(context, np.array([AutoDiffXd(0.4, [1.0, 0.0]),
                                                         AutoDiffXd(0.1, [0.0, 1.0])]))
    xdot = ad_plant.EvalTimeDerivatives(context).CopyToVector()
    # d(xdot)/dv = cos(theta): the linearization a model-based controller needs.
    assert xdot[0].derivatives()[0] == pytest.approx(np.cos(0.3))
    assert xdot[2].derivatives()[1] == pytest.approx(1.0)
