"""The simulation diagram: station + navigation stack + loggers (SPEC §1).

A method is ``[PLANNER+]CONTROLLER``: the planner is ``veshp`` or, when omitted, the
straight line to each goal; the controller is ``pd`` (the polar stabilizer alone,
driven to each waypoint in turn — the paper's "PD" baseline) or ``erg``.

Named subsystems (``diagram.GetSubsystemByName``): ``station``, ``goal_sequencer``,
``planner``, ``waypoint_selector``, ``stabilizer``, and the loggers ``pose_log`` (the
station's pose), ``command_log`` (the stabilizer's unsaturated command) and
``reference_log`` (the reference the stabilizer tracks), all sampled every
``log_period`` s.
"""

from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from diagrams.station import MakeRobotStation
from drake_nav.errors import InputError
from drake_nav.planning import StraightLinePlanner, VeshpPlanner
from drake_nav.scenario import Scenario
from drake_nav.systems import GoalSequencer, PlannerSystem, PolarStabilizer, WaypointSelector

#: VESHP paths keep this margin (m) beyond the robot radius from the modelled
#: obstacles and the walls: the stabilizer does not follow the segments exactly (it
#: curves as it turns at a waypoint), and with no margin veshp+pd grazed the inflated
#: corners by ~1 mm on construction_site. A start or goal inside the margin (but
#: clear of the robot radius) is joined to the free space by a short segment.
VESHP_CLEARANCE = 0.05


def _veshp_planner(scenario):
    return VeshpPlanner.from_scenario(scenario, clearance=VESHP_CLEARANCE,
                                      snap=VESHP_CLEARANCE)


#: Planner factories: scenario -> object with ``plan(start_xy, goal_xy) -> Path``.
PLANNERS = {
    "direct": lambda scenario: StraightLinePlanner(),
    "veshp": _veshp_planner,
}
CONTROL_PERIOD = 1 / 40  # s: the paper's 40 Hz governor; every discrete system runs at it


def _wire_pd(builder, scenario, pose, selector):
    """pd: the stabilizer tracks the waypoint itself, and the robot must reach it.
    Returns the port of the reference the stabilizer tracks."""
    builder.Connect(pose, selector.GetInputPort("tracked_pose"))
    return selector.GetOutputPort("local_goal")


#: Controller wiring: (builder, scenario, pose port, waypoint selector) -> the port of
#: the reference q_v the stabilizer tracks. Each also connects the selector's
#: ``tracked_pose``.
CONTROLLERS = {"pd": _wire_pd}
METHODS = tuple(
    c if p == "direct" else f"{p}+{c}" for p in PLANNERS for c in CONTROLLERS
)


def parse_method(method: str) -> tuple[str, str]:
    """``"veshp+erg"`` -> (``"veshp"``, ``"erg"``); ``"pd"`` -> (``"direct"``, ``"pd"``)."""
    if method not in METHODS:
        raise InputError(f"unknown method {method!r} (choose from {', '.join(METHODS)})",
                         field="--method")
    planner, _, controller = method.rpartition("+")
    return planner or "direct", controller


def MakeNavigationDiagram(
    scenario: Scenario,
    method: str = "pd",
    *,
    hardware: bool = False,
    log_period: float = 0.01,
    goal_request: bool = False,
) -> Diagram:
    """The closed loop of ``method`` on ``scenario``; logs at 1/``log_period`` Hz.

    With ``goal_request``, the planner's goal comes from the diagram's input port
    ``goal_request`` [x, y] (world, m) instead of the scenario's goal sequence: the
    planner plans whenever the value on that port changes."""
    planner_name, controller = parse_method(method)
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", MakeRobotStation(scenario, hardware=hardware))
    pose = station.GetOutputPort("pose")

    # The robot is where the controller believes it is within this radius, so it
    # advances once within half the scoring tolerance of the goal.
    goals = builder.AddNamedSystem(
        "goal_sequencer",
        GoalSequencer(scenario.goals, 0.5 * scenario.goal_tolerance, CONTROL_PERIOD),
    )
    planner = builder.AddNamedSystem(
        "planner", PlannerSystem(PLANNERS[planner_name](scenario), CONTROL_PERIOD)
    )
    selector = builder.AddNamedSystem(
        "waypoint_selector", WaypointSelector(scenario.goal_tolerance, CONTROL_PERIOD)
    )
    stabilizer = builder.AddNamedSystem("stabilizer", PolarStabilizer())
    builder.Connect(pose, goals.GetInputPort("pose"))
    if goal_request:
        builder.ExportInput(planner.GetInputPort("goal"), "goal_request")
    else:
        builder.Connect(goals.GetOutputPort("goal"), planner.GetInputPort("goal"))
    builder.Connect(pose, planner.GetInputPort("pose"))
    builder.Connect(planner.GetOutputPort("path"), selector.GetInputPort("path"))
    builder.Connect(pose, stabilizer.GetInputPort("pose"))
    builder.Connect(stabilizer.GetOutputPort("command"), station.GetInputPort("command"))

    reference = CONTROLLERS[controller](builder, scenario, pose, selector)
    builder.Connect(reference, stabilizer.GetInputPort("reference"))

    for name, port in (
        ("pose_log", pose),
        ("command_log", stabilizer.GetOutputPort("command")),
        ("reference_log", reference),
    ):
        LogVectorOutput(port, builder, log_period).set_name(name)
    diagram = builder.Build()
    diagram.set_name(f"navigation[{method}]")
    return diagram
