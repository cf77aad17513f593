"""Liveness by design: generated classes of scene (drake_nav.scenes), each run with the
default stack (veshp+erg, lidar perception) must end in its expected outcome, with no
collision and no violated constraint. Seeds are fixed; the scenes are generated.
``stuck`` is never an expected outcome: where a path exists, a stuck run is a defect."""

import pytest

from drake_nav import scenes
from drake_nav.simulation import simulate

CASES = [
    *[(scenes.doorway, (seed, extra), {}) for seed, extra in ((0, 0.1), (1, 0.1), (2, 0.3))],
    # The gap beside an unmodelled drum, from the passable width + 10 cm up; with
    # growth 0 the detection's growth closes the near-passable side and the planner
    # goes round the corridor's wall ends, beside the governor's tightened bounds.
    *[(scenes.drum_in_corridor, (seed,), {"extra": extra})
      for seed, extra in ((0, 0.1), (1, 0.1), (2, 0.1), (3, 0.3), (4, 0.6))],
    (scenes.drum_in_corridor, (0,), {"growth": 0.0}),
    *[(scenes.tight_start_goal, (seed,), {"start_near": near})
      for seed in (0, 1) for near in ("obstacle", "bounds")],
    *[(scenes.closed_doorway, (seed, True), {}) for seed in (0, 1)],
    *[(scenes.closed_doorway, (seed, False), {}) for seed in (0, 1)],
]


@pytest.mark.parametrize("make, arguments, keywords", CASES,
                         ids=[f"{m.__name__}{a}{k or ''}" for m, a, k in CASES])
def test_the_stack_reaches_or_reports_blocked(make, arguments, keywords):
    scenario, expected = make(*arguments, **keywords)
    summary = simulate(scenario, "veshp+erg").summary
    assert summary["collision"] is False
    assert summary["constraint_violations"] == 0
    assert summary["outcome"] == expected, summary
    if expected == "blocked":
        assert "unreachable" in summary["blocked"]
