"""The hardware diagram end to end against the fake Husky over memq:// (``--via-lcm``)."""

import functools
import json

import pytest

from diagrams import METHODS
from drake_nav.cli import main
from drake_nav.scenario import load_scenario
from drake_nav.simulation import simulate

#: The best method on this branch: governed ones must also be safe over LCM.
BEST = next(m for m in ("veshp+erg", "erg", "pd") if m in METHODS)
SCENARIOS = ["lab_two_cubes", "construction_site"]


@functools.cache
def _summary(name, method, via_lcm):
    return simulate(load_scenario(name), method, via_lcm=via_lcm).summary


@pytest.mark.parametrize("name", SCENARIOS)
def test_best_method_via_lcm_reaches_the_goal(name):
    summary = _summary(name, BEST, True)
    assert summary["reached_goal"]
    if BEST.endswith("erg"):
        assert not summary["collision"] and summary["constraint_violations"] == 0


@pytest.mark.parametrize("name", SCENARIOS)
def test_pd_via_lcm_matches_the_simulation(name):
    plain, via = _summary(name, "pd", False), _summary(name, "pd", True)
    assert via["reached_goal"] and via["collision"] == plain["collision"]
    assert via["planned_length_m"] == plain["planned_length_m"]
    assert via["path_length_m"] == pytest.approx(plain["path_length_m"], rel=0.02)
    assert via["time_s"] == pytest.approx(plain["time_s"], rel=0.05)
    assert via["min_clearance_m"] == pytest.approx(plain["min_clearance_m"], abs=0.05)
    # The stack drives on the latest noisy, delayed pose: a few cm from the truth.
    assert 0.005 < via["max_estimation_error_m"] < 0.15


def test_cli_simulate_via_lcm_writes_the_simulation_json(tmp_path):
    out = tmp_path / "via.json"
    assert main(["simulate", "lab_two_cubes", "--via-lcm", "--json", str(out)]) == 0
    summary = json.loads(out.read_text())
    assert set(summary) == set(_summary("lab_two_cubes", "pd", False))
    assert summary["reached_goal"] and summary["method"] == "veshp+erg"  # the default
    assert summary["constraint_violations"] == 0
