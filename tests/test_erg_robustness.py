"""The governor under model mismatch (issue 9, item 3): the realistic plant (velocity
lag, acceleration limits) with sparse, noisy pose estimates."""

import dataclasses as dc

import pytest

from drake_nav.scenario import SensorConfig, load_scenario
from drake_nav.simulation import simulate

#: A 60 Hz camera of 2 cm / 0.02 rad noise that delivers one frame in five.
SPARSE_NOISY = SensorConfig(60.0, 0.2, 0.02, 0.02)


@pytest.mark.parametrize("name", ["lab_single_cube", "lab_two_cubes", "two_rooms"])
def test_realistic_plant_on_sparse_noisy_estimates_is_safe(name):
    scenario = dc.replace(load_scenario(name), sensor=SPARSE_NOISY)
    result = simulate(scenario, "erg", plant="realistic", seed=3)
    summary = result.summary
    assert not summary["collision"]
    assert summary["constraint_violations"] == 0
    assert summary["reached_goal"] and not result.stuck
