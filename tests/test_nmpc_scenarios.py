"""``--method nmpc`` on the lab scenarios: always safe, and where it gets stuck.

NMPC with a 2.5 s horizon is a local method: with the goal straight behind a cube, the
distance-to-goal cost has a minimum at the cube's face, and the robot stops there (the
local minimum the paper attributes to MPC and to the ERG without a planner). Given a
path around the cubes it reaches the goals. Runs are short: the long ones are in
``drake-nav bench nmpc``.
"""

import json

import numpy as np
import pytest

import diagrams.navigation as navigation
from drake_nav.cli import main
from drake_nav.nmpc import NmpcProblem
from drake_nav.planning import Path
from drake_nav.scenario import load_scenario
from drake_nav.simulation import simulate
from drake_nav.systems.nmpc_controller import SOLVE_INFO


def _assert_safe_and_within_limits(result):
    summary, robot = result.summary, result.scenario.robot_model
    assert not summary["collision"] and summary["constraint_violations"] == 0
    assert summary["min_clearance_m"] > 0
    assert summary["max_abs_v"] <= 0.9 * robot.v_max + 1e-9
    assert summary["max_abs_omega"] <= 0.9 * robot.omega_max + 1e-9
    counters = dict(zip(SOLVE_INFO, result.controller_log[-1]))
    assert counters["failures"] == counters["rejections"] == counters["brakes"] == 0


def _clearance(scenario):
    return NmpcProblem(scenario.robot_model, [], scenario.bounds).clearance


@pytest.mark.parametrize("name, face_x, goal_y", [
    ("lab_single_cube", -1.55, 0.0),   # the cube's east face; goal (-4, 0)
    ("lab_two_cubes", -3.55, -1.5),    # cube_2's east face; goal (-5.5, -1.5)
])
def test_nmpc_is_safe_but_stops_at_the_face_of_the_cube_before_the_goal(name, face_x, goal_y):
    scenario = load_scenario(name)
    result = simulate(scenario, "nmpc", time_limit=8.0)
    _assert_safe_and_within_limits(result)
    assert not result.summary["reached_goal"]
    # At rest, as close to the goal as the cube lets it: on the goal's line, the
    # controller's clearance off the face.
    final = result.poses[-1]
    np.testing.assert_allclose(final[:2], [face_x + _clearance(scenario), goal_y], atol=0.02)
    np.testing.assert_allclose(result.commands[-1], [0.0, 0.0], atol=0.02)
    # One solve per control period, logged.
    assert len(result.controller_log) == pytest.approx(8.0 * 40, abs=2)


class _Detour:
    """A planner stand-in: from wherever it starts, round the lab cube by its north
    corners (inflated by the robot radius), then to the goal."""

    corners = np.array([[-0.94, 1.06], [-3.06, 1.06]])

    def plan(self, start, goal):
        order = np.argsort(np.linalg.norm(self.corners - start, axis=1))
        return Path(np.vstack([start, self.corners[order], goal]))


def test_nmpc_reaches_every_goal_along_a_planned_path(monkeypatch):
    monkeypatch.setitem(navigation.PLANNERS, "detour", lambda scenario, clearance: _Detour())
    monkeypatch.setattr(navigation, "METHODS", (*navigation.METHODS, "detour+nmpc"))
    result = simulate(load_scenario("lab_single_cube"), "detour+nmpc", time_limit=20.0)
    _assert_safe_and_within_limits(result)
    summary = result.summary
    assert summary["reached_goal"]
    assert summary["path_length_m"] == pytest.approx(summary["planned_length_m"], rel=0.05)
    assert summary["time_s"] < 14.0  # 9.9 m at ≤ 0.9 m/s, plus turning


def test_cli_simulates_nmpc(tmp_path):
    out = tmp_path / "nmpc.json"
    assert main(["simulate", "lab_single_cube", "--method", "nmpc", "--time-limit", "2",
                 "--json", str(out)]) == 0
    summary = json.loads(out.read_text())
    assert summary["method"] == "nmpc" and summary["constraint_violations"] == 0


def test_bench_nmpc_reports_per_step_times_and_every_run(tmp_path):
    out = tmp_path / "bench.json"
    assert main(["bench", "nmpc", "--time-limit", "0.5", "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    runs = report["runs"]
    assert [(r["scenario"], r["unmodelled"]) for r in runs if r["method"] == "nmpc"] == [
        ("lab_single_cube", True), ("lab_two_cubes", True),
        ("construction_site", True), ("construction_site", False)]
    assert report["steps"] == sum(r["steps"] for r in runs) == 20 * len(runs)
    assert 0 < report["nmpc_step_ms_median"] <= report["nmpc_step_ms_p95"]
    assert report["collisions"] == 0
    assert main(["bench", "nmpc", "--time-limit", "-1"]) == 2
