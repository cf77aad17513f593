"""What the stack knows of the world: the sensed map, or the oracle (docs/perception.md).

``lidar``: a :class:`~drake_nav.systems.LidarSensor` scans the true world (every
obstacle, unmodelled ones included) from the true pose, and an
:class:`~drake_nav.systems.ObstacleMapper` turns the scans and the ekf's estimate into
the modelled map plus detections. The governor and the waypoint selector read the
mapper's ``obstacles``; the planner replans round its ``detections``.

``oracle``: the paper's assumption (Table 1): the governor and the selector know every
obstacle from t = 0, the planner only the modelled ones, until the governor stalls
(:class:`~drake_nav.systems.ObstacleHandover`, wired in diagrams/navigation.py).
"""

from __future__ import annotations

import dataclasses as dc

from pydrake.common.value import AbstractValue
from pydrake.systems.primitives import ConstantValueSource

from drake_nav.errors import InputError
from drake_nav.geometry import ObstacleSet
from drake_nav.scenario import Scenario

PERCEPTIONS = ("lidar", "oracle")


@dc.dataclass
class PerceptionPorts:
    """``obstacles``: the port of the obstacles the stack knows (abstract ObstacleSet);
    ``detections``: the port of the obstacles sensed at run time (abstract list of
    Obstacle), or None (oracle)."""

    obstacles: object
    detections: object | None = None


def check_perception(perception: str, field: str = "--perception") -> str:
    if perception not in PERCEPTIONS:
        raise InputError(f"unknown perception {perception!r} (choose from "
                         f"{', '.join(PERCEPTIONS)})", field=field)
    return perception


def lidar_config(scenario: Scenario):
    """The scenario's ``lidar`` block, else its robot model's; an InputError if neither
    has one."""
    config = scenario.lidar or scenario.robot_model.lidar
    if config is None:
        raise InputError(f"robot {scenario.robot.model!r} has no lidar block: use "
                         "--perception oracle", field="lidar")
    return config


def AddPerception(builder, scenario: Scenario, perception: str, true_pose, ekf, *,
                  seed: int) -> PerceptionPorts:
    """Adds ``lidar`` (systems ``lidar`` and ``obstacle_mapper``) or ``oracle``
    (``obstacles``, a constant) perception; ``true_pose`` is the station's pose (what
    the laser scans from); the ``ekf``'s estimate and its standard deviations tell the
    mapper where the scan was taken, and how sure that is."""
    check_perception(perception, "perception")
    if perception == "oracle":
        source = builder.AddNamedSystem("obstacles", ConstantValueSource(
            AbstractValue.Make(ObstacleSet(scenario.obstacles))))
        return PerceptionPorts(source.get_output_port())
    from drake_nav.systems import LidarSensor, ObstacleMapper

    config = lidar_config(scenario)
    lidar = builder.AddNamedSystem("lidar", LidarSensor(config, scenario.obstacles, seed))
    builder.Connect(true_pose, lidar.GetInputPort("pose"))
    from drake_nav.estimation import scenario_sensor
    from drake_nav.estimation.ekf import sensor_resting_std

    # What the filter at rest achieves is not "unsure" (MapperSettings.position_floor).
    floor = sensor_resting_std(scenario_sensor(scenario))
    mapper = builder.AddNamedSystem("obstacle_mapper", ObstacleMapper(
        config, scenario.modelled_obstacles, scenario.robot_model.radius,
        position_floor=float(floor)))
    builder.Connect(lidar.GetOutputPort("scan"), mapper.GetInputPort("scan"))
    for name, port in (("pose", "estimated_pose"), ("position_std", "position_std"),
                       ("heading_std", "heading_std")):
        builder.Connect(ekf.GetOutputPort(port), mapper.GetInputPort(name))
    return PerceptionPorts(mapper.GetOutputPort("obstacles"),
                           mapper.GetOutputPort("detections"))
