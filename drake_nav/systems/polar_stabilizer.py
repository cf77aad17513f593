"""The polar-coordinate posture stabilizer as a Drake system (paper §4.1).

The law, its gains and its terminal zone are in :mod:`drake_nav.control.polar`
(shared with the governor's prediction); the names are re-exported here.
"""

from pydrake.systems.framework import LeafSystem

from drake_nav.control.kinematics import wrap_angle
from drake_nav.control.polar import StabilizerGains, lyapunov, polar_control

__all__ = ["PolarStabilizer", "StabilizerGains", "lyapunov", "polar_control", "wrap_angle"]


class PolarStabilizer(LeafSystem):
    """Drives the robot's pose to the applied reference q_v.

    Inputs ``pose`` q = [x, y, θ] and ``reference`` q_v = [x_v, y_v, θ_v] (world frame,
    m and rad). Output ``command`` u = [v, ω] (m/s, rad/s), unsaturated; a direct
    feedthrough of both inputs with no state.
    """

    def __init__(self, gains: StabilizerGains = StabilizerGains()):
        super().__init__()
        self.gains = gains
        self._pose = self.DeclareVectorInputPort("pose", 3)
        self._reference = self.DeclareVectorInputPort("reference", 3)
        # A function of the inputs only (not of time): Drake caches it across the
        # integrator's stages, which change only the plant's state and the time.
        self.DeclareVectorOutputPort("command", 2, self._calc_command,
                                     prerequisites_of_calc={self.all_input_ports_ticket()})

    def _calc_command(self, context, output):
        # Python floats: the law's scalar math is slower on numpy's.
        q = self._pose.Eval(context).tolist()
        q_v = self._reference.Eval(context).tolist()
        output.SetFromVector(polar_control(*q, *q_v, self.gains))
