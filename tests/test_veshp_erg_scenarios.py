"""``--method veshp+erg`` through the whole diagram: the governor follows the planned
path, goes round the unmodelled obstacle, and reaches every goal with zero violated
constraints (issue 3 with the planner; paper Table 1's VESHP+ERG row)."""

import numpy as np
import pytest

from drake_nav.scenario import load_scenario
from drake_nav.simulation import simulate

#: The paper's Table 1, ERG row: path length (m) without and with the bucket.
PAPER_ERG_PATH = {False: 25.162, True: 25.876}


@pytest.mark.parametrize("name, unmodelled", [
    ("lab_single_cube", True), ("lab_two_cubes", True), ("construction_site", True)])
def test_veshp_erg_reaches_every_goal_safely(name, unmodelled):
    # The paper's experiment: the governor knows the unmodelled bucket from t = 0
    # (tests/test_liveness.py covers the sensed world).
    result = simulate(load_scenario(name), "veshp+erg", include_unmodelled=unmodelled,
                      perception="oracle")
    summary = result.summary
    assert summary["reached_goal"] and not result.stuck, summary
    assert not summary["collision"] and summary["constraint_violations"] == 0, summary
    # The raw obstacle margin (not clipped at 0 as Δ_T is) never goes below zero.
    assert np.all(result.margins[:, 2] > -1e-9)
    # The robot drives the planned path: at most a detour round the bucket longer.
    assert summary["path_length_m"] < summary["planned_length_m"] + 1.2
    # No crawling: the mean speed is at least 3/4 of the governor's cruise speed
    # (0.45 m/s for the Husky; the rest is the start, the detour and the final
    # convergence).
    assert summary["path_length_m"] / summary["time_s"] > 0.3
    if name == "construction_site":
        assert summary["path_length_m"] < PAPER_ERG_PATH[unmodelled]
