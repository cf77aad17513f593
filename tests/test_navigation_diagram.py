"""The simulation diagram: its wiring and the PD baseline on the shipped scenarios."""

import pytest

from diagrams import METHODS, MakeNavigationDiagram, MakeRobotStation, parse_method
from drake_nav.errors import InputError
from drake_nav.scenario import load_scenario
from drake_nav.simulation import simulate


def test_station_ports():
    station = MakeRobotStation(load_scenario("lab_single_cube"))
    assert [station.get_input_port(i).get_name() for i in range(station.num_input_ports())] == [
        "command"]
    outputs = {station.get_output_port(i).get_name() for i in range(station.num_output_ports())}
    assert {"pose", "velocity", "wheel_speeds"} <= outputs


def test_named_subsystems():
    diagram = MakeNavigationDiagram(load_scenario("lab_single_cube"), "pd")
    for name in ("station", "goal_sequencer", "planner", "waypoint_selector", "stabilizer",
                 "pose_log", "command_log", "reference_log"):
        assert diagram.HasSubsystemNamed(name), name


def test_methods_parse():
    assert "pd" in METHODS
    assert parse_method("pd") == ("direct", "pd")
    with pytest.raises(InputError, match="unknown method"):
        parse_method("direct+pd")


@pytest.mark.parametrize("name", ["lab_single_cube", "lab_two_cubes", "construction_site"])
def test_pd_drives_straight_through(name):
    """The paper's PD row (its gains): every goal reached along straight lines,
    colliding."""
    scenario = load_scenario(name)
    result = simulate(scenario, "pd", profile="paper")
    summary = result.summary
    assert summary["reached_goal"] and summary["collision"]
    straight = summary["planned_length_m"]
    assert summary["path_length_m"] == pytest.approx(straight, rel=0.05)
    assert result.times[1] - result.times[0] <= 1 / 40  # logged at >= 40 Hz


def test_pd_construction_site_matches_table1_time():
    summary = simulate(load_scenario("construction_site"), "pd").summary
    assert summary["path_length_m"] == pytest.approx(15.529, abs=0.1)
    assert summary["time_s"] == pytest.approx(18.0, abs=1.5)  # paper: 18 s


def test_benchmark_rules_stop_on_collision_and_when_the_truth_arrives():
    scenario = load_scenario("lab_single_cube")
    crash = simulate(scenario, "pd", stop_on_collision=True).summary
    assert crash["collision"] and not crash["reached_goal"]
    assert crash["min_clearance_m"] > -0.05  # stopped at the first touch (100 Hz logs)
    mission = simulate(scenario, "pd").summary
    early = simulate(scenario, "pd", stop_when_reached=True).summary
    assert early["reached_goal"] and early["time_s"] < mission["time_s"]
