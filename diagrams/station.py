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

import dataclasses as dc

from pydrake.lcm import DrakeLcm
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_nav.estimation import PoseSensor, scenario_sensor
from drake_nav.hardware import DEFAULT_SENSOR, HuskyLcmBridge
from drake_nav.scenario import Scenario
from drake_nav.simulation_config import SimulationConfig, resolve_simulation_config
from drake_nav.systems import LaggedUnicyclePlant, UnicyclePlant

#: Simulated plants: ``kinematic`` is eq. (7) with saturation (the governor's own model);
#: ``realistic`` adds the base's velocity lag and acceleration limits.
PLANTS = {"kinematic": UnicyclePlant, "realistic": LaggedUnicyclePlant}


def station_sensor(scenario: Scenario, *, hardware: bool = False) -> Scenario:
    """The scenario with the station's pose sensor: the scenario's ``sensor``, else the
    station's default — in simulation a perfect sensor (:func:`scenario_sensor`), on
    hardware the real robot's (:data:`~drake_nav.hardware.DEFAULT_SENSOR`). The
    controllers size their terminal zone to it."""
    if hardware and scenario.sensor is None:
        return dc.replace(scenario, sensor=DEFAULT_SENSOR)
    return scenario


def MakeRobotStation(
    scenario: Scenario,
    *,
    hardware: bool = False,
    config: SimulationConfig | None = None,
    lcm=None,
    plant: str | None = None,
    seed: int | None = None,
) -> Diagram:
    """The simulated robot (``hardware=False``: ``config.plant``, a model of PLANTS,
    and a pose sensor seeded by ``config.random_seed``) or the robot over LCM
    (``hardware=True``, on ``lcm``, a ``DrakeLcmInterface``; default: a ``DrakeLcm``
    on ``config.lcm_url``, else LCM's default URL). ``plant`` and ``seed``, when
    given, replace the config's (``resolve_simulation_config``)."""
    config = resolve_simulation_config(config, plant=plant, seed=seed)
    if hardware:
        if lcm is None:
            lcm = DrakeLcm(config.lcm_url) if config.lcm_url else DrakeLcm()
        return HuskyLcmBridge(scenario.robot_model, lcm, initial_pose=scenario.start,
                              frame=scenario.frame)
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem(
        "plant", PLANTS[config.plant](scenario.robot_model, initial_pose=scenario.start)
    )
    builder.ExportInput(plant.get_input_port(), "command")
    for name in ("pose", "velocity", "wheel_speeds"):
        builder.ExportOutput(plant.GetOutputPort(name), name)
    sensor = builder.AddNamedSystem("pose_sensor", PoseSensor(scenario_sensor(scenario),
                                                               config.random_seed))
    builder.Connect(plant.GetOutputPort("pose"), sensor.get_input_port())
    for name in ("pose_measurement", "pose_measurement_covariance"):
        builder.ExportOutput(sensor.GetOutputPort(name), name)
    for name, value in (("paused", [0.0]), ("base_status", [0.0, 0.0, 0.0, float("nan")])):
        source = builder.AddNamedSystem(name, ConstantVectorSource(value))
        builder.ExportOutput(source.get_output_port(), name)
    station = builder.Build()
    station.set_name("station")
    return station
