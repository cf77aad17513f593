"""Property-based test of the governor (issue 9, hypothesis): on random scenes of
cylinders and polygons, from any admissible start, with any reference — inside an
obstacle, behind one, outside the bounds, or moving between updates — no constraint is
ever violated: clearance, inputs and bounds hold at every sample of the true motion."""

import math

import numpy as np
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from drake_nav.geometry import ObstacleSet
from drake_nav.governor import ReferenceGovernor
from drake_nav.scenario import Cylinder, Obstacle
from test_erg_invariance import HI, HUSKY, LO, PERIOD, _step, assert_no_violation

inner = st.floats(-4.5, 4.5, allow_nan=False)
anywhere = st.floats(-9.0, 9.0, allow_nan=False)


@st.composite
def obstacle(draw):
    center = [draw(inner), draw(inner)]
    if draw(st.booleans()):
        return Obstacle(cylinder=Cylinder(center, draw(st.floats(0.1, 1.0))))
    width, height = draw(st.floats(0.2, 4.0)), draw(st.floats(0.2, 1.5))
    angle = draw(st.floats(0.0, math.pi))
    c, s = math.cos(angle), math.sin(angle)
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [width / 2, height / 2]
    return Obstacle(polygon=(corners @ np.array([[c, s], [-s, c]]) + center).tolist())


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.filter_too_much])
@given(obstacles=st.lists(obstacle(), min_size=1, max_size=8),
       start=st.tuples(inner, inner, st.floats(-math.pi, math.pi)),
       goals=st.lists(st.tuples(anywhere, anywhere), min_size=1, max_size=3),
       switch_every=st.integers(20, 200))
def test_no_constraint_is_ever_violated_whatever_the_reference(obstacles, start, goals,
                                                              switch_every):
    obstacles = ObstacleSet(obstacles)
    q = np.array(start, float)
    assume(obstacles.clearance([q[:2]], HUSKY.radius)[0] > 0.05)  # an admissible start
    governor = ReferenceGovernor(HUSKY, LO, HI)
    state = governor.initial_state(q, obstacles)
    positions, commands = [], []
    for k in range(320):  # 8 s; the reference jumps every `switch_every` updates
        goal = np.array(goals[(k // switch_every) % len(goals)])
        state = governor.update(state, q, goal, obstacles, 0.0, k * PERIOD)
        q, step_positions, step_commands = _step(q, state.q_v)
        positions.extend(step_positions)
        commands.extend(step_commands)
    assert_no_violation(obstacles, positions, commands)
    assert shapely.box(*LO, *HI).contains(shapely.Point(q[:2]))
