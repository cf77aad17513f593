"""Liveness by design: generated classes of scene (drake_nav.scenes), each run with the
default stack (veshp+erg, lidar perception) must end in its expected outcome, with no
collision and no violated constraint. Seeds are fixed; the scenes are generated."""

import pytest

from drake_nav import scenes
from drake_nav.simulation import simulate

CASES = [
    *[(scenes.doorway, (seed, extra)) for seed, extra in ((0, 0.1), (1, 0.1), (2, 0.3))],
    *[(scenes.drum_in_corridor, (seed,)) for seed in (0, 1, 2)],
    *[(scenes.tight_start_goal, (seed,)) for seed in (0, 1)],
    *[(scenes.closed_doorway, (seed, True)) for seed in (0, 1)],
    *[(scenes.closed_doorway, (seed, False)) for seed in (0, 1)],
]


@pytest.mark.parametrize("make, arguments", CASES,
                         ids=[f"{m.__name__}{a}" for m, a in CASES])
def test_the_stack_reaches_or_reports_blocked(make, arguments):
    scenario, expected = make(*arguments)
    summary = simulate(scenario, "veshp+erg").summary
    assert summary["collision"] is False
    assert summary["constraint_violations"] == 0
    assert summary["outcome"] == expected, summary
    if expected == "blocked":
        assert "unreachable" in summary["blocked"]
