"""Recovery (docs/design.md, "Recovery"): when the map grows into the robot's own
obstacle margin (a detection seen late, grown by its uncertainty), the governor moves
the robot away or along it, never closer, instead of freezing; once clear it goes on
as before. With the rule switched off the same robot never moves."""

import numpy as np
import pytest

from drake_nav.geometry import ObstacleSet
from drake_nav.governor import ReferenceGovernor
from drake_nav.governor import reference_governor
from drake_nav.scenario import Obstacle
from test_erg_invariance import HI, HUSKY, LO, PERIOD, _step, assert_no_violation

#: A wall along y = 0 (below the robot) and a goal beyond its end, ahead.
WALL = Obstacle(polygon=[[-3.0, -1.0], [2.0, -1.0], [2.0, 0.0], [-3.0, 0.0]])
GOAL = (3.0, 1.0)


def _run(gap, heading=0.0, periods=1200, recovery=True, monkeypatch=None):
    """The robot starting ``gap`` (m) beyond its radius from the wall, facing
    ``heading``: the true poses' clearances (m) and whether q_v ever moved."""
    if not recovery:
        monkeypatch.setattr(reference_governor.ReferenceGovernor, "_dsm",
                            lambda self, margins, own: margins.dsm(self.params))
    obstacles = ObstacleSet([WALL])
    governor = ReferenceGovernor(HUSKY, LO, HI)
    q = np.array([-2.0, HUSKY.radius + gap, heading])
    state = governor.initial_state(q, obstacles)
    start_q_v, positions, commands = state.q_v, [], []
    for k in range(periods):
        state = governor.update(state, q, GOAL, obstacles, 0.0, k * PERIOD)
        q, step_positions, step_commands = _step(q, state.q_v)
        positions.extend(step_positions)
        commands.extend(step_commands)
    clearance = obstacles.clearance(np.array(positions), HUSKY.radius)
    moved = np.hypot(*np.subtract(state.q_v[:2], start_q_v[:2])) > 0.5
    return clearance, moved, positions, commands, obstacles, state


@pytest.mark.parametrize("gap", [0.002, 0.01, 0.03])
@pytest.mark.parametrize("heading", [0.0, 0.6])
def test_a_robot_inside_its_margin_moves_on_without_coming_closer(gap, heading):
    clearance, moved, positions, commands, obstacles, state = _run(gap, heading)
    assert moved and not state.stuck
    # Never closer than it started (to within the integrator's error), and every
    # constraint held.
    assert clearance.min() >= gap - 1e-3
    assert_no_violation(obstacles, positions, commands)
    # Clear of its margin again, and on to the goal.
    assert np.hypot(positions[-1][0] - GOAL[0], positions[-1][1] - GOAL[1]) < 0.5


def test_without_the_rule_the_same_robot_freezes(monkeypatch):
    _, moved, *_ = _run(0.01, recovery=False, monkeypatch=monkeypatch)
    assert not moved


def test_no_recovery_with_the_estimate_inside_an_obstacle():
    governor = ReferenceGovernor(HUSKY, LO, HI)
    obstacles = ObstacleSet([WALL])
    assert governor.safety.own_margin([0.0, -0.5, 0.0], obstacles) == -np.inf
    assert governor.safety.own_margin([0.0, HUSKY.radius + 0.01, 0.0], obstacles) < 0.0
    assert governor.safety.own_margin([0.0, 3.0, 0.0], obstacles) > 0.0


def test_a_map_that_overlaps_the_robot_is_left_too():
    # A detection grown 1 cm into the robot's disk (the map's growth, not a contact).
    clearance, moved, *_, state = _run(-0.01)
    assert moved and not state.stuck
    assert clearance.min() >= -0.01 - 1e-3
