"""``drake-nav`` end to end: the JSON contract and exit codes (docs/cli.md)."""

import json
import subprocess
import sys

import pytest

from drake_nav.cli import main

FIELDS = {"scenario", "method", "reached_goal", "collision", "constraint_violations",
          "path_length_m", "planned_length_m", "time_s", "min_clearance_m", "max_abs_v",
          "max_abs_omega", "max_estimation_error_m", "wall_time_s",
          # docs/cli.md: the outcome, the replanning, the time bound
          "outcome", "blocked", "replans", "t_bound_s", "time_ratio", "detections",
          "cpu_time_s", "profile"}


def test_simulate_pd_writes_every_field(tmp_path):
    out = tmp_path / "out.json"
    assert main(["simulate", "lab_single_cube", "--method", "pd", "--json", str(out),
                 "--plots", str(tmp_path / "plots")]) == 0
    summary = json.loads(out.read_text())
    assert set(summary) == FIELDS
    # The paper's PD baseline drives through the cube and beyond the input limits.
    assert summary["reached_goal"] and summary["collision"]
    assert summary["constraint_violations"] > 0 and summary["max_abs_v"] > 1.0
    assert summary["path_length_m"] == pytest.approx(8.0, abs=0.5)
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == [
        "lab_single_cube_pd_position.png", "lab_single_cube_pd_trajectory.png"]


def test_require_success_fails_a_colliding_run(tmp_path):
    assert main(["simulate", "lab_single_cube", "--method", "pd", "--require-success",
                 "--json", str(tmp_path / "o.json")]) == 1


def test_the_default_method_is_the_papers_stack(tmp_path):
    out = tmp_path / "o.json"
    assert main(["simulate", "lab_two_cubes", "--require-success", "--json", str(out)]) == 0
    summary = json.loads(out.read_text())
    assert summary["method"] == "veshp+erg" and summary["reached_goal"]
    assert summary["constraint_violations"] == 0 and not summary["collision"]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["simulate", "no_such_site"], "file not found"),
        (["simulate", "lab_single_cube", "--method", "teleport"], "invalid choice"),
        (["simulate", "lab_single_cube", "--time-limit", "-3"], "must be positive"),
        (["fly"], "invalid choice"),
        ([], "required"),
    ],
)
def test_bad_input_exits_2_with_one_line(argv, message):
    assert_exits_2_with_one_line(argv, message)


def assert_exits_2_with_one_line(argv, message):
    """``drake-nav ARGV`` in a fresh process exits 2 with ``message`` on one line of
    stderr and no traceback."""
    process = subprocess.run([sys.executable, "-m", "drake_nav.cli", *argv],
                             capture_output=True, text=True)
    assert process.returncode == 2
    assert process.stderr.count("\n") == 1 and "Traceback" not in process.stderr
    assert message in process.stderr


def test_bad_scenario_file_exits_2_naming_file_and_field(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("robot: {model: husky_a200}\nbounds: {min: [0, 0], max: [1, 1]}\n"
                    "start: [0.5, 0.5, .nan]\ngoals: [[0.6, 0.6]]\n")
    process = subprocess.run([sys.executable, "-m", "drake_nav.cli", "simulate", str(path)],
                             capture_output=True, text=True)
    assert process.returncode == 2
    assert f"{path}: start[2]: must be finite" in process.stderr
