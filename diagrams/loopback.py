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

#: The fake Husky's end of the links, when they are faulty.
ROBOT_SIDE = "_AT_ROBOT"


def MakeLcmLoopbackDiagram(
    scenario: Scenario,
    method: str = "veshp+erg",
    *,
    lcm=None,
    seed: int = 0,
    log_period: float = 0.01,
    meshcat=None,
    faults=(),
    plant: str = "kinematic",
    latency: float = 0.0,
    estops=(),
    lockouts=(),
    perception: str | None = None,
) -> Diagram:
    """``method`` on ``scenario`` over ``lcm`` (default: a new ``DrakeLcm("memq://")``,
    which never leaves the process). The fake Husky's pose sensor is the scenario's
    (``sensor``), or :data:`~drake_nav.hardware.DEFAULT_SENSOR`; ``seed`` seeds it.
    ``meshcat``: see :func:`~diagrams.navigation.MakeNavigationDiagram`. ``faults``:
    :class:`~drake_nav.hardware.faults.LinkFault` s on the links between the fake
    Husky and the bridge. ``plant`` (``kinematic`` or ``realistic``), ``latency`` (s,
    its poses') and ``estops``, ``lockouts`` ((start, end) s windows of its status):
    see :class:`~drake_nav.hardware.FakeHusky`. ``perception``: see
    MakeNavigationDiagram (the hardware station's: ``oracle``)."""
    lcm = DrakeLcm("memq://") if lcm is None else lcm
    builder = DiagramBuilder()
    builder.AddNamedSystem("navigation", MakeNavigationDiagram(
        scenario, method, hardware=True, lcm=lcm, log_period=log_period, meshcat=meshcat,
        perception=perception))
    side = ROBOT_SIDE if faults else ""
    robot = builder.AddNamedSystem("fake_husky", FakeHusky(
        scenario.robot_model, lcm, initial_pose=scenario.start, sensor=scenario.sensor,
        seed=seed, command_channel=COMMAND_CHANNEL + side, pose_channel=POSE_CHANNEL + side,
        plant=plant, latency=latency, frame=scenario.frame, estops=estops, lockouts=lockouts))
    if faults:
        for link, lcm_type, source, target in (
                ("pose", husky_pose_t, POSE_CHANNEL + side, POSE_CHANNEL),
                ("command", husky_command_t, COMMAND_CHANNEL, COMMAND_CHANNEL + side)):
            builder.AddNamedSystem(f"{link}_link", LcmFaultInjector(
                lcm, lcm_type, source, target, [f for f in faults if f.link == link]))
    LogVectorOutput(robot.GetOutputPort("true_pose"), builder, log_period).set_name(
        "true_pose_log")
    diagram = builder.Build()
    diagram.set_name(f"lcm_loopback[{method}]")
    return diagram
