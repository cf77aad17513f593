"""The referee on hand-made logs."""

import numpy as np
import pytest

from drake_nav.metrics import goals_reached_in_order, score_run
from drake_nav.scenario import scenario_from_yaml

SCENE = scenario_from_yaml("""
name: referee
robot: {model: husky_a200}
bounds: {min: [-5.0, -5.0], max: [5.0, 5.0]}
start: [0.0, 0.0, 0.0]
goals: [[3.0, 0.0], [0.0, 0.0]]
obstacles:
  - cylinder: {center: [1.5, 2.0], radius: 0.5}
    modelled: false
""")


def _run(positions, commands):
    positions = np.asarray(positions, float)
    poses = np.c_[positions, np.zeros(len(positions))]
    times = np.arange(len(positions)) * 0.01
    return score_run(SCENE, "pd", times, poses, np.asarray(commands, float),
                     planned_lengths=[3.0, 3.0], estimates=poses + [0.0, 0.02, 0.0],
                     wall_time_s=1.5)


def test_clean_run():
    summary = _run([[0, 0], [1.5, 0], [3, 0], [1.5, 0], [0, 0]], [[0.5, 0.1]] * 5)
    assert summary["reached_goal"] and not summary["collision"]
    assert summary["constraint_violations"] == 0
    assert summary["path_length_m"] == pytest.approx(6.0)
    assert summary["planned_length_m"] == pytest.approx(6.0)
    assert summary["min_clearance_m"] == pytest.approx(2.0 - 0.5 - 0.6)
    assert summary["max_estimation_error_m"] == pytest.approx(0.02)
    assert summary["time_s"] == pytest.approx(0.04) and summary["wall_time_s"] == 1.5


def test_each_violation_counts_once_per_sample():
    summary = _run(
        [[0, 0], [1.5, 1.0], [5.5, 0], [3, 0], [0, 0]],  # collision, outside, fine, fine
        [[0.5, 0.0], [1.2, 0.0], [0.5, 2.5], [0.5, 0.0], [-1.0, -2.0]],
    )
    assert summary["collision"]
    assert summary["constraint_violations"] == 2  # sample 1 (two reasons), sample 2
    assert summary["max_abs_v"] == 1.2 and summary["max_abs_omega"] == 2.5


def test_a_micrometre_of_overlap_is_a_collision():
    summary = _run([[0, 0], [1.5, 0.9 + 1e-6], [3, 0], [0, 0]], [[0, 0]] * 4)
    assert summary["collision"] and summary["min_clearance_m"] == pytest.approx(-1e-6)


def test_goals_must_be_reached_in_order():
    assert goals_reached_in_order([[3, 0], [0, 0]], np.array([[0, 0], [3, 0]]), 0.1) == 1
    assert goals_reached_in_order([[3, 0], [0, 0]], np.array([[3, 0], [0, 0]]), 0.1) == 2
    assert not _run([[0, 0], [2.5, 0], [0, 0]], [[0, 0]] * 3)["reached_goal"]
