"""``simulate --via-lcm --plant realistic --latency 0.05``: the fake Husky runs the
realistic base, its poses arrive 50–60 ms late; the governed stack stays safe."""

import json

import pytest

from drake_nav.cli import main
from drake_nav.errors import InputError
from drake_nav.scenario import load_scenario
from drake_nav.simulation import simulate


def test_realistic_plant_with_50_ms_latency_is_safe(tmp_path):
    out = tmp_path / "latency.json"
    assert main(["simulate", "lab_single_cube", "--via-lcm", "--plant", "realistic",
                 "--latency", "0.05", "--json", str(out)]) == 0
    summary = json.loads(out.read_text())
    assert summary["reached_goal"]
    assert not summary["collision"] and summary["constraint_violations"] == 0
    # Noisy, 50 ms old poses of a lagging base: a few cm from the truth.
    assert summary["max_estimation_error_m"] < 0.15


def test_latency_options_are_checked(capsys):
    assert main(["simulate", "lab_single_cube", "--via-lcm", "--latency", "-1"]) == 2
    assert "--latency" in capsys.readouterr().err
    with pytest.raises(InputError, match="latency.*via_lcm"):
        simulate(load_scenario("lab_single_cube"), "pd", latency=0.05)
