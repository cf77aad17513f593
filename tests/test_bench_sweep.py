"""Sweep files (``bench montecarlo --sweep``): bad ones exit 2 naming the file, the
field and the reason; good ones cross their values with the seeds, each value where
the one table says it goes."""

import dataclasses as dc
from argparse import Namespace
from types import SimpleNamespace

import pytest

from drake_nav import MODELS_DIR, simulation
from drake_nav.bench import montecarlo, sweep
from drake_nav.cli import main


@pytest.mark.parametrize("text, field, reason", [
    ("speed: [1.0]\n", "speed", "unknown field 'speed'"),
    ("plant: []\n", "plant", "empty list"),
    ("arrival_probability: [0.5, 1.5]\n", "arrival_probability[1]", "must be in (0, 1]"),
    ("noise_xy_m: [-0.1]\n", "noise_xy_m[0]", "must be a finite number >= 0"),
    ("noise_theta_rad: [fast]\n", "noise_theta_rad[0]", "expected a number"),
    ("plant: kinematic\n", "plant", "expected a list"),
    ("plant: [kinematic, kinematic]\n", "plant[1]", "listed twice"),
    ("plant: [wheeled]\n", "plant[0]", "unknown value 'wheeled'"),
    ("robot: [r2d2]\n", "robot[0]", "unknown robot model 'r2d2'"),
    ("", "", "the file is empty"),
    ("{}\n", "", "lists no parameter"),
    ("plant: [kinematic\n", "", "not valid YAML"),
])
def test_a_bad_sweep_file_exits_2_with_its_reason(tmp_path, capsys, text, field, reason):
    path = tmp_path / "sweep.yaml"
    path.write_text(text)
    assert main(["bench", "montecarlo", "--runs", "1", "--jobs", "1", "--sweep", str(path)]) == 2
    message = capsys.readouterr().err.strip()
    assert message.startswith(f"drake-nav: error: {path}") and len(message.splitlines()) == 1
    assert f": {field}: " in message if field else True
    assert reason in message, message


def test_a_missing_sweep_file_exits_2(tmp_path, capsys):
    path = tmp_path / "nowhere.yaml"
    assert main(["bench", "montecarlo", "--runs", "1", "--sweep", str(path)]) == 2
    assert "file not found" in capsys.readouterr().err


def _simulate_without_profile(scenario, method="veshp+erg", *, plant="kinematic", seed=0,
                              time_limit=None):
    raise AssertionError("not to be run")


def test_a_key_that_this_builds_simulate_does_not_take_is_refused(tmp_path, monkeypatch,
                                                                    capsys):
    monkeypatch.setattr(simulation, "simulate", _simulate_without_profile)
    path = tmp_path / "sweep.yaml"
    path.write_text("plant: [kinematic]\nprofile: [cautious]\n")
    assert main(["bench", "montecarlo", "--runs", "1", "--sweep", str(path)]) == 2
    message = capsys.readouterr().err
    assert f"{path}: profile: not supported by this build" in message


def test_every_key_of_the_table_is_in_the_files_schema():
    assert [f.name for f in dc.fields(sweep.Sweep)] == list(sweep.PARAMETERS)
    values = sweep.load_sweep(MODELS_DIR / "sweeps" / "example.yaml")  # the docs' example
    assert len(sweep.combinations(values)) == 6


def test_values_go_where_the_table_says(monkeypatch):
    calls = []

    def fake_simulate(scenario, method, *, seed, time_limit, plant, profile=None):
        calls.append((scenario, method, seed, time_limit, plant, profile))
        return SimpleNamespace(stuck=False, summary={
            "scenario": scenario.name, "reached_goal": True, "collision": False,
            "constraint_violations": 0, "time_s": 1.0, "path_length_m": 1.0,
            "planned_length_m": 1.0, "min_clearance_m": 0.5, "max_estimation_error_m": 0.0,
            "outcome": "reached", "t_bound_s": 1.0, "time_ratio": 1.0})

    monkeypatch.setattr(simulation, "simulate", fake_simulate)
    row = montecarlo.run_site(3, "erg", time_limit=5.0, arrival_probability=0.2,
                              noise_xy_m=0.05, robot="jackal", plant="kinematic",
                              profile="cautious")
    (scenario, method, seed, time_limit, plant, profile), = calls
    assert (method, seed, time_limit, plant, profile) == ("erg", 3, 5.0, "kinematic", "cautious")
    assert scenario.robot.model == "jackal"
    assert (scenario.sensor.arrival_probability, scenario.sensor.noise_xy_m) == (0.2, 0.05)
    assert row["outcome"] == "reached" and row["success"]  # the summary passes through


def test_the_product_of_the_values_times_the_seeds_becomes_runs(tmp_path, monkeypatch):
    monkeypatch.setattr(montecarlo, "run_site", lambda **kw: {
        **kw, "success": True, "collision": False, "violation": False, "timeout": False,
        "stuck": False, "constraint_violations": 0, "min_clearance_m": 0.5, "time_ratio": 1.0,
        "outcome": "reached", "route_exists": True})
    path = tmp_path / "sweep.yaml"
    path.write_text("plant: [kinematic, realistic]\narrival_probability: [0.5, 0.2]\n")
    result = montecarlo.run(Namespace(runs=3, method="erg", seed=10, sweep=str(path),
                                      time_limit=None, jobs=1, scheduler=None,
                                      results=None, resume=False, profile=None))
    assert result["runs"] == 12 and result["success_rate"] == 1.0
    assert result["sweep"] == {"plant": ["kinematic", "realistic"],
                               "arrival_probability": [0.5, 0.2]}
    assert [(r["plant"], r["arrival_probability"], r["seed"]) for r in result["sites"]][:4] == [
        ("kinematic", 0.5, 10), ("kinematic", 0.5, 11), ("kinematic", 0.5, 12),
        ("kinematic", 0.2, 10)]
