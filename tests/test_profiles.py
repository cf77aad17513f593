"""Named parameter profiles (models/profiles/, docs/speed.md): typed loading, the
paper's parameters as ``paper``, the default ``fast``, and bad names rejected."""

import dataclasses as dc
import pickle

import pytest

from drake_nav.cli import main
from drake_nav.errors import InputError
from drake_nav.governor.parameters import (DEFAULT_PROFILE, GovernorParameters,
                                           governor_parameters, load_profile,
                                           profile_names, with_profile)
from drake_nav.scenario import load_scenario
from drake_nav.control import StabilizerGains


def test_paper_and_fast_profiles_exist_and_fast_is_the_default():
    assert {"paper", "fast"} <= set(profile_names())
    assert DEFAULT_PROFILE == "fast"


def test_paper_profile_keeps_the_papers_parameters():
    robot = with_profile(load_scenario("construction_site"), "paper").robot_model
    params = governor_parameters(robot)
    paper = GovernorParameters()
    for name in ("kappa_p", "kappa_u", "kappa_o", "horizon", "step", "delta_p", "delta_u",
                 "eta"):
        assert getattr(params, name) == getattr(paper, name), name
    gains = StabilizerGains.for_sensor(0.0, robot)
    assert (gains.k1, gains.k2, gains.k3) == (0.8, 2.5, 3.0)


def test_fast_profile_is_valid_and_faster_in_open_space():
    scenario = load_scenario("construction_site")
    fast = governor_parameters(with_profile(scenario, "fast").robot_model)
    paper = governor_parameters(with_profile(scenario, "paper").robot_model)
    v_max = scenario.robot_model.v_max
    assert fast.cruise_speed(v_max) > 1.5 * paper.cruise_speed(v_max)
    # δ_p and δ_u (docs/design.md) are kept: only how the margin is used changes.
    assert (fast.delta_p, fast.delta_u) == (paper.delta_p, paper.delta_u)


def test_profile_survives_replace_and_pickle():
    scenario = with_profile(load_scenario("lab_single_cube"), "paper")
    assert dc.replace(scenario, name="x").profile == "paper"
    assert pickle.loads(pickle.dumps(scenario)).profile == "paper"
    assert with_profile(scenario, "fast").profile == "fast"


def test_unknown_profile_is_an_input_error_naming_the_option(capsys):
    with pytest.raises(InputError, match="--profile"):
        load_profile("nope")
    assert main(["simulate", "lab_single_cube", "--profile", "nope"]) == 2
    assert "--profile" in capsys.readouterr().err


@pytest.mark.parametrize("value", [0.5, 0.0, float("nan"), float("inf")])
def test_a_lead_speed_factor_below_one_or_not_finite_is_an_input_error(value):
    with pytest.raises(InputError, match="lead_speed_factor"):
        GovernorParameters(lead_speed_factor=value)
