"""Scenario files: the shipped ones load; every kind of bad input is a ScenarioError
naming the file, the field and the reason (docs/scenarios.md)."""

import dataclasses as dc
import math

import pytest
import shapely

from drake_nav.errors import InputError, ScenarioError
from drake_nav.geometry import ObstacleSet
from drake_nav.scenario import (
    available_scenarios,
    load_robot_model,
    load_scenario,
    scenario_from_yaml,
)

GOOD = """
name: test
robot: {model: husky_a200}
bounds: {min: [-10.0, -10.0], max: [10.0, 10.0]}
start: [0.0, 0.0, 3.14159]
goals: [[-4.0, 0.0], [0.0, 0.0]]
obstacles:
  - polygon: [[-2.45, -0.45], [-1.55, -0.45], [-1.55, 0.45], [-2.45, 0.45]]
  - cylinder: {center: [3.0, 3.0], radius: 0.3}
    modelled: false
sensor: {rate_hz: 60.0, arrival_probability: 0.8, noise_xy_m: 0.01, noise_theta_rad: 0.01}
"""


def test_shipped_scenarios_load():
    assert {"lab_single_cube", "lab_two_cubes", "construction_site"} <= set(available_scenarios())
    for name in available_scenarios():
        scenario = load_scenario(name)
        assert scenario.name == name
        assert scenario.robot_model.radius > 0


def test_spec_example_loads_with_overrides():
    scenario = scenario_from_yaml(GOOD.replace("{model: husky_a200}",
                                               "{model: husky_a200, radius: 0.5, v_max: 0.8}"))
    robot = scenario.robot_model
    assert (robot.radius, robot.v_max, robot.omega_max) == (0.5, 0.8, 2.0)
    assert [o.modelled for o in scenario.obstacles] == [True, False]
    assert scenario.sensor.arrival_probability == 0.8
    assert len(scenario.without_unmodelled().obstacles) == 1


def test_robot_models_match_spec_table():
    husky, jackal = load_robot_model("husky_a200"), load_robot_model("jackal")
    assert (husky.radius, husky.v_max, husky.omega_max) == (0.60, 1.0, 2.0)
    assert (husky.wheel_radius, husky.track) == (0.1651, 0.555)
    assert (jackal.radius, jackal.v_max, jackal.wheel_radius, jackal.track) == (
        0.333, 2.0, 0.098, 0.37)
    for robot in (husky, jackal):  # the radius circumscribes the footprint
        assert robot.radius == pytest.approx(math.hypot(*robot.footprint) / 2, abs=5e-3)


def test_construction_site_matches_the_paper_geometry():
    scenario = load_scenario("construction_site")
    start, goal = scenario.start[:2], scenario.goals[-1]
    assert math.dist(start, goal) == pytest.approx(15.5, abs=0.1)
    unmodelled = [o for o in scenario.obstacles if not o.modelled]
    assert len(unmodelled) == 1 and unmodelled[0].cylinder is not None
    # The straight line crosses modelled obstacles (so PD must collide).
    line = shapely.LineString([start, goal]).buffer(scenario.robot_model.radius)
    assert any(line.intersects(o.shape()) for o in scenario.modelled_obstacles)


BAD = [
    # (replace this, with that, field named, words in the reason)
    ("name: test", "name: test\ncolour: red", "colour", "unknown field"),
    ("{model: husky_a200}", "{model: husky_a200, radus: 0.5}", "robot.radus", "unknown field"),
    ("{model: husky_a200}", "{model: segway}", "robot.model", "unknown robot model"),
    ("{model: husky_a200}", "{model: husky_a200, radius: -0.5}", "robot.radius", "positive"),
    ("start: [0.0, 0.0, 3.14159]", "start: [.nan, 0.0, 3.14159]", "start[0]", "finite"),
    ("start: [0.0, 0.0, 3.14159]", "start: [0.0, .inf, 0.0]", "start[1]", "finite"),
    ("start: [0.0, 0.0, 3.14159]", "start: [0.0, 0.0]", "start", "[x, y, theta]"),
    ("start: [0.0, 0.0, 3.14159]", "start: [zero, 0.0, 0.0]", "start[0]", "expected a number"),
    ("start: [0.0, 0.0, 3.14159]", "start: [20.0, 0.0, 0.0]", "start", "outside the bounds"),
    ("start: [0.0, 0.0, 3.14159]", "start: [-2.0, 0.0, 0.0]", "start", "inside obstacle"),
    ("start: [0.0, 0.0, 3.14159]", "start: [-1.2, 0.0, 0.0]", "start", "overlaps obstacle"),
    ("goals: [[-4.0, 0.0], [0.0, 0.0]]", "goals: [[-4.0, 0.0], [0.0, 11.0]]", "goals[1]",
     "outside the bounds"),
    ("goals: [[-4.0, 0.0], [0.0, 0.0]]", "goals: [[-2.0, 0.2]]", "goals[0]", "inside obstacle"),
    ("goals: [[-4.0, 0.0], [0.0, 0.0]]", "goals: []", "goals", "at least one goal"),
    ("goals: [[-4.0, 0.0], [0.0, 0.0]]", "goals: [[1.0]]", "goals[0]", "[x, y]"),
    ("- polygon: [[-2.45, -0.45], [-1.55, -0.45], [-1.55, 0.45], [-2.45, 0.45]]",
     "- polygon: [[-2.45, -0.45], [-1.55, -0.45]]", "obstacles[0].polygon", "at least 3"),
    ("- polygon: [[-2.45, -0.45], [-1.55, -0.45], [-1.55, 0.45], [-2.45, 0.45]]",
     "- polygon: [[-2.45, -0.45], [-1.55, 0.45], [-1.55, -0.45], [-2.45, 0.45]]",
     "obstacles[0].polygon", "intersects itself"),
    ("- polygon: [[-2.45, -0.45], [-1.55, -0.45], [-1.55, 0.45], [-2.45, 0.45]]",
     "- polygon: [[-2.45, -0.45], [-1.55, -0.45], [-0.65, -0.45]]", "obstacles[0].polygon",
     "no area"),
    ("- polygon: [[-2.45, -0.45], [-1.55, -0.45], [-1.55, 0.45], [-2.45, 0.45]]",
     "- polygon: [[-2.45, -0.45], [-1.55, -0.45], [-1.55, .nan]]", "obstacles[0].polygon[2][1]",
     "finite"),
    ("- polygon: [[-2.45, -0.45], [-1.55, -0.45], [-1.55, 0.45], [-2.45, 0.45]]",
     "- {}", "obstacles[0]", "exactly one"),
    ("radius: 0.3}", "radius: -0.3}", "obstacles[1].cylinder.radius", "positive"),
    ("radius: 0.3}", "radius: 0.3, height: 2}", "obstacles[1].cylinder.height", "unknown field"),
    ("modelled: false", "modelled: maybe", "obstacles[1].modelled", "true or false"),
    ("max: [10.0, 10.0]", "max: [-20.0, 10.0]", "bounds", "below"),
    ("arrival_probability: 0.8", "arrival_probability: 1.5", "sensor.arrival_probability",
     "(0, 1]"),
    ("noise_xy_m: 0.01", "noise_xy_m: -0.01", "sensor.noise_xy_m", "negative"),
    ("bounds: {min: [-10.0, -10.0], max: [10.0, 10.0]}\n", "", "bounds", "missing"),
    ("sensor: {rate_hz: 60.0, arrival_probability: 0.8, noise_xy_m: 0.01, noise_theta_rad: 0.01}", "lidar: {fov_deg: 400.0}", "lidar.fov_deg", "at most 360"),  # noqa: E501
    ("sensor: {rate_hz: 60.0, arrival_probability: 0.8, noise_xy_m: 0.01, noise_theta_rad: 0.01}", "lidar: {beams: 10}", "lidar.beams", "unknown field"),  # noqa: E501
    ("sensor: {rate_hz: 60.0, arrival_probability: 0.8, noise_xy_m: 0.01, noise_theta_rad: 0.01}", "lidar: {range_max: .nan}", "lidar.range_max", "finite"),  # noqa: E501
    ("sensor: {rate_hz: 60.0, arrival_probability: 0.8, noise_xy_m: 0.01, noise_theta_rad: 0.01}", "lidar: {range_max: 5.0, range_min: 6.0}", "lidar.range_min", "below"),  # noqa: E501
]


@pytest.mark.parametrize("old, new, field, reason", BAD, ids=[b[2] + ":" + b[3] for b in BAD])
def test_bad_input_is_rejected_with_file_field_and_reason(old, new, field, reason):
    assert old in GOOD
    with pytest.raises(ScenarioError) as caught:
        scenario_from_yaml(GOOD.replace(old, new), source="site.yaml")
    error = caught.value
    assert (error.source, error.field) == ("site.yaml", field), str(error)
    assert reason in error.reason
    assert str(error).startswith(f"site.yaml: {field}: ")


@pytest.mark.parametrize(
    "text, reason",
    [("", "empty"), ("name: [unclosed", "not valid YAML at line"), ("- 1\n- 2\n", "mapping"),
     (": : :", "not valid YAML")],
)
def test_not_a_scenario(text, reason):
    with pytest.raises(ScenarioError, match=reason.replace("[", r"\[")):
        scenario_from_yaml(text, source="x.yaml")


def test_missing_file_names_the_path(tmp_path):
    with pytest.raises(ScenarioError, match="file not found"):
        load_scenario(tmp_path / "missing.yaml")
    with pytest.raises(ScenarioError, match="file not found"):
        load_scenario("no_such_scenario")


def test_a_file_path_loads(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(GOOD.replace("name: test\n", ""))
    scenario = load_scenario(path)
    assert scenario.name == "mine"  # defaults to the file's stem


def test_shipped_starts_and_goals_leave_room_for_the_robot():
    for name in available_scenarios():
        scenario = load_scenario(name)
        points = [scenario.start[:2], *scenario.goals]
        clearance = ObstacleSet(scenario.obstacles).clearance(points, scenario.robot_model.radius)
        assert (clearance > 0).all(), name


def test_robot_model_governor_mapping_sets_the_parameters(tmp_path):
    """models/robots/jackal.yaml overrides some governor parameters; the Husky keeps the
    paper's; an unknown name or a bad value is a typed error naming the field."""
    from drake_nav.governor import GovernorParameters
    from drake_nav.governor.parameters import governor_parameters
    from drake_nav.scenario import ROBOTS_DIR, RobotModel, _load_typed

    def load(line):
        text = (ROBOTS_DIR / "husky_a200.yaml").read_text() + line
        return _load_typed(None, RobotModel, text=text, source="r.yaml")

    husky, jackal = load_robot_model("husky_a200"), load_robot_model("jackal")
    assert governor_parameters(husky) == GovernorParameters(model_margin=0.03)
    params = governor_parameters(jackal)
    assert (params.obstacle_margin, params.cancellation, params.kappa_u) == (0.005, 0.015, 2.0)
    assert params.kappa_p == GovernorParameters().kappa_p
    for text, field in (("governor: {kappa_x: 1.0}", "kappa_x"),
                        ("governor: {kappa_u: -1.0}", "kappa_u"),
                        ("governor: {cancellation: 0.01}", "influence")):
        model = dc.replace(husky, governor=load("\n" + text).governor)
        with pytest.raises(InputError) as error:
            governor_parameters(model)
        assert error.value.field == field
    with pytest.raises(InputError, match="expected a number"):
        load("\ngovernor: {kappa_u: fast}")


def test_robot_model_stabilizer_mapping_sets_the_gains(tmp_path, monkeypatch):
    """The Jackal's ``stabilizer:`` mapping (k1 = 3, k3 = 0.5 for BARN); the Husky
    keeps the paper's gains; an unknown or non-positive gain is a typed error naming
    ``stabilizer.FIELD`` when the model file is loaded."""
    from drake_nav.scenario import load_robot_model
    from drake_nav.systems import StabilizerGains
    import drake_nav.scenario as scenario_module

    husky, jackal = load_robot_model("husky_a200"), load_robot_model("jackal")
    assert StabilizerGains.for_sensor(0.0, husky) == StabilizerGains()
    gains = StabilizerGains.for_sensor(0.01, jackal)
    assert (gains.k1, gains.k2, gains.k3, gains.rho_stop) == (3.0, 2.5, 0.5, 0.05)
    robots = tmp_path / "robots"
    robots.mkdir()
    base = (scenario_module.ROBOTS_DIR / "husky_a200.yaml").read_text()
    for text, field in (("stabilizer: {k4: 1.0}", "stabilizer.k4"),
                        ("stabilizer: {k1: 0.0}", "stabilizer.k1")):
        (robots / "bad.yaml").write_text(base + "\n" + text + "\n")
        monkeypatch.setattr(scenario_module, "ROBOTS_DIR", robots)
        with pytest.raises(ScenarioError) as error:
            load_robot_model("bad")
        assert error.value.field == field


def test_robot_model_lidar_block_and_the_scenario_override(tmp_path, monkeypatch):
    """Both robot models carry a laser (docs/perception.md); a scenario's ``lidar:`` replaces it;
    a bad block in a robot-model file names that file and ``lidar.FIELD``."""
    from drake_nav.perception import LidarConfig
    import drake_nav.scenario as scenario_module

    husky, jackal = load_robot_model("husky_a200"), load_robot_model("jackal")
    assert husky.lidar == LidarConfig(270.0, 0.5, 20.0, 20.0, 0.01)
    assert husky.lidar.beam_count == 541
    jackal_laser = (jackal.lidar.beam_count, jackal.lidar.range_max, jackal.lidar.rate_hz)
    assert jackal_laser == (811, 25.0, 15.0)
    assert scenario_from_yaml(GOOD).robot_model.lidar == husky.lidar
    override = scenario_from_yaml(GOOD + "lidar: {fov_deg: 360.0, resolution_deg: 1.0}\n")
    assert override.robot_model.lidar == LidarConfig(fov_deg=360.0, resolution_deg=1.0)
    robots = tmp_path / "robots"
    robots.mkdir()
    base = (scenario_module.ROBOTS_DIR / "husky_a200.yaml").read_text()
    base = base[:base.index("lidar:")]
    for text, field in (("lidar: {fov_deg: 270.0, range_max: -1.0}", "lidar.range_max"),
                        ("lidar: {fov_deg: 270.0, rate: 10.0}", "lidar.rate"),
                        ("lidar: {noise_m: fuzzy}", "lidar.noise_m")):
        (robots / "bad_lidar.yaml").write_text(base + text + "\n")
        monkeypatch.setattr(scenario_module, "ROBOTS_DIR", robots)
        scenario_module._load_robot_file.cache_clear()
        with pytest.raises(ScenarioError) as error:
            load_robot_model("bad_lidar")
        assert (error.value.field, error.value.source) == (field, str(robots / "bad_lidar.yaml"))
