"""``--method erg`` through the whole diagram: the paper's experiments 1 and 2, the
single-cube variants, a robot starting with its back to the goal, and a U-shaped
trap (stuck, safe, reported)."""

import dataclasses as dc

import numpy as np
import pytest

from drake_nav.cli import main
from drake_nav.scenario import Obstacle, load_scenario, scenario_from_yaml
from drake_nav.simulation import simulate


def _assert_safe_success(result):
    summary = result.summary
    assert summary["reached_goal"], summary
    assert not summary["collision"] and summary["constraint_violations"] == 0, summary
    assert not result.stuck


@pytest.mark.parametrize("name", ["lab_single_cube", "lab_two_cubes"])
def test_paper_experiments(name):
    result = simulate(load_scenario(name), "erg")
    _assert_safe_success(result)
    # Only the governor's margins set the pace: Δ_T ≥ 0 and the logged margins
    # are those of a safe prediction.
    # The raw obstacle margin (not clipped at 0 as Δ_T is) never goes below zero.
    assert np.all(result.margins[:, 2] > -1e-9)


def _cube(cx, cy, half=0.45):
    return Obstacle(polygon=[[cx - half, cy - half], [cx + half, cy - half],
                             [cx + half, cy + half], [cx - half, cy + half]])


@pytest.mark.parametrize("cube, start, goal", [
    ((-1.3, 0.0), [0, 0, 3.14159], [-4, 0]),    # nearer (0.25 m of clearance at start)
    ((-3.0, 0.0), [0, 0, 3.14159], [-5, 0]),    # farther
    ((-2.0, 0.3), [0, 0, 3.14159], [-4, 0]),    # off-centre
    ((-2.0, -1.5), [0, 0, 3.14159], [-4, -3]),  # diagonal
    ((-2.0, 0.0), [0, 0, 0.0], [-4, 0]),        # back to the goal
    ((-2.0, 0.0), [0, 0, 1.5708], [-4, 0]),     # side on to the goal
], ids=["nearer", "farther", "off-centre", "diagonal", "back-to-goal", "side-on"])
def test_single_cube_variants(cube, start, goal):
    base = load_scenario("lab_single_cube")
    scenario = dc.replace(base, obstacles=[_cube(*cube)], start=start, goals=[goal],
                          time_limit=60.0)
    result = simulate(scenario, "erg")
    _assert_safe_success(result)
    # θ_v changes continuously: no jump beyond the governed rate ...
    heading = np.unwrap(result.references[:, 2])
    assert np.abs(np.diff(heading)).max() < 0.06
    # ... without chattering (defect 5): it turns one way, then back at most twice ...
    turns = np.diff(heading)
    assert np.count_nonzero(np.diff(np.sign(turns[np.abs(turns) > 1e-4]))) <= 3
    # ... and settles: once p_v is on the goal, θ_v stays put while the robot arrives.
    at_goal = np.hypot(*(result.references[:, :2] - goal).T) < 1e-9
    assert at_goal.sum() > 100 and np.ptp(heading[at_goal]) < 1e-9
    assert result.summary["max_abs_omega"] <= 2.0 and result.summary["max_abs_v"] <= 1.0


U_TRAP = """
name: u_trap
robot: {model: husky_a200}
bounds: {min: [-10.0, -10.0], max: [10.0, 10.0]}
start: [0.0, 0.0, 3.14159]
goals: [[-6.0, 0.0]]
time_limit: 60.0
obstacles:
  - polygon: [[-2.5, -2.5], [-2.2, -2.5], [-2.2, 2.5], [-2.5, 2.5]]
  - polygon: [[-2.5, 2.5], [1.5, 2.5], [1.5, 2.8], [-2.5, 2.8]]
  - polygon: [[-2.5, -2.8], [1.5, -2.8], [1.5, -2.5], [-2.5, -2.5]]
"""


def test_u_shaped_trap_is_stuck_safe_and_reported():
    """The goal lies behind the bottom of a U open away from it: the governor cannot
    leave without a planner; it stays safe and says so."""
    result = simulate(scenario_from_yaml(U_TRAP), "erg")
    summary = result.summary
    assert result.stuck and not summary["reached_goal"]
    assert not summary["collision"] and summary["constraint_violations"] == 0
    assert summary["time_s"] < 60.0  # the run ends when the governor is stuck


def test_cli_simulate_erg(tmp_path):
    out = tmp_path / "erg.json"
    assert main(["simulate", "lab_single_cube", "--method", "erg", "--json", str(out),
                 "--require-success"]) == 0
