"""The differential-drive robot as a kinematic unicycle (paper eq. 7)."""

import math

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import BasicVector_, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_nav.control.kinematics import clip, saturate, wheel_speeds

__all__ = ["UnicyclePlant", "UnicyclePlant_", "saturate", "wheel_speeds"]


# The base's saturation and wheel kinematics (drake_nav.control.kinematics).
_clip = clip


@TemplateSystem.define("UnicyclePlant_", T_list=[float, AutoDiffXd])
def UnicyclePlant_(T):
    class Impl(LeafSystem_[T]):
        """ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω, with u = [v, ω] saturated at the robot's
        limits, as a velocity-controlled base does.

        Input ``command``: [v, ω] requested (m/s, rad/s), before saturation.
        Continuous state: pose q = [x, y, θ] in the world frame (m, m, rad); θ is not
        wrapped, so the state is continuous.
        Outputs ``pose`` (q), ``velocity`` (the applied, saturated [v, ω]) and
        ``wheel_speeds`` [φ̇_r, φ̇_l] (rad/s) = (v ± ω·track/2) / wheel_radius.
        """

        def _construct(self, robot, initial_pose=(0.0, 0.0, 0.0), converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.robot = robot
            self._limits = (float(robot.v_max), float(robot.omega_max))
            self._command = self.DeclareVectorInputPort("command", 2)
            state = self.DeclareContinuousState(BasicVector_[T](np.asarray(initial_pose, float)))
            self.DeclareStateOutputPort("pose", state)
            # Functions of the command alone (not recomputed at the integrator's stages).
            command = {self._command.ticket()}
            self.DeclareVectorOutputPort("velocity", 2, self._calc_velocity,
                                         prerequisites_of_calc=command)
            self.DeclareVectorOutputPort("wheel_speeds", 2, self._calc_wheel_speeds,
                                         prerequisites_of_calc=command)

        def _construct_copy(self, other, converter=None):
            initial = other.CreateDefaultContext().get_continuous_state_vector().CopyToVector()
            Impl._construct(self, other.robot, initial, converter=converter)

        def applied_velocity(self, context):
            """[v, ω] after saturation, for the command on the input port."""
            return saturate(self.robot, *self._command.Eval(context).tolist())

        def DoCalcTimeDerivatives(self, context, derivatives):
            # applied_velocity's numbers, without its array (twice per integrator step).
            theta = context.get_continuous_state_vector().GetAtIndex(2)
            v, omega = self._command.Eval(context).tolist()
            v, omega = _clip(v, self._limits[0]), _clip(omega, self._limits[1])
            if T is float:  # Python floats and math (numpy scalars cost more)
                derivatives.SetFromVector([v * math.cos(theta), v * math.sin(theta), omega])
                return
            derivatives.SetFromVector(np.array([v * np.cos(theta), v * np.sin(theta), omega]))

        def _calc_velocity(self, context, output):
            output.SetFromVector(self.applied_velocity(context))

        def _calc_wheel_speeds(self, context, output):
            output.SetFromVector(wheel_speeds(self.robot, *self.applied_velocity(context)))

    return Impl


UnicyclePlant = UnicyclePlant_[None]
