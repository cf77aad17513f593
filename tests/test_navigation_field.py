"""The navigation field, one test per defect of the printed field (docs/design.md)."""

import math

import numpy as np
import pytest

from drake_nav.errors import InputError
from drake_nav.geometry import ObstacleSet
from drake_nav.governor import GovernorParameters, NavigationField
from drake_nav.scenario import Cylinder, Obstacle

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


def test_blocked_pairs_are_gaps_the_field_cannot_take_p_v_through():
    """A pair is blocked when its gap is below 2 r + δ_m,i + δ_m,j (= 1.5 m): the
    field keeps p_v δ_m from each. A 1.44 m gap (construction_site's rebar stack and
    pallets) is blocked although the prediction's 2 (r + δ) = 1.3 m would pass it."""
    a = Obstacle(polygon=[[0, 0], [1, 0], [1, 1], [0, 1]])
    b = Obstacle(polygon=[[2.44, 0], [3, 0], [3, 1], [2.44, 1]])  # 1.44 m from a
    c = Obstacle(polygon=[[4.55, 0], [6, 0], [6, 1], [4.55, 1]])  # 1.55 m from b
    field, obstacles = _field([a, b, c])
    terms = field.terms((9.0, 9.0), obstacles)
    assert field.blocked(terms, 0, 1) and field.blocked(terms, 1, 0)
    assert not field.blocked(terms, 1, 2) and not field.blocked(terms, 0, 2)
    # A poorer estimate (0.05 m taken off every clearance) closes the 1.55 m gap.
    assert field.blocked(terms, 1, 2, extra=0.05)
    # Behind a planner the pairs are found only when asked, with the same answers.
    follow = NavigationField(field.radius, field.lower, field.upper, field.params,
                             follow_path=True)
    lazy = follow.terms((9.0, 9.0), obstacles)
    assert lazy.close._pairs is None
    assert [follow.blocked(lazy, i, j) for i, j in ((0, 1), (1, 2), (0, 2))] == [
        True, False, False]


def _follow(field, obstacles, start, goal, heading, steps=3000, step=0.02):
    """p_v integrated along the field (as the governor moves it, at unit speed)."""
    p, latches = np.array(start, float), {}
    trail = [p]
    for _ in range(steps):
        (fx, fy), latches = field.evaluate(p, goal, obstacles, latches, heading=heading)
        if math.hypot(fx, fy) < 1e-9 or np.linalg.norm(p - goal) < 0.03:
            break
        heading = math.atan2(fy, fx)
        p = p + step * np.array([fx, fy])
        trail.append(p)
    return np.array(trail)


def test_a_passable_gap_is_passed_even_with_a_sideways_pull():
    """A 1.58 m gap (8 cm more than 2 r + 2 δ_m) crossed at an angle: the steep
    profile below δ_m holds p_v off the nearer side against the attraction's pull,
    and it goes through to the goal, never closer than δ to either side."""
    north = Obstacle(polygon=[[-0.15, 0.79], [0.15, 0.79], [0.15, 4.0], [-0.15, 4.0]])
    south = Obstacle(polygon=[[-0.15, -4.0], [0.15, -4.0], [0.15, -0.79], [-0.15, -0.79]])
    field, obstacles = _field([north, south])
    trail = _follow(field, obstacles, (-2.5, -1.2), np.array([2.5, 1.0]), 0.4)
    assert np.linalg.norm(trail[-1] - [2.5, 1.0]) < 0.03
    clearance = obstacles.clearance(trail, RADIUS)
    assert clearance.min() > PARAMS.obstacle_margin


def test_a_doorway_is_passed_although_its_sides_are_joined_by_walls():
    """Two partitions joined only through the room's walls are not neighbours: p_v
    goes through the 2.2 m doorway (clockwise round one partition, counter-clockwise
    round the other), as in models/two_rooms.yaml."""
    walls = [Obstacle(polygon=[[-6, 3.5], [6, 3.5], [6, 3.7], [-6, 3.7]]),
             Obstacle(polygon=[[-6, -3.7], [6, -3.7], [6, -3.5], [-6, -3.5]]),
             Obstacle(polygon=[[-0.1, 1.1], [0.1, 1.1], [0.1, 3.5], [-0.1, 3.5]]),
             Obstacle(polygon=[[-0.1, -3.5], [0.1, -3.5], [0.1, -1.1], [-0.1, -1.1]])]
    field, obstacles = _field(walls)
    terms = field.terms((4.0, 1.5), obstacles)
    assert (field.blocked(terms, 0, 2) and field.blocked(terms, 1, 3)
            and not field.blocked(terms, 2, 3))
    trail = _follow(field, obstacles, (-4.0, -1.5), np.array([4.0, 1.5]), 0.0)
    assert np.linalg.norm(trail[-1] - [4.0, 1.5]) < 0.03


def test_no_zero_in_the_pocket_of_a_blocked_pair():
    """The goal pulls p_v into the pocket between two blocked neighbours: the latched
    vortex of one drives p_v into the other, whose vortex then takes over in the same
    direction (chained), so the field never vanishes there."""
    rebar = Obstacle(polygon=[[0.5, 0.0], [2.5, 0.0], [2.5, 0.8], [0.5, 0.8]])
    pallets = Obstacle(polygon=[[-1.5, 2.0], [-0.3, 2.0], [-0.3, 3.0], [-1.5, 3.0]])
    field, obstacles = _field([rebar, pallets])
    trail = _follow(field, obstacles, (1.13, 2.3), np.array([1.5, -3.0]), -1.0, steps=1500)
    assert np.linalg.norm(trail[-1] - [1.5, -3.0]) < 0.03


def test_a_goal_the_robot_cannot_stop_at_keeps_p_v_off_by_the_full_cancellation():
    """Defect 4: a goal's δ_m,i is lowered to half-way between its clearance and δ so
    that p_v can reach it, but a goal inside an obstacle (a waypoint an unmodelled
    bucket covers) cannot be reached at all: there p_v is kept δ_m off and the vortex
    (not faded out near such a goal) takes it round, never to a point where F = 0."""
    bucket = Obstacle(cylinder=Cylinder([0.0, 0.0], 0.4))
    field, obstacles = _field([bucket])
    goal = np.array([0.3, 0.0])  # inside the bucket
    assert field.cancellation(-1.0, PARAMS.obstacle_margin) == PARAMS.cancellation
    p, latches, heading = np.array([-3.0, 0.05]), {}, 0.0
    for _ in range(1500):
        (fx, fy), latches = field.evaluate(p, goal, obstacles, latches, heading=heading)
        assert math.hypot(fx, fy) > 0.1
        heading = math.atan2(fy, fx)
        p = p + 0.02 * np.array([fx, fy])
        assert obstacles.clearance([p], RADIUS)[0] > PARAMS.obstacle_margin
    assert p[0] > 0.4  # went round, past the bucket
