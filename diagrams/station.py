"""The robot station: what the navigation stack talks to (docs/design.md, docs/hardware.md).

Ports, identical for the simulated and the hardware station:

* input ``command``: u = [v, ω] requested (m/s, rad/s), before saturation;
* output ``pose``: the robot's pose [x, y, θ] in the world frame (m, rad); in
  simulation this is the true state, used for scoring and logging;
* output ``velocity``: the applied, saturated [v, ω];
* output ``wheel_speeds``: [φ̇_r, φ̇_l] (rad/s);
* output ``pose_measurement``: [x, y, θ, t_measured, valid], the last pose sample
  (world frame, m, rad), the time it was taken (s, the diagram's clock) and valid = 1
  if it can be used; a sample that does not arrive leaves it unchanged. In simulation
  a :class:`~drake_nav.estimation.PoseSensor` (the scenario's ``sensor``, seeded by
  ``seed``) makes it from the true pose;
* output ``pose_measurement_covariance``: its covariance R (3×3, row-major);
* output ``paused``: [1] while the mission is paused (the base's e-stop or lockout,
  a remote stop), else [0]; the governor holds q_v meanwhile. Always [0] in simulation;
* output ``base_status``: [estop, lockout, remote_stop, battery_voltage (V, NaN
  unknown)]; [0, 0, 0, NaN] in simulation.

On hardware (:class:`~drake_nav.hardware.HuskyLcmBridge`) ``pose`` is the latest
valid pose received, ``velocity`` the command published (re-saturated, zero while the
watchdog holds or while paused; the measured twist when the poses carry one), and the
pose measurements are the messages received, in the scenario's ``frame`` only.
"""

from pydrake.lcm import DrakeLcm
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_nav.estimation import PoseSensor, scenario_sensor
from drake_nav.hardware import HuskyLcmBridge
from drake_nav.options import check_choice
from drake_nav.scenario import Scenario
from drake_nav.systems import LaggedUnicyclePlant, UnicyclePlant

#: Simulated plants: ``kinematic`` is eq. (7) with saturation (the governor's own model);
#: ``realistic`` adds the base's velocity lag and acceleration limits.
PLANTS = {"kinematic": UnicyclePlant, "realistic": LaggedUnicyclePlant}


def MakeRobotStation(
    scenario: Scenario,
    *,
    hardware: bool = False,
    plant: str = "kinematic",
    seed: int = 0,
    lcm=None,
) -> Diagram:
    """The simulated robot (``hardware=False``, with the ``plant`` model of PLANTS and a
    pose sensor seeded by ``seed``) or the robot over LCM (``hardware=True``, on
    ``lcm``, a ``DrakeLcmInterface``; default: a ``DrakeLcm`` on LCM's default URL)."""
    check_choice(plant, PLANTS, "plant")
    if hardware:
        return HuskyLcmBridge(scenario.robot_model, lcm if lcm is not None else DrakeLcm(),
                              initial_pose=scenario.start, frame=scenario.frame)
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem(
        "plant", PLANTS[plant](scenario.robot_model, initial_pose=scenario.start)
    )
    builder.ExportInput(plant.get_input_port(), "command")
    for name in ("pose", "velocity", "wheel_speeds"):
        builder.ExportOutput(plant.GetOutputPort(name), name)
    sensor = builder.AddNamedSystem("pose_sensor", PoseSensor(scenario_sensor(scenario), seed))
    builder.Connect(plant.GetOutputPort("pose"), sensor.get_input_port())
    for name in ("pose_measurement", "pose_measurement_covariance"):
        builder.ExportOutput(sensor.GetOutputPort(name), name)
    for name, value in (("paused", [0.0]), ("base_status", [0.0, 0.0, 0.0, float("nan")])):
        source = builder.AddNamedSystem(name, ConstantVectorSource(value))
        builder.ExportOutput(source.get_output_port(), name)
    station = builder.Build()
    station.set_name("station")
    return station
