"""The navigation field, one test per defect of the printed field (SPEC §4)."""

import math

import numpy as np
import pytest

from drake_nav.errors import InputError
from drake_nav.geometry import ObstacleSet
from drake_nav.governor import GovernorParameters, NavigationField
from drake_nav.scenario import Obstacle

CUBE = Obstacle(polygon=[[-2.45, -0.45], [-1.55, -0.45], [-1.55, 0.45], [-2.45, 0.45]])
RADIUS = 0.6
PARAMS = GovernorParameters()


def _field(obstacles=(CUBE,)):
    return NavigationField(RADIUS, (-9, -9), (9, 9), PARAMS), ObstacleSet(list(obstacles))


def test_defect1_parameters_must_be_ordered():
    """The paper's ε = 0.7 < ε* = 0.9 contradicts ε* ∈ (0, ε): rejected."""
    with pytest.raises(InputError, match="influence"):
        GovernorParameters(influence=0.7, vortex=0.9)
    with pytest.raises(InputError):
        GovernorParameters(cancellation=0.04)  # below the safety margin δ
    p = GovernorParameters()
    assert p.obstacle_margin < p.cancellation < p.vortex < p.influence


def test_defect2_no_zero_on_the_approach_to_a_cube_with_the_goal_behind():
    """Goal straight behind the cube: along the whole line in front of it the field
    never vanishes (the radial magnitude is < 1 at the vortex boundary)."""
    field, obstacles = _field()
    for x in np.linspace(-1.55 + RADIUS + 0.02, 1.0, 120):
        (fx, fy), _ = field.evaluate((x, 0.0), (-4.0, 0.0), obstacles, {}, heading=math.pi)
        assert math.hypot(fx, fy) > 0.3, x


def test_defect3_the_direction_is_latched_at_exact_symmetry():
    """Integrate p_v under the field from straight in front of the cube: it goes
    round one side (deterministically), never back across the cube-goal line."""
    field, obstacles = _field()
    p, latches, heading = np.array([0.0, 0.0]), {}, math.pi
    ys = []
    for _ in range(800):
        (fx, fy), latches = field.evaluate(p, (-4.0, 0.0), obstacles, latches, heading=heading)
        if math.hypot(fx, fy) < 1e-9:
            break
        heading = math.atan2(fy, fx)
        p = p + 0.02 * np.array([fx, fy])
        if p[0] > -3.0:  # until past the cube (near the goal the 2 cm steps overshoot)
            ys.append(p[1])
    ys = np.array(ys)
    assert np.linalg.norm(p - [-4.0, 0.0]) < 0.03  # reached the goal (steps of 2 cm)
    side = np.sign(ys[np.argmax(np.abs(ys))])
    assert np.all(ys * side > -1e-9)  # never on the other side of the cube-goal line
    # Same inputs, same side: the choice is deterministic.
    (_, fy), _ = field.evaluate((-0.3, 0.0), (-4.0, 0.0), obstacles, {}, heading=math.pi)
    assert np.sign(fy) == side


def test_defect4_no_inward_component_at_the_cancellation_clearance():
    """At clearance δ_m round the cube, with the goal anywhere, F·n ≥ 0: p_v never
    gets closer than δ_m (> δ), so a reference at rest keeps a positive margin."""
    field, obstacles = _field()
    cube = obstacles
    rng = np.random.default_rng(1)
    for angle in np.linspace(-math.pi, math.pi, 73):
        # A point at clearance δ_m from the cube in direction `angle` from its centre.
        direction = np.array([math.cos(angle), math.sin(angle)])
        lo, hi = 0.0, 3.0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            d = cube.signed_distance([[-2.0, 0.0] + mid * direction])[0, 0] - RADIUS
            lo, hi = (mid, hi) if d < PARAMS.cancellation else (lo, mid)
        point = np.array([-2.0, 0.0]) + hi * direction
        _, *n = cube.distance_and_normal_at(*point, 0)
        goals = rng.uniform(-8, 8, (8, 2))
        # (A goal nearer the cube than 2 δ_m lowers its δ_m,i to let p_v reach it.)
        goals = goals[cube.signed_distance(goals)[:, 0] - RADIUS > 2 * PARAMS.cancellation]
        for goal in goals:
            (fx, fy), _ = field.evaluate(point, goal, obstacles, {}, heading=0.0)
            assert fx * n[0] + fy * n[1] >= -1e-9


def test_walls_push_back_a_goal_outside_the_bounds():
    """A goal beyond the tightened bound: the field vanishes at the wall's
    cancellation clearance (p_v stops there, stuck), never beyond the bound."""
    field, obstacles = _field(())
    (fx, fy), _ = field.evaluate((9.0 - 0.0, 0.0), (12.0, 0.0), obstacles, {})
    assert fx <= 1e-9


def test_clusters_are_obstacles_the_robot_cannot_pass_between():
    a = Obstacle(polygon=[[0, 0], [1, 0], [1, 1], [0, 1]])
    b = Obstacle(polygon=[[2.2, 0], [3, 0], [3, 1], [2.2, 1]])  # 1.2 m gap < 1.3 m
    c = Obstacle(polygon=[[5, 0], [6, 0], [6, 1], [5, 1]])  # 2 m gap
    field, obstacles = _field([a, b, c])
    labels = field.clusters(obstacles)
    assert labels[0] == labels[1] != labels[2]
