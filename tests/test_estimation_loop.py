"""The navigation loop closed on the estimate (paper Fig. 2), and the two-room
acceptance runs with sparse measurements (issue 5, item 6)."""

import dataclasses as dc
import json
import subprocess
import sys

import numpy as np
import pytest

from diagrams import METHODS, MakeNavigationDiagram, MakeRobotStation
from drake_nav.cli import main
from drake_nav.scenario import SensorConfig, load_scenario
from drake_nav.simulation import simulate
from drake_nav.control import polar_control

ARRIVALS = (0.5, 0.2, 0.05)
MAX_ESTIMATION_ERROR = 0.25  # m


def _two_rooms(arrival, *, drum=True):
    """The two-room scene with a 60 Hz camera of 2 cm / 0.02 rad noise."""
    scenario = load_scenario("two_rooms")
    if not drum:
        scenario = scenario.without_unmodelled()
    return dc.replace(scenario, sensor=SensorConfig(60.0, arrival, 0.02, 0.02))


def _consumers(diagram, system_name, port_name):
    """Names of the subsystems whose inputs read that output port."""
    system = diagram.GetSubsystemByName(system_name)
    index = system.GetOutputPort(port_name).get_index()
    return {reader.get_name() for (reader, _), (writer, out) in diagram.connection_map().items()
            if writer is system and out == index}


def test_station_exports_the_measurement_ports():
    station = MakeRobotStation(_two_rooms(0.5))
    outputs = {station.get_output_port(i).get_name() for i in range(station.num_output_ports())}
    assert {"pose", "velocity", "wheel_speeds", "pose_measurement",
            "pose_measurement_covariance"} <= outputs


@pytest.mark.parametrize("method", METHODS)
def test_only_the_loggers_read_the_true_pose(method):
    diagram = MakeNavigationDiagram(_two_rooms(0.5), method)
    # The referee's logger, and the laser (a sensor: it scans the true world from the
    # true pose, as the pose sensor inside the station measures it).
    assert _consumers(diagram, "station", "pose") == {"pose_log", "lidar"}
    readers = _consumers(diagram, "ekf", "estimated_pose")
    controller = "nmpc" if method.endswith("nmpc") else "stabilizer"
    assert {"goal_sequencer", "planner", controller, "estimate_log"} <= readers
    for name in ("pose_measurement", "pose_measurement_covariance", "velocity"):
        assert _consumers(diagram, "station", name) == {"ekf"}


def test_the_stabilizer_acts_on_the_estimate_not_on_the_truth():
    """Every logged command is the polar law at the logged estimate; at the true pose
    it would differ (the measurements are noisy and sparse)."""
    # The paper's gains, those of polar_control's default.
    result = simulate(_two_rooms(0.2, drum=False), "pd", time_limit=4.0, profile="paper")
    on_estimate = np.array([polar_control(*q, *r) for q, r in
                            zip(result.estimates, result.references)])
    on_truth = np.array([polar_control(*q, *r) for q, r in zip(result.poses, result.references)])
    # The stabilizer is evaluated at the logger's sample time, from the same inputs.
    np.testing.assert_allclose(result.commands, on_estimate, atol=1e-9)
    assert np.max(np.abs(result.commands - on_truth)) > 1e-3


def test_without_a_sensor_section_the_sensor_is_perfect():
    """The shipped lab scenes have no ``sensor``: every 60 Hz sample arrives, noise-free;
    the estimate lags the truth by at most one filter step at full speed."""
    scenario = load_scenario("lab_single_cube")
    assert scenario.sensor is None
    result = simulate(scenario, "pd")
    counts = result.measurement_counts
    assert counts["gated"] == counts["invalid"] == 0
    assert counts["accepted"] == pytest.approx(60 * result.summary["time_s"], abs=1)
    assert result.summary["max_estimation_error_m"] <= scenario.robot_model.v_max / 60 + 1e-3
    assert result.summary["reached_goal"]


def test_runs_are_reproducible_from_the_seed():
    scenario = _two_rooms(0.2, drum=False)
    a, b, c = (simulate(scenario, "pd", time_limit=3.0, seed=s) for s in (1, 1, 2))
    np.testing.assert_array_equal(a.estimates, b.estimates)
    np.testing.assert_array_equal(a.poses, b.poses)
    assert not np.array_equal(a.estimates, c.estimates)


def test_cli_seed(tmp_path):
    outputs = []
    for seed in ("5", "5", "6"):
        out = tmp_path / f"run{len(outputs)}.json"
        assert main(["simulate", "two_rooms", "--seed", seed, "--time-limit", "2",
                     "--json", str(out)]) == 0
        summary = json.loads(out.read_text())
        summary.pop("wall_time_s")
        summary.pop("cpu_time_s")
        outputs.append(summary)
    assert outputs[0] == outputs[1] != outputs[2]
    assert 0 < outputs[0]["max_estimation_error_m"] < MAX_ESTIMATION_ERROR


def test_cli_rejects_a_negative_seed():
    process = subprocess.run(
        [sys.executable, "-m", "drake_nav.cli", "simulate", "two_rooms", "--seed", "-1"],
        capture_output=True, text=True)
    assert process.returncode == 2
    assert "--seed: must not be negative" in process.stderr


@pytest.mark.parametrize("arrival", ARRIVALS)
def test_pd_crosses_the_doorway_on_sparse_estimates(arrival):
    """Without the drum, the straight line through the doorway is free: the PD baseline
    crosses it on the estimate alone, and the estimate stays within 0.25 m."""
    summary = simulate(_two_rooms(arrival, drum=False), "pd", seed=11).summary
    assert summary["max_estimation_error_m"] <= MAX_ESTIMATION_ERROR
    assert summary["reached_goal"] and not summary["collision"]


@pytest.mark.parametrize("arrival", ARRIVALS)
@pytest.mark.parametrize("method", ["erg", "veshp+erg"])
def test_governed_robot_crosses_two_rooms_safely_on_sparse_estimates(method, arrival):
    """Issue 5 acceptance: the governed robot passes the doorway and the unmodelled
    drum with no collision, no violated constraint and the estimate within 0.25 m."""
    if method not in METHODS:
        pytest.skip(f"method {method!r} is not built on this branch yet")
    summary = simulate(_two_rooms(arrival), method, seed=11).summary
    assert not summary["collision"]
    assert summary["constraint_violations"] == 0
    assert summary["max_estimation_error_m"] <= MAX_ESTIMATION_ERROR
    assert summary["reached_goal"]
