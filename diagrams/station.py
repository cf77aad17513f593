"""The robot station: what the navigation stack talks to (SPEC §1, §8).

Ports, identical for the simulated and the hardware station:

* input ``command``: u = [v, ω] requested (m/s, rad/s), before saturation;
* output ``pose``: the robot's pose [x, y, θ] in the world frame (m, rad); in
  simulation this is the true state, used for scoring and logging;
* output ``velocity``: the applied, saturated [v, ω];
* output ``wheel_speeds``: [φ̇_r, φ̇_l] (rad/s).

On hardware (:class:`~drake_nav.hardware.HuskyLcmBridge`) ``pose`` is the latest
valid pose received, ``velocity`` the command published (re-saturated, zero while the
watchdog holds), and the pose measurements are on ``pose_measurement``
[x, y, θ, t_measured, valid] and ``pose_measurement_covariance`` (3×3, row-major).
"""

from pydrake.lcm import DrakeLcm
from pydrake.systems.framework import Diagram, DiagramBuilder

from drake_nav.hardware import HuskyLcmBridge
from drake_nav.scenario import Scenario
from drake_nav.systems import UnicyclePlant


def MakeRobotStation(scenario: Scenario, *, hardware: bool = False, lcm=None) -> Diagram:
    """The simulated robot (``hardware=False``) or the robot over LCM (``hardware=True``,
    on ``lcm``, a ``DrakeLcmInterface``; default: a ``DrakeLcm`` on LCM's default URL)."""
    if hardware:
        return HuskyLcmBridge(scenario.robot_model, lcm if lcm is not None else DrakeLcm(),
                              initial_pose=scenario.start)
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem(
        "plant", UnicyclePlant(scenario.robot_model, initial_pose=scenario.start)
    )
    builder.ExportInput(plant.get_input_port(), "command")
    for name in ("pose", "velocity", "wheel_speeds"):
        builder.ExportOutput(plant.GetOutputPort(name), name)
    station = builder.Build()
    station.set_name("station")
    return station
