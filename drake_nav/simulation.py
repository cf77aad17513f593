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
    planned paths, in order. Governed methods also log, at the governor's rate,
    ``margin_times`` (G,), ``margins`` (G, 3) [Δp, Δu, Δo] and ``dsm`` (G,) Δ_T;
    ``stuck`` tells whether the governor reported being stuck (the run then ends).
    """

    scenario: Scenario
    summary: dict
    times: np.ndarray
    poses: np.ndarray
    commands: np.ndarray
    references: np.ndarray
    paths: list[Path]
    margin_times: np.ndarray | None = None
    margins: np.ndarray | None = None
    dsm: np.ndarray | None = None
    stuck: bool = False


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

    governor = diagram.GetSubsystemByName("governor") if diagram.HasSubsystemNamed(
        "governor") else None
    governor_context = governor.GetMyContextFromRoot(context) if governor else None

    def monitor(root_context):
        if goals.mission_complete(goals_context):
            return EventStatus.ReachedTermination(goals, "every goal reached")
        if governor is not None and governor.memory(governor_context).stuck:
            return EventStatus.ReachedTermination(governor, "the governor is stuck")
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
    result = SimulationResult(scenario, summary, times, poses, commands, references, paths)
    if governor is not None:
        result.margin_times = log("margins_log").sample_times()
        result.margins = log("margins_log").data().T
        result.dsm = log("dsm_log").data()[0]
        result.stuck = bool(governor.memory(governor_context).stuck)
    return result
