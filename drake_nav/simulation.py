"""Runs a scenario through the navigation diagram and scores it (``drake-nav simulate``)."""

from __future__ import annotations

import dataclasses as dc
import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus

from diagrams import MakeNavigationDiagram
from drake_nav.metrics import score_run
from drake_nav.planning import Path
from drake_nav.scenario import Scenario


@dc.dataclass
class SimulationResult:
    """A scored run: ``summary`` is the JSON of SPEC §10; the rest are the logs.

    ``times`` (T,) s; ``poses`` (T, 3) true pose; ``commands`` (T, 2) the stabilizer's
    unsaturated [v, ω]; ``references`` (T, 3) the reference it tracked; ``paths`` the
    planned paths, in order; ``controller_log`` the controller's per-step diagnostics
    (one row per control step, e.g. NMPC's ``solve_info``), or None if it logs none.
    """

    scenario: Scenario
    summary: dict
    times: np.ndarray
    poses: np.ndarray
    commands: np.ndarray
    references: np.ndarray
    paths: list[Path]
    controller_log: np.ndarray | None = None


def simulate(
    scenario: Scenario,
    method: str = "pd",
    *,
    include_unmodelled: bool = True,
    time_limit: float | None = None,
) -> SimulationResult:
    """Simulates ``method`` on ``scenario`` until every goal is reached (as the robot
    believes) or ``time_limit`` (default: the scenario's) passes, and scores the run
    from the true state. ``include_unmodelled=False`` removes the unmodelled obstacles
    from the world (the paper's Table 1 without "*")."""
    if not include_unmodelled:
        scenario = scenario.without_unmodelled()
    diagram = MakeNavigationDiagram(scenario, method)
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    goals = diagram.GetSubsystemByName("goal_sequencer")
    goals_context = goals.GetMyContextFromRoot(context)

    def monitor(root_context):
        if goals.mission_complete(goals_context):
            return EventStatus.ReachedTermination(goals, "every goal reached")
        return EventStatus.DidNothing()

    simulator.set_monitor(monitor)
    simulator.get_mutable_integrator().set_maximum_step_size(0.01)
    started = time.perf_counter()
    simulator.Initialize()
    simulator.AdvanceTo(scenario.time_limit if time_limit is None else time_limit)
    wall_time = time.perf_counter() - started

    def log(name):
        return diagram.GetSubsystemByName(name).FindLog(context)

    times = log("pose_log").sample_times()
    poses, commands, references = (
        log(name).data().T for name in ("pose_log", "command_log", "reference_log")
    )
    planner = diagram.GetSubsystemByName("planner")
    paths = list(planner.planned_paths(planner.GetMyContextFromRoot(context)))
    summary = score_run(
        scenario, method, times, poses, commands,
        planned_lengths=[p.length for p in paths], wall_time_s=wall_time,
    )
    summary["time_s"] = float(context.get_time())
    controller_log = (log("controller_log").data().T
                      if diagram.HasSubsystemNamed("controller_log") else None)
    return SimulationResult(scenario, summary, times, poses, commands, references, paths,
                            controller_log)
