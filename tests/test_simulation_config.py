"""SimulationConfig: YAML round trips, typed errors naming the file and the field, and
the config actually applied (integrator, seed, plant) with the same runs as before."""

import dataclasses as dc

import numpy as np
import pytest
from pydrake.systems.analysis import (ExtractSimulatorConfig, ResetIntegratorFromFlags,
                                      Simulator, SimulatorConfig)

from diagrams import MakeNavigationDiagram
from drake_nav.cli import main
from drake_nav.errors import InputError, ScenarioError
from drake_nav.scenario import load_scenario
from drake_nav.simulation import simulate
from drake_nav.simulation_config import (SimulationConfig, dump_simulation_config,
                                         load_simulation_config, make_simulator,
                                         resolve_simulation_config)


def test_default_yaml_is_the_dataclass_defaults():
    assert dump_simulation_config(load_simulation_config("default")) == (
        dump_simulation_config(SimulationConfig()))


def test_yaml_round_trip(tmp_path):
    config = SimulationConfig(random_seed=7, plant="realistic", perception="oracle",
                              log_period=0.02, lcm_url="udpm://239.255.76.67:7667",
                              simulator=SimulatorConfig(integration_scheme="runge_kutta3",
                                                        max_step_size=0.005,
                                                        target_realtime_rate=1.0))
    path = tmp_path / "run.yaml"
    path.write_text(dump_simulation_config(config))
    loaded = load_simulation_config(path)
    assert dump_simulation_config(loaded) == dump_simulation_config(config)
    assert (loaded.random_seed, loaded.simulator.max_step_size) == (7, 0.005)


def test_a_partial_simulator_block_keeps_the_other_defaults(tmp_path):
    path = tmp_path / "seed.yaml"
    path.write_text("random_seed: 3\nsimulator: {target_realtime_rate: 1.0}\n")
    config = load_simulation_config(path)
    assert config.random_seed == 3 and config.simulator.target_realtime_rate == 1.0
    assert config.simulator.integration_scheme == "runge_kutta2"
    assert config.simulator.max_step_size == 0.01


@pytest.mark.parametrize("text, field, reason", [
    ("random_seed: -1", "random_seed", "must not be negative"),
    ("random_seed: abc", "random_seed", "expected an integer"),
    ("plant: rubber", "plant", "unknown plant 'rubber'"),
    ("perception: sonar", "perception", "unknown perception"),
    ("log_period: -0.1", "log_period", ">= 0"),
    ("lcm_url: xyz://here", "lcm_url", "unknown LCM provider"),
    ("colour: red", "colour", "unknown field 'colour'"),
    ("simulator: {foo: 1}", "simulator.foo", "unknown field 'foo'"),
    ("simulator: {max_step_size: x}", "simulator.max_step_size", "expected a number"),
    ("simulator: {max_step_size: 0}", "simulator.max_step_size", "must be positive"),
    ("simulator: {integration_scheme: rk9}", "simulator.integration_scheme", "'rk9'"),
    ("simulator: {start_time: 1.0}", "simulator.start_time", "must be 0"),
])
def test_a_bad_field_is_an_input_error_naming_file_and_field(tmp_path, text, field, reason):
    path = tmp_path / "bad.yaml"
    path.write_text(text + "\n")
    with pytest.raises(InputError) as caught:
        load_simulation_config(path)
    error = caught.value
    assert not isinstance(error, ScenarioError)  # a config file, not a scenario
    assert (error.source, error.field) == (str(path), field), str(error)
    assert reason in error.reason


def test_a_missing_file_names_it():
    with pytest.raises(InputError, match="nowhere.yaml: file not found"):
        load_simulation_config("nowhere.yaml")


def test_a_bad_keyword_names_the_keyword():
    with pytest.raises(InputError) as caught:
        resolve_simulation_config(SimulationConfig(), seed=-1)
    assert caught.value.field == "seed"
    bad = dc.replace(SimulationConfig(), plant="rubber")
    with pytest.raises(InputError) as caught:
        resolve_simulation_config(bad)
    assert (caught.value.source, caught.value.field) == ("SimulationConfig", "plant")


def _diagram():
    return MakeNavigationDiagram(load_scenario("lab_single_cube"), "pd")


def test_the_default_integrator_is_the_one_simulate_used():
    """RK2 with 10 ms steps, exactly as ResetIntegratorFromFlags set it before."""
    diagram = _diagram()
    before = Simulator(diagram)
    ResetIntegratorFromFlags(before, "runge_kutta2", 0.01)
    now = make_simulator(diagram, SimulationConfig())
    assert type(now.get_integrator()).__name__ == "RungeKutta2Integrator"
    assert repr(ExtractSimulatorConfig(now)) == repr(ExtractSimulatorConfig(before))


def test_the_configs_integrator_is_applied():
    config = SimulationConfig(simulator=SimulatorConfig(
        integration_scheme="explicit_euler", max_step_size=0.004, target_realtime_rate=0.5))
    simulator = make_simulator(_diagram(), config)
    applied = ExtractSimulatorConfig(simulator)
    assert applied.integration_scheme == "explicit_euler"
    assert simulator.get_integrator().get_maximum_step_size() == 0.004
    assert simulator.get_target_realtime_rate() == 0.5


def test_the_configs_seed_and_plant_reach_the_station_and_the_lidar():
    config = SimulationConfig(random_seed=7, plant="realistic")
    diagram = MakeNavigationDiagram(load_scenario("construction_site"), config=config)
    station = diagram.GetSubsystemByName("station")
    assert station.GetSubsystemByName("pose_sensor").seed == 7
    assert type(station.GetSubsystemByName("plant")).__name__ == "LaggedUnicyclePlant"
    assert diagram.GetSubsystemByName("lidar").seed == 7


def test_simulate_runs_the_config_and_its_keywords_alike():
    scenario = load_scenario("lab_single_cube")
    by_keywords = simulate(scenario, "pd", time_limit=1.0, plant="realistic", seed=2)
    by_config = simulate(scenario, "pd", time_limit=1.0,
                         config=SimulationConfig(random_seed=2, plant="realistic"))
    np.testing.assert_array_equal(by_keywords.poses, by_config.poses)
    euler = SimulationConfig(random_seed=2, plant="realistic", simulator=SimulatorConfig(
        integration_scheme="explicit_euler", max_step_size=0.01))
    other = simulate(scenario, "pd", time_limit=1.0, config=euler)
    assert np.abs(other.poses - by_config.poses).max() > 1e-6  # its integrator ran


def test_cli_config_bad_field_exits_2_with_one_line(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("simulator: {max_step_size: -1}\n")
    assert main(["simulate", "lab_single_cube", "--config", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.strip() == (f"drake-nav: error: {path}: simulator.max_step_size: must be a "
                           "finite number >= 0, got -1.0")


def test_cli_config_runs(tmp_path):
    path = tmp_path / "run.yaml"
    path.write_text("random_seed: 4\nplant: realistic\n")
    assert main(["simulate", "lab_single_cube", "--method", "pd", "--config", str(path),
                 "--time-limit", "1", "--json", str(tmp_path / "o.json")]) == 0
