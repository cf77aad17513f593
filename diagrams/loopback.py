"""The hardware diagram against the fake Husky, in one process (``--via-lcm``).

The navigation diagram with the hardware station (the Husky LCM bridge), and a
:class:`~drake_nav.hardware.FakeHusky` on the same LCM: every command and every pose
goes through LCM messages, as on the robot. Named subsystems: ``navigation`` (see
:func:`~diagrams.navigation.MakeNavigationDiagram`), ``fake_husky``, and
``true_pose_log`` (the fake Husky's true pose, sampled every ``log_period`` s, for
the referee); with ``faults``, also ``pose_link`` and ``command_link``
(:class:`~drake_nav.hardware.faults.LcmFaultInjector`): the fake Husky then talks on
``HUSKY_POSE_AT_ROBOT`` and ``HUSKY_COMMAND_AT_ROBOT``, and the links relay those to
and from the bridge's channels, faults applied.
"""

from pydrake.lcm import DrakeLcm
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from diagrams.navigation import MakeNavigationDiagram
from drake_nav.hardware import COMMAND_CHANNEL, POSE_CHANNEL, FakeHusky
from drake_nav.hardware.faults import LcmFaultInjector
from drake_nav.hardware.lcmtypes import husky_command_t, husky_pose_t
from drake_nav.scenario import Scenario
from drake_nav.simulation_config import SimulationConfig, resolve_simulation_config

#: The fake Husky's end of the links, when they are faulty.
ROBOT_SIDE = "_AT_ROBOT"


def MakeLcmLoopbackDiagram(
    scenario: Scenario,
    method: str = "veshp+erg",
    *,
    config: SimulationConfig | None = None,
    lcm=None,
    meshcat=None,
    faults=(),
    latency: float = 0.0,
    estops=(),
    lockouts=(),
    seed: int | None = None,
    log_period: float | None = None,
    plant: str | None = None,
    perception: str | None = None,
) -> Diagram:
    """``method`` on ``scenario`` over ``lcm`` (default: a new ``DrakeLcm`` on
    ``config.lcm_url``, else ``memq://``, which never leaves the process), simulated
    as ``config`` says (:class:`~drake_nav.simulation_config.SimulationConfig`): the
    fake Husky's base is its ``plant`` and its pose sensor, the scenario's
    (``sensor``) or :data:`~drake_nav.hardware.DEFAULT_SENSOR`, is seeded by its
    ``random_seed``; its ``perception``: see MakeNavigationDiagram (the hardware
    station's: ``oracle``). ``seed``, ``log_period``, ``plant`` and ``perception``,
    when given, replace the config's. ``meshcat``: see
    :func:`~diagrams.navigation.MakeNavigationDiagram`. ``faults``:
    :class:`~drake_nav.hardware.faults.LinkFault` s on the links between the fake
    Husky and the bridge. ``latency`` (s, its poses') and ``estops``, ``lockouts``
    ((start, end) s windows of its status): see :class:`~drake_nav.hardware.FakeHusky`."""
    config = resolve_simulation_config(config, seed=seed, log_period=log_period, plant=plant,
                                       perception=perception)
    if lcm is None:
        lcm = DrakeLcm(config.lcm_url or "memq://")
    builder = DiagramBuilder()
    builder.AddNamedSystem("navigation", MakeNavigationDiagram(
        scenario, method, config=config, hardware=True, lcm=lcm, meshcat=meshcat))
    side = ROBOT_SIDE if faults else ""
    robot = builder.AddNamedSystem("fake_husky", FakeHusky(
        scenario.robot_model, lcm, initial_pose=scenario.start, sensor=scenario.sensor,
        seed=config.random_seed, command_channel=COMMAND_CHANNEL + side,
        pose_channel=POSE_CHANNEL + side, plant=config.plant, latency=latency,
        frame=scenario.frame, estops=estops, lockouts=lockouts))
    if faults:
        for link, lcm_type, source, target in (
                ("pose", husky_pose_t, POSE_CHANNEL + side, POSE_CHANNEL),
                ("command", husky_command_t, COMMAND_CHANNEL, COMMAND_CHANNEL + side)):
            builder.AddNamedSystem(f"{link}_link", LcmFaultInjector(
                lcm, lcm_type, source, target, [f for f in faults if f.link == link]))
    LogVectorOutput(robot.GetOutputPort("true_pose"), builder, config.log_period).set_name(
        "true_pose_log")
    diagram = builder.Build()
    diagram.set_name(f"lcm_loopback[{method}]")
    return diagram
