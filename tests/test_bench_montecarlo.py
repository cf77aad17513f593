"""The Monte Carlo campaign: one random site run as the benchmark runs it, and its
typed errors."""

from argparse import Namespace

import pytest

from drake_nav.bench.montecarlo import run, run_site
from drake_nav.errors import InputError


def test_one_site_is_run_on_the_realistic_plant_and_scored():
    row = run_site(2, "veshp+erg")
    assert row["seed"] == 2
    assert not row["collision"] and not row["violation"] and row["constraint_violations"] == 0
    assert row["success"] == (not row["timeout"]) and row["success"], row
    assert not row["stuck"] and row["min_clearance_m"] > 0
    assert row["path_length_m"] >= row["planned_length_m"] * 0.9


@pytest.mark.parametrize("change, field", [({"runs": 0}, "--runs"),
                                           ({"method": "teleport"}, "--method"),
                                           ({"jobs": 0}, "--jobs"),
                                           ({"resume": True}, "--resume")])
def test_bad_options_are_typed_errors(change, field):
    args = Namespace(**{"runs": 1, "method": "veshp+erg", "seed": 0, "jobs": 1, "sweep": None,
                        "time_limit": None, "scheduler": None, "results": None, "profile": None,
                        "resume": False, **change})
    with pytest.raises(InputError, match=field):
        run(args)
