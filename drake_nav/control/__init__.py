"""The control law and the robot's kinematics, without Drake: one home for each.

:mod:`.polar` is the posture stabilizer's law (gains, both zones, the Lyapunov
function); :mod:`.kinematics` the angle wrap, input saturation and wheel speeds. The
stabilizer system (``drake_nav.systems.polar_stabilizer``), the governor's prediction
(``drake_nav.governor.safety_margin``), the plants and the estimator use these.
"""

from drake_nav.control.kinematics import clip, saturate, wheel_speeds, wrap_angle
from drake_nav.control.polar import (MIN_TERMINAL_RADIUS, TERMINAL_NOISE_FACTOR,
                                     StabilizerGains, lyapunov, polar_control,
                                     polar_coordinates, polar_law, terminal_law)

__all__ = [
    "MIN_TERMINAL_RADIUS", "TERMINAL_NOISE_FACTOR", "StabilizerGains", "clip", "lyapunov",
    "polar_control", "polar_coordinates", "polar_law", "saturate", "terminal_law",
    "wheel_speeds", "wrap_angle",
]
