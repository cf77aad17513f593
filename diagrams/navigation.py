"""The simulation diagram: station + navigation stack + loggers (docs/design.md).

A method is ``[PLANNER+]CONTROLLER``: the planner is ``veshp`` or, when omitted, the
straight line to each goal; the controller is ``pd`` (the polar stabilizer alone,
driven to each waypoint in turn — the paper's "PD" baseline), ``erg`` or ``nmpc``
(receding-horizon optimal control, which outputs the command itself: no stabilizer).

Named subsystems (``diagram.GetSubsystemByName``): ``station``, ``ekf``,
``goal_sequencer``, ``planner``, ``waypoint_selector``, ``stabilizer`` (or ``nmpc``),
and the loggers ``pose_log`` (the station's pose), ``estimate_log`` (the ekf's q̂),
``command_log`` (the unsaturated command) and ``reference_log`` (the reference the
stabilizer tracks; NMPC's local goal), all sampled every ``log_period`` s; with ``erg``
also ``governor``, ``obstacles`` and the governor's ``margins_log``, ``dsm_log``,
``stuck_log`` (sampled at ``CONTROL_PERIOD``). The controllers' update wall times are
in their ``update_log`` (the governor's, NMPC's), outside the Context.

The loop is closed on the estimate (paper Fig. 2): the goal sequencer, planner,
waypoint selector, controller and stabilizer read the ekf's ``estimated_pose``, never
the station's ``pose``, which only the loggers (the referee) read.
"""

import dataclasses as dc
import functools

import math

import numpy as np

from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from diagrams.estimation import AddPoseEstimator
from diagrams.perception import AddPerception, check_perception
from diagrams.station import MakeRobotStation, station_sensor
from drake_nav.errors import InputError
from drake_nav.estimation import scenario_sensor
from drake_nav.governor.parameters import governor_parameters, with_profile
from drake_nav.nmpc import NmpcParameters
from drake_nav.planning import (FallbackPlanner, FreeStartPlanner, StraightLinePlanner,
                                VeshpPlanner)
from drake_nav.scenario import Scenario, validate_scenario
from drake_nav.simulation_config import SimulationConfig, resolve_simulation_config
from drake_nav.systems import (
    ExplicitReferenceGovernor,
    GoalSequencer,
    NmpcController,
    ObstacleHandover,
    PlannerSystem,
    PolarStabilizer,
    StabilizerGains,
    WaypointSelector,
)
from drake_nav.visualization.meshcat_drawer import MeshcatNavigationDrawer

def _veshp(scenario, clearance, speed=None):
    """VESHP with one clearance (m), or the first of several (widest first) that has a
    path, or with a ``speed`` model the quickest route's widest
    (:class:`~drake_nav.planning.FallbackPlanner`). A start inside a wider margin
    moves on to a narrower clearance (:class:`~drake_nav.planning.FreeStartPlanner`);
    a goal inside it, and a start inside the narrowest, are joined to the free space."""
    if isinstance(clearance, (int, float)):
        return VeshpPlanner.from_scenario(scenario, clearance=clearance, snap=clearance)
    narrowest = min(clearance)

    def make(c):
        strict = VeshpPlanner.from_scenario(scenario, clearance=c)
        snapped = strict.with_snap(c)
        return snapped if c == narrowest else FreeStartPlanner(strict, snapped)
    return FallbackPlanner(make, clearance, speed)


def planning_scenario(scenario: Scenario, controller: str) -> Scenario:
    """The scenario the planner sees: its bounds narrowed so that, shrunk by the robot
    radius (as the planner does, plus its clearance), they are at least
    :func:`bounds_margin` in: the path then keeps its clearance from the bounds
    tightened by that, as from the obstacles."""
    inside = bounds_margin(scenario, controller)
    shrink = np.maximum(0.0, np.asarray(inside, float) - scenario.robot_model.radius)
    if not shrink.any():
        return scenario
    lo, hi = np.asarray(scenario.bounds.min, float), np.asarray(scenario.bounds.max, float)
    return dc.replace(scenario, bounds=dc.replace(
        scenario.bounds, min=(lo + shrink).tolist(), max=(hi - shrink).tolist()))


#: Planner factories: (scenario, clearance, speed=None) -> an object with
#: ``plan(start_xy, goal_xy) -> Path``. ``clearance`` (m, or a sequence tried widest
#: first) is kept beyond the robot radius from the modelled obstacles and the walls
#: (:func:`waypoint_clearance`); a start or goal inside that margin (but clear of the
#: robot radius) is joined to the free space by a short segment; ``speed``
#: (:func:`reference_speed`, erg) chooses among the clearances by route. The scenario
#: is the :func:`planning_scenario` (its bounds tightened for the controller).
PLANNERS = {
    "direct": lambda scenario, clearance, speed=None: StraightLinePlanner(),
    "veshp": _veshp,
}
#: pd: the stabilizer does not follow the segments exactly (it curves as it turns at a
#: waypoint); with no margin veshp+pd grazed the inflated corners of construction_site
#: by ~1 mm, with 5 cm it keeps 5 cm.
PD_CLEARANCE = 0.05
#: nmpc keeps R + 2 cm + 4.5 cm from every obstacle (drake_nav.nmpc).
NMPC_CLEARANCE = 0.07


#: m: the largest step between the governor's planner clearances (waypoint_clearance).
CLEARANCE_RESOLUTION = 0.02


def waypoint_clearance(scenario: Scenario, controller: str):
    """How close (m, beyond the robot radius) the controller can bring the robot (or,
    for erg, the applied reference q_v) to an obstacle: the planner keeps its waypoints
    that far, so the waypoint selector can reach every waypoint.

    erg: the governor's field keeps q_v at least its cancellation clearance δ_m from
    every obstacle, so a waypoint must be farther (δ_m + 1 cm, or δ_m + 5 mm where
    nothing wider passes); and the obstacle margin slows q_v within the cruise
    clearance (:meth:`GovernorParameters.cruise_clearance`, 0.43 m for the Husky), so
    the planner keeps that where it can: the cruise clearance, then steps of at most
    :data:`CLEARANCE_RESOLUTION` down to δ_m + 1 cm, then δ_m + 5 mm, tried in that
    order (:class:`~drake_nav.planning.FallbackPlanner`): the path keeps the widest
    clearance that has one, to within the resolution, on the quickest route by
    :func:`reference_speed` (a wider clearance that closes a passage goes round).
    The steps matter: a shortest path touches its inflated obstacles at every corner,
    so one narrow passage planned at δ_m + 1 cm would have q_v crawl (at ~3 cm/s on
    the realistic plant, whose margins are wider) round every corner of the path, and
    where the governor's own margins (δ, the model margin, 3 σ of the estimate) leave
    only millimetres at δ_m, it cannot move at all (a Monte Carlo site whose wider way
    was 2 cm narrower than the next step of a coarser ladder stopped there,
    docs/design.md)."""
    if controller == "erg":
        parameters = governor_parameters(scenario.robot_model)
        narrow = parameters.cancellation + 0.01
        cruise = parameters.cruise_clearance(scenario.robot_model.v_max)
        count = max(int(math.ceil((cruise - narrow) / CLEARANCE_RESOLUTION)), 0)
        steps = tuple(narrow + (cruise - narrow) * k / count for k in range(count, 0, -1))
        return (*steps, narrow, parameters.cancellation + 0.005)
    return {"pd": PD_CLEARANCE, "nmpc": NMPC_CLEARANCE}[controller]


def reference_speed(scenario: Scenario):
    """erg: clearance (m) → the reference's estimated speed (m/s) along a path keeping
    it (:meth:`GovernorParameters.path_speed`, σ the filter's at rest between two
    poses, as the governor's rest check), by which the planner compares routes."""
    from drake_nav.estimation.ekf import sensor_resting_std

    std = sensor_resting_std(scenario_sensor(scenario))
    robot = scenario.robot_model
    return functools.partial(governor_parameters(robot).path_speed, radius=robot.radius,
                             v_max=robot.v_max, k1=stabilizer_gains(scenario).k1,
                             position_std=std)


def bounds_margin(scenario: Scenario, controller: str):
    """How far (m, [x, y]) the bounds are tightened for the planned positions, which
    keep the planner's clearance from them as from an obstacle. erg: the governor's
    position constraint is the bounds tightened by δ_p × half their range (1 m in a
    20 m yard, more than the robot radius by which the planner shrinks them), and
    its field treats them as walls, so a path nearer would lead q_v where it cannot
    go or only crawls. Others: 0 (the bounds shrunk by the robot radius)."""
    if controller != "erg":
        return 0.0
    parameters = governor_parameters(scenario.robot_model)
    half = 0.5 * (np.asarray(scenario.bounds.max, float) - np.asarray(scenario.bounds.min, float))
    return (parameters.delta_p * half).tolist()


CONTROL_PERIOD = 1 / 40  # s: the paper's 40 Hz governor; every discrete system runs at it
#: erg: q_v lands exactly on each waypoint it can reach (so it never cuts a corner of
#: the planned path); one held off a waypoint passes it by the selector's
#: bisector-plane rule instead.
ERG_WAYPOINT_TOLERANCE = 1e-3
#: NMPC tracks waypoints with the robot itself, which keeps a margin beyond the robot
#: radius from every obstacle, so it cannot reach a waypoint on an inflated corner
#: within the goal tolerance: intermediate waypoints count as passed within this (m).
NMPC_WAYPOINT_TOLERANCE = 0.3


def stabilizer_gains(scenario: Scenario) -> StabilizerGains:
    """The stabilizer's gains (the robot model's, else the paper's), its terminal zone
    sized to the scenario's pose sensor; the governor predicts the same law."""
    return StabilizerGains.for_sensor(scenario_sensor(scenario).noise_xy_m,
                                      scenario.robot_model)


def selector_settings(scenario: Scenario, controller: str, planner: str = "veshp") -> dict:
    """The waypoint selector's ``tolerance`` (m) and ``pass_plane`` for a controller:
    the scenario's goal tolerance for ``pd``; for ``erg`` at most
    :data:`ERG_WAYPOINT_TOLERANCE`, with the bisector-plane rule, a new path's waypoints
    within the stabilizer's terminal zone ρ_stop of its start skipped; for ``nmpc`` at least
    :data:`NMPC_WAYPOINT_TOLERANCE`, with the rule behind a planner (a waypoint its
    guidance round an unplanned obstacle holds it off is passed abreast, as for erg)."""
    tolerance = scenario.goal_tolerance
    if controller == "erg":
        return {"tolerance": min(tolerance, ERG_WAYPOINT_TOLERANCE), "pass_plane": True,
                "skip_radius": stabilizer_gains(scenario).rho_stop}
    if controller == "nmpc":
        return {"tolerance": max(tolerance, NMPC_WAYPOINT_TOLERANCE),
                "pass_plane": planner != "direct"}
    return {"tolerance": tolerance, "pass_plane": False}


def _wire_pd(builder, scenario, pose, selector, obstacles):
    """pd: the stabilizer tracks the waypoint itself, and the robot must reach it.
    Returns the port of the reference the stabilizer tracks."""
    builder.Connect(pose, selector.GetInputPort("tracked_pose"))
    return selector.GetOutputPort("local_goal")


def _wire_erg(builder, scenario, pose, selector, obstacles):
    """erg: the governor moves q_v towards the selector's waypoint, seeing every
    obstacle (unmodelled ones included); the selector advances when q_v, not the
    robot, reaches a waypoint or passes its bisector plane (docs/design.md). Behind a planner
    the governor follows the path (``follow_path``: only obstacles in the straight way
    to the waypoint act on q_v). Logs the governor's ``margins``, ``dsm`` and
    ``stuck`` outputs at its rate (``margins_log``, ``dsm_log``, ``stuck_log``).
    Returns q_v's port."""
    planned = not isinstance(builder.GetSubsystemByName("planner").planner,
                             StraightLinePlanner)
    governor = builder.AddNamedSystem("governor", ExplicitReferenceGovernor(
        scenario.robot_model, scenario.bounds.min, scenario.bounds.max,
        period=CONTROL_PERIOD, params=governor_parameters(scenario.robot_model),
        gains=stabilizer_gains(scenario), follow_path=planned))
    builder.Connect(obstacles, governor.GetInputPort("obstacles"))
    builder.Connect(pose, governor.GetInputPort("pose"))
    # The estimate's uncertainty widens the governor's safety margins.
    builder.Connect(builder.GetSubsystemByName("ekf").GetOutputPort("position_std"),
                    governor.GetInputPort("position_std"))
    builder.Connect(selector.GetOutputPort("local_goal"), governor.GetInputPort("local_goal"))
    reference = governor.GetOutputPort("reference")
    builder.Connect(reference, selector.GetInputPort("tracked_pose"))
    # A replan starts at q_v: the selector then takes the new path without a jump.
    builder.Connect(reference, builder.GetSubsystemByName("planner").GetInputPort("start"))
    for name, log in (("margins", "margins_log"), ("dsm", "dsm_log"),
                      ("stuck", "stuck_log")):
        LogVectorOutput(governor.GetOutputPort(name), builder, CONTROL_PERIOD).set_name(log)
    return reference


def _wire_nmpc(builder, scenario, pose, selector, obstacles):
    """nmpc: the controller drives the robot to the waypoint and outputs the command.
    Returns (command port, reference port to log: the local goal). It avoids what the
    stack knows (``obstacles``); with a laser that does not see behind the robot, it
    does not back up (docs/design.md, "NMPC baseline")."""
    lidar = builder.GetSubsystemByName("lidar") if builder.HasSubsystemNamed("lidar") else None
    params = NmpcParameters(reverse=lidar is None or lidar.config.fov_deg >= 360.0)
    nmpc = builder.AddNamedSystem("nmpc", NmpcController(
        scenario.robot_model, scenario.obstacles, scenario.bounds, params,
        period=CONTROL_PERIOD))
    builder.Connect(pose, selector.GetInputPort("tracked_pose"))
    builder.Connect(pose, nmpc.GetInputPort("pose"))
    builder.Connect(obstacles, nmpc.GetInputPort("obstacles"))
    planner = builder.GetSubsystemByName("planner")
    if not isinstance(planner.planner, StraightLinePlanner):
        # Behind a planner, as erg's field: round an obstacle the planner did not plan
        # round (drake_nav.nmpc.guidance).
        builder.Connect(planner.GetOutputPort("path"), nmpc.GetInputPort("path"))
    builder.Connect(selector.GetOutputPort("local_goal"), nmpc.GetInputPort("local_goal"))
    return nmpc.GetOutputPort("command"), selector.GetOutputPort("local_goal")


#: Controller wiring: (builder, scenario, pose port, waypoint selector, port of the
#: obstacles the stack knows (abstract ObstacleSet)) -> the port of
#: the reference q_v the stabilizer tracks (the builder adds the ``stabilizer``), or a
#: (command port, reference port) pair for a controller that outputs u = [v, ω]
#: itself. Each also connects the selector's ``tracked_pose``.
CONTROLLERS = {"pd": _wire_pd, "erg": _wire_erg, "nmpc": _wire_nmpc}
METHODS = tuple(
    c if p == "direct" else f"{p}+{c}" for p in PLANNERS for c in CONTROLLERS
)


def parse_method(method: str, field: str = "--method") -> tuple[str, str]:
    """``"veshp+erg"`` -> (``"veshp"``, ``"erg"``); ``"pd"`` -> (``"direct"``, ``"pd"``).
    An unknown method is an InputError naming ``field``."""
    if method not in METHODS:
        raise InputError(f"unknown method {method!r} (choose from {', '.join(METHODS)})",
                         field=field)
    planner, _, controller = method.rpartition("+")
    return planner or "direct", controller


def MakeNavigationDiagram(
    scenario: Scenario,
    method: str = "veshp+erg",
    *,
    config: SimulationConfig | None = None,
    hardware: bool = False,
    lcm=None,
    meshcat=None,
    goal_request: bool = False,
    profile: str | None = None,
    plant: str | None = None,
    log_period: float | None = None,
    seed: int | None = None,
    perception: str | None = None,
) -> Diagram:
    """The closed loop of ``method`` on ``scenario``, simulated as ``config`` says
    (:class:`~drake_nav.simulation_config.SimulationConfig`, default its defaults):
    the station's ``plant`` model, the loggers at 1/``log_period`` Hz, the simulated
    sensors seeded by ``random_seed``. ``plant``, ``log_period``, ``seed`` and
    ``perception``, when given, replace the config's. ``hardware=True``: the station
    is the robot over ``lcm`` (see MakeRobotStation). With a ``meshcat``
    (pydrake.geometry.Meshcat), a ``meshcat_drawer``
    (:class:`~drake_nav.visualization.meshcat_drawer.MeshcatNavigationDrawer`) shows
    the run.

    With ``goal_request``, the planner's goal comes from the diagram's input port
    ``goal_request`` [x, y] (world, m) instead of the scenario's goal sequence: the
    planner plans whenever the value on that port changes.

    The perception (:mod:`diagrams.perception`): ``lidar`` (the default in simulation)
    senses the unmodelled obstacles and replans round them; ``oracle`` (the default on
    hardware, which has no laser driver yet) gives the governor every obstacle from
    t = 0.

    ``profile`` names the governor's and stabilizer's parameter set
    (``models/profiles/``; default ``fast``, ``paper`` for the paper's Table 1).

    The scenario and the options are checked first (typed InputErrors)."""
    validate_scenario(scenario, source=getattr(scenario, "name", "") or "<scenario>")
    scenario = with_profile(scenario, profile or getattr(scenario, "profile", None),
                            "profile")
    config = resolve_simulation_config(config, plant=plant, log_period=log_period, seed=seed,
                                       perception=perception)
    planner_name, controller = parse_method(method)
    perception = check_perception(config.perception or ("oracle" if hardware else "lidar"),
                                  "perception")
    if hardware and perception == "lidar":
        raise InputError("the hardware station has no laser driver yet: use oracle",
                         field="perception")
    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", MakeRobotStation(
        scenario, hardware=hardware, config=config, lcm=lcm))
    true_pose = station.GetOutputPort("pose")  # for the loggers only
    ekf = AddPoseEstimator(builder, scenario, station, CONTROL_PERIOD)
    pose = ekf.GetOutputPort("estimated_pose")  # what the stack reads
    perceived = AddPerception(builder, scenario, perception, true_pose, ekf,
                              seed=config.random_seed)

    # The robot is where the controller believes it is within this radius, so it
    # advances once within half the scoring tolerance of the goal.
    goals = builder.AddNamedSystem(
        "goal_sequencer",
        GoalSequencer(scenario.goals, 0.5 * scenario.goal_tolerance, CONTROL_PERIOD),
    )
    clearance = waypoint_clearance(scenario, controller)
    planner = builder.AddNamedSystem(
        "planner", PlannerSystem(
            PLANNERS[planner_name](planning_scenario(scenario, controller), clearance,
                                   **({"speed": reference_speed(scenario)}
                                      if controller == "erg" else {})),
            CONTROL_PERIOD,
            blocking_radius=scenario.robot_model.radius + float(np.min(clearance)),
            stall_retry=governor_parameters(scenario.robot_model).stuck_time)
    )
    selector = builder.AddNamedSystem("waypoint_selector", WaypointSelector(
        period=CONTROL_PERIOD, **selector_settings(scenario, controller, planner_name)))
    builder.Connect(pose, goals.GetInputPort("pose"))
    if goal_request:
        builder.ExportInput(planner.GetInputPort("goal"), "goal_request")
    else:
        builder.Connect(goals.GetOutputPort("goal"), planner.GetInputPort("goal"))
    builder.Connect(pose, planner.GetInputPort("pose"))
    builder.Connect(planner.GetOutputPort("path"), selector.GetInputPort("path"))
    if perceived.detections is not None:
        builder.Connect(perceived.detections, planner.GetInputPort("detections"))

    # The terminal zone of the stabilizer (and of the governor's prediction) is sized
    # to the station's pose sensor: on hardware, the real sensor's, not a perfect one.
    control = station_sensor(scenario, hardware=hardware)
    wired = CONTROLLERS[controller](builder, control, pose, selector, perceived.obstacles)
    if isinstance(wired, tuple):
        command, reference = wired
    else:
        reference = wired
        stabilizer = builder.AddNamedSystem("stabilizer",
                                            PolarStabilizer(stabilizer_gains(control)))
        builder.Connect(pose, stabilizer.GetInputPort("pose"))
        builder.Connect(reference, stabilizer.GetInputPort("reference"))
        command = stabilizer.GetOutputPort("command")
    builder.Connect(command, station.GetInputPort("command"))
    if builder.HasSubsystemNamed("governor"):  # q_v holds while the station is paused
        governor = builder.GetSubsystemByName("governor")
        builder.Connect(station.GetOutputPort("paused"), governor.GetInputPort("paused"))
        unmodelled = [o for o in scenario.obstacles if not o.modelled]
        if perceived.detections is not None:
            # The laser: a stalled governor gets a path at a wider clearance.
            builder.Connect(governor.GetOutputPort("stalled"), planner.GetInputPort("stalled"))
        elif unmodelled and planner_name != "direct":
            # The oracle: a stalled governor's obstacles go to the planner.
            handover = builder.AddNamedSystem("obstacle_handover",
                                              ObstacleHandover(unmodelled, CONTROL_PERIOD))
            builder.Connect(governor.GetOutputPort("stalled"),
                            handover.GetInputPort("stalled"))
            builder.Connect(handover.GetOutputPort("detections"),
                            planner.GetInputPort("detections"))

    for name, port in (
        ("pose_log", true_pose),
        ("estimate_log", pose),
        ("command_log", command),
        ("reference_log", reference),
    ):
        LogVectorOutput(port, builder, config.log_period).set_name(name)
    if meshcat is not None:
        lidar = builder.GetSubsystemByName("lidar") if builder.HasSubsystemNamed(
            "lidar") else None
        drawer = builder.AddNamedSystem("meshcat_drawer", MeshcatNavigationDrawer(
            meshcat, scenario, lidar_angles=lidar.angles() if lidar else None))
        ports = [("pose", true_pose), ("path", planner.GetOutputPort("path")),
                 ("reference", reference), ("local_goal", selector.GetOutputPort("local_goal"))]
        if lidar is not None:
            ports += [("scan", lidar.GetOutputPort("scan")),
                      ("detections", perceived.detections)]
        for name, port in ports:
            builder.Connect(port, drawer.GetInputPort(name))
    diagram = builder.Build()
    diagram.set_name(f"navigation[{method}]")
    return diagram
