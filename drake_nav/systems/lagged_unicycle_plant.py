"""A more realistic base: the unicycle with a lagged, acceleration-limited velocity."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_nav.control.kinematics import clip as _clip, wheel_speeds


class LaggedUnicyclePlant(LeafSystem):
    """Eq. (7) driven by the base's actual velocity (v, ω), which follows the saturated
    command through a first-order lag with acceleration limits:

        v̇ = clip((sat(v_cmd) − v) / τ, ±accel_max),  ω̇ = clip((sat(ω_cmd) − ω) / τ, ±alpha_max)

    with τ = ``robot.velocity_lag``. The governor's prediction assumes the kinematic model,
    so this plant is the model mismatch the robustness margins must absorb.

    Same ports as :class:`~drake_nav.systems.UnicyclePlant`: input ``command`` [v, ω];
    outputs ``pose`` [x, y, θ], ``velocity`` (the actual [v, ω], not the command),
    ``wheel_speeds``. Continuous state [x, y, θ, v, ω], starting at rest.
    """

    def __init__(self, robot, initial_pose=(0.0, 0.0, 0.0)):
        super().__init__()
        self.robot = robot
        self._command = self.DeclareVectorInputPort("command", 2)
        self.DeclareContinuousState(BasicVector(np.r_[np.asarray(initial_pose, float), 0, 0]))
        self.DeclareVectorOutputPort("pose", 3, self._calc_pose, {self.xc_ticket()})
        self.DeclareVectorOutputPort("velocity", 2, self._calc_velocity, {self.xc_ticket()})
        self.DeclareVectorOutputPort("wheel_speeds", 2, self._calc_wheel_speeds,
                                     {self.xc_ticket()})

    def _state(self, context):
        return context.get_continuous_state_vector().CopyToVector()

    def DoCalcTimeDerivatives(self, context, derivatives):
        # Python floats (numpy scalars cost more); the trigonometry stays numpy's.
        _, _, theta, v, omega = context.get_continuous_state_vector().value().tolist()
        v_cmd, omega_cmd = self._command.Eval(context).tolist()
        robot, tau = self.robot, self.robot.velocity_lag
        v_dot = _clip((_clip(v_cmd, robot.v_max) - v) / tau, robot.accel_max)
        omega_dot = _clip((_clip(omega_cmd, robot.omega_max) - omega) / tau, robot.alpha_max)
        derivatives.SetFromVector([v * np.cos(theta), v * np.sin(theta), omega, v_dot, omega_dot])

    def _calc_pose(self, context, output):
        output.SetFromVector(self._state(context)[:3])

    def _calc_velocity(self, context, output):
        output.SetFromVector(self._state(context)[3:])

    def _calc_wheel_speeds(self, context, output):
        output.SetFromVector(wheel_speeds(self.robot, *self._state(context)[3:]))
