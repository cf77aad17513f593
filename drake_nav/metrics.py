"""The referee: scores a logged run from the true state (docs/cli.md).

Every field is computed from the logs, sampled at ≥ 40 Hz: nothing is taken from
what the controllers believe.
"""

from __future__ import annotations

import numpy as np

from drake_nav.geometry import ObstacleSet
from drake_nav.scenario import Scenario

# Floating-point slack for "exceeds a limit" (the governor keeps 10 % margins).
LIMIT_TOLERANCE = 1e-9


def goals_reached_in_order(goals, positions, tolerance: float) -> int:
    """How many goals the positions (T, 2) reach in order, each within ``tolerance``."""
    start = 0
    for k, goal in enumerate(np.asarray(goals, float)):
        hits = np.flatnonzero(np.linalg.norm(positions[start:] - goal, axis=1) <= tolerance)
        if hits.size == 0:
            return k
        start += int(hits[0])
    return len(goals)


def score_run(
    scenario: Scenario,
    method: str,
    times: np.ndarray,
    poses: np.ndarray,
    commands: np.ndarray,
    *,
    planned_lengths=(),
    estimates: np.ndarray | None = None,
    wall_time_s: float = 0.0,
) -> dict:
    """The JSON of docs/cli.md for a run.

    ``times`` (T,), true ``poses`` (T, 3), the stabilizer's unsaturated ``commands``
    (T, 2), the lengths of the planned paths, the controller's pose ``estimates``
    (T, 3; None when it reads the true state). ``scenario`` holds the obstacles that
    were present in the run, unmodelled ones included.
    """
    robot = scenario.robot_model
    positions = poses[:, :2]
    clearance = ObstacleSet(scenario.obstacles).clearance(positions, robot.radius)
    collided = clearance <= 0.0
    input_violation = np.any((np.abs(commands) > robot.input_limits + LIMIT_TOLERANCE)
                             | ~np.isfinite(commands), axis=1)  # NaN: a broken command
    lo, hi = np.asarray(scenario.bounds.min), np.asarray(scenario.bounds.max)
    outside = np.any((positions < lo) | (positions > hi), axis=1)
    errors = (
        np.linalg.norm(estimates[:, :2] - positions, axis=1)
        if estimates is not None else np.zeros(1)
    )
    reached = goals_reached_in_order(scenario.goals, positions, scenario.goal_tolerance)
    return {
        "scenario": scenario.name,
        "method": method,
        "reached_goal": reached == len(scenario.goals),
        "collision": bool(np.any(collided)),
        "constraint_violations": int(np.count_nonzero(collided | input_violation | outside)),
        "path_length_m": float(np.sum(np.linalg.norm(np.diff(positions, axis=0), axis=1))),
        "planned_length_m": float(np.sum(planned_lengths)),
        "time_s": float(times[-1]),
        "min_clearance_m": float(np.min(clearance)) if np.isfinite(clearance).any() else None,
        "max_abs_v": float(np.max(np.abs(commands[:, 0]))),
        "max_abs_omega": float(np.max(np.abs(commands[:, 1]))),
        "max_estimation_error_m": float(np.max(errors)),
        "wall_time_s": float(wall_time_s),
    }
