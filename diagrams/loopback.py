"""The hardware diagram against the fake Husky, in one process (``--via-lcm``).

The navigation diagram with the hardware station (the Husky LCM bridge), and a
:class:`~drake_nav.hardware.FakeHusky` on the same LCM: every command and every pose
goes through LCM messages, as on the robot. Named subsystems: ``navigation`` (see
:func:`~diagrams.navigation.MakeNavigationDiagram`), ``fake_husky``, and
``true_pose_log`` (the fake Husky's true pose, sampled every ``log_period`` s, for
the referee).
"""

from pydrake.lcm import DrakeLcm
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from diagrams.navigation import MakeNavigationDiagram
from drake_nav.hardware import FakeHusky
from drake_nav.scenario import Scenario


def MakeLcmLoopbackDiagram(
    scenario: Scenario,
    method: str = "pd",
    *,
    lcm=None,
    seed: int = 0,
    log_period: float = 0.01,
    meshcat=None,
) -> Diagram:
    """``method`` on ``scenario`` over ``lcm`` (default: a new ``DrakeLcm("memq://")``,
    which never leaves the process). The fake Husky's pose sensor is the scenario's
    (``sensor``), or :data:`~drake_nav.hardware.DEFAULT_SENSOR`; ``seed`` seeds it.
    ``meshcat``: see :func:`~diagrams.navigation.MakeNavigationDiagram`."""
    lcm = DrakeLcm("memq://") if lcm is None else lcm
    builder = DiagramBuilder()
    builder.AddNamedSystem("navigation", MakeNavigationDiagram(
        scenario, method, hardware=True, lcm=lcm, log_period=log_period, meshcat=meshcat))
    robot = builder.AddNamedSystem("fake_husky", FakeHusky(
        scenario.robot_model, lcm, initial_pose=scenario.start, sensor=scenario.sensor,
        seed=seed))
    LogVectorOutput(robot.GetOutputPort("true_pose"), builder, log_period).set_name(
        "true_pose_log")
    diagram = builder.Build()
    diagram.set_name(f"lcm_loopback[{method}]")
    return diagram
