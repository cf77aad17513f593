"""The NMPC formulation (drake_nav.nmpc) against hand-made cases."""

import dataclasses as dc

import numpy as np
import pytest
import shapely

from drake_nav.geometry import ObstacleSet
from drake_nav.nmpc import (
    ConvexPieces,
    NmpcParameters,
    NmpcProblem,
    convex_pieces,
    rollout,
    shifted,
)
from drake_nav.scenario import Bounds, Cylinder, Obstacle, load_robot_model

HUSKY = load_robot_model("husky_a200")
OPEN = Bounds(min=[-10.0, -10.0], max=[10.0, 10.0])
PERIOD = 1 / 40


def _closed_loop(problem, pose, goal, steps):
    """Runs the receding horizon on the exact model: yields (pose, solution) per step."""
    pose, warm, command = np.asarray(pose, float), None, np.zeros(2)
    for _ in range(steps):
        solution = problem.solve(pose, goal, warm, command)
        yield pose, solution
        command = solution.inputs[0]
        pose = rollout(pose, [command], PERIOD)[1]
        warm = shifted(solution.inputs, pose, PERIOD, problem.params.step)


def _arc(pose, v, omega, t):
    """Closed-form unicycle motion under constant (v, ω ≠ 0) for t s."""
    x, y, theta = pose
    return np.array([x + v / omega * (np.sin(theta + omega * t) - np.sin(theta)),
                     y - v / omega * (np.cos(theta + omega * t) - np.cos(theta)),
                     theta + omega * t])


def test_rollout_is_the_exact_motion_under_a_zero_order_hold():
    inputs = [[0.8, 1.5], [-0.4, -1.8], [0.9, 1e-3]]
    poses = rollout([1.0, -2.0, 0.3], inputs, 0.1)
    expected = [np.array([1.0, -2.0, 0.3])]
    for v, omega in inputs:
        expected.append(_arc(expected[-1], v, omega, 0.1))
    np.testing.assert_allclose(poses, expected, atol=1e-12)
    np.testing.assert_allclose(rollout([0, 0, 0], [[0.5, 0.0]], 0.2)[1], [0.1, 0, 0])


def test_shifted_warm_start_starts_at_the_pose_and_averages_the_inputs():
    inputs = np.array([[0.4, 0.0], [0.8, 1.0], [0.8, 1.0]])
    poses, moved = shifted(inputs, [1.0, 1.0, 0.0], 0.025, 0.1)
    np.testing.assert_allclose(moved, [[0.5, 0.25], [0.8, 1.0], [0.8, 1.0]])
    np.testing.assert_allclose(poses, rollout([1.0, 1.0, 0.0], moved, 0.1))


def test_a_straight_run_reaches_the_goal_within_the_input_limits():
    problem = NmpcProblem(HUSKY, [], OPEN)
    goal = np.array([3.0, 1.0])
    for pose, solution in _closed_loop(problem, [0.0, 0.0, 0.0], goal, 240):
        assert solution.success
        assert np.all(np.abs(solution.inputs) <= problem.input_limits + 1e-7)
        if np.linalg.norm(pose[:2] - goal) < 0.02:
            break
    else:
        pytest.fail(f"the goal was not reached within 6 s: stopped at {pose}")


def _cluttered():
    """A cylinder just below the straight line to the goal and a non-convex L above the
    way around it: both constraints bind on the way."""
    cylinder = Obstacle(cylinder=Cylinder(center=[2.0, -0.3], radius=0.4))
    ell = Obstacle(polygon=[[3.0, 1.3], [4.4, 1.3], [4.4, 1.9], [3.6, 1.9], [3.6, 2.5],
                            [3.0, 2.5]])
    return [cylinder, ell], Bounds(min=[-3.0, -3.0], max=[8.0, 3.0])


GOAL = np.array([5.0, 0.6])


def test_constraints_hold_at_every_solution():
    obstacles, bounds = _cluttered()
    problem = NmpcProblem(HUSKY, obstacles, bounds)
    exact = ObstacleSet(obstacles)
    h, margin = problem.params.step, problem.params.safety_margin
    closest = np.full(len(obstacles), np.inf)
    for pose, solution in _closed_loop(problem, [0.0, 0.0, 0.0], GOAL, 320):
        assert solution.success
        assert np.all(np.abs(solution.inputs) <= problem.input_limits + 1e-7)
        nodes = solution.poses[1:, :2]
        assert np.all(nodes >= np.asarray(bounds.min) + margin - 1e-7)
        assert np.all(nodes <= np.asarray(bounds.max) - margin + 1e-7)
        # Exact distances: the cylinder's constraint is exact, the polygon's is sound.
        distances = exact.signed_distance(nodes)
        assert np.all(distances >= problem.clearance - 1e-6)
        closest = np.minimum(closest, distances.min(axis=0))
        # The dynamics constraint is the exact motion, to SNOPT's (scaled) feasibility
        # tolerance accumulated over the horizon: far below the safety margin.
        np.testing.assert_allclose(solution.poses, rollout(solution.poses[0], solution.inputs, h),
                                   atol=1e-4)
        if np.linalg.norm(pose[:2] - GOAL) < 0.02:
            break
    else:
        pytest.fail(f"the goal was not reached within 8 s: stopped at {pose}")
    np.testing.assert_allclose(closest, problem.clearance, atol=1e-3)  # both did bind


@pytest.mark.parametrize("wall", [
    Obstacle(polygon=[[-5.0, 0.62], [5.0, 0.62], [5.0, 1.5], [-5.0, 1.5]]),
    Obstacle(cylinder=Cylinder(center=[0.0, 5.62], radius=5.0)),
])
def test_a_start_inside_the_margin_regains_it_instead_of_deadlocking(wall):
    """2 cm outside the robot's radius (a valid start) and parallel to the obstacle,
    the full margin d = 0.665 m at the first node is infeasible (the robot can move
    ~8 mm sideways in 0.1 s): the clearance funnel lets it drive off."""
    problem = NmpcProblem(HUSKY, [wall], OPEN)
    exact = ObstacleSet([wall])
    goal = np.array([3.0, -0.2])
    distances = []
    for pose, solution in _closed_loop(problem, [0.0, 0.0, 0.0], goal, 200):
        assert solution.success
        distances.append(exact.signed_distance(pose[:2])[0, 0])
        if np.linalg.norm(pose[:2] - goal) < 0.02:
            break
    else:
        pytest.fail(f"the goal was not reached within 5 s: stopped at {pose}")
    assert distances[0] == pytest.approx(0.62)
    assert min(distances) >= 0.62 - 1e-3  # never closer than at the start


def _star_polygons(rng, count):
    polygons = []
    while len(polygons) < count:
        angles = np.sort(rng.uniform(0, 2 * np.pi, rng.integers(3, 9)))
        radii = rng.uniform(0.3, 1.5, angles.size)
        vertices = rng.uniform(-3, 3, 2) + np.c_[radii * np.cos(angles), radii * np.sin(angles)]
        if shapely.Polygon(vertices).is_valid and shapely.Polygon(vertices).area > 1e-2:
            polygons.append(vertices.tolist())
    return polygons


def test_convex_pieces_are_convex_and_cover_the_polygon():
    for polygon in _star_polygons(np.random.default_rng(1), 30):
        pieces = [shapely.Polygon(p) for p in convex_pieces(polygon)]
        for piece in pieces:
            assert piece.area == pytest.approx(piece.convex_hull.area, rel=1e-9)
            assert piece.exterior.is_ccw
        union = shapely.unary_union(pieces)
        assert union.symmetric_difference(shapely.Polygon(polygon)).area < 1e-9


@pytest.mark.parametrize("fallback", [None, [-5.9, 5.9]])
def test_halfplanes_are_sound_everywhere_and_exact_at_the_linearisation_point(fallback):
    rng = np.random.default_rng(2)
    distance = 0.7
    anchors = rng.uniform(-5, 5, (100, 2))  # inside and outside the polygons
    points = rng.uniform(-6, 6, (400, 2))
    for polygon in _star_polygons(rng, 12):
        pieces = ConvexPieces([polygon])
        normals, offsets = pieces.halfplanes(anchors, distance, fallback=fallback)
        np.testing.assert_allclose(np.linalg.norm(normals, axis=2), 1.0)
        # Exact at the anchor when it is outside the piece.
        signed = pieces.distance(anchors)
        outside = signed > 1e-9
        residual = np.einsum("aki,ai->ak", normals, anchors) - offsets
        np.testing.assert_allclose(residual[outside], signed[outside] - distance, atol=1e-9)
        if fallback is not None:  # inside: exact at the fallback point (outside every piece)
            residual = np.einsum("aki,i->ak", normals, fallback) - offsets
            at_fallback = np.broadcast_to(pieces.distance(fallback) - distance, residual.shape)
            np.testing.assert_allclose(residual[~outside], at_fallback[~outside], atol=1e-9)
        # Sound: a point that every piece's half-plane admits is at least `distance`
        # from the polygon, whatever the anchor.
        admitted = np.all(np.einsum("aki,pi->apk", normals, points) >= offsets[:, None], axis=2)
        exact = ObstacleSet([Obstacle(polygon=polygon)]).signed_distance(points)[:, 0]
        assert np.all(np.broadcast_to(exact, admitted.shape)[admitted] >= distance - 1e-9)
        assert admitted.any() and not admitted.all()


def test_warm_start_converges_in_fewer_iterations():
    """Along a run, the shifted previous solution needs fewer SQP (major) iterations
    than the cold start (the stabilizer's rollout). Measured on this case: 1-8 warm,
    6-24 cold (16-32 from rest)."""
    obstacles, bounds = _cluttered()
    problem = NmpcProblem(HUSKY, obstacles, bounds)
    caps = (1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48)
    capped = [NmpcProblem(HUSKY, obstacles, bounds, NmpcParameters(max_iterations=k))
              for k in caps]
    optimal = 1  # SNOPT's info code for "optimality conditions satisfied"

    def iterations(*args):
        """The smallest iteration limit at which SNOPT converges (it is deterministic)."""
        return next(k for k, p in zip(caps, capped) if p.solve(*args).code == optimal)

    warm_counts, cold_counts = [], []
    for step, (pose, solution) in enumerate(_closed_loop(problem, [0.0, 0.0, 0.0], GOAL, 230)):
        if step % 50 != 25:
            continue
        command = solution.inputs[0]
        pose = rollout(pose, [command], PERIOD)[1]
        warm = shifted(solution.inputs, pose, PERIOD, problem.params.step)
        warm_counts.append(iterations(pose, GOAL, warm, command))
        cold_counts.append(iterations(pose, GOAL, None, command))
    assert all(w <= c for w, c in zip(warm_counts, cold_counts)), (warm_counts, cold_counts)
    assert sum(warm_counts) * 2 <= sum(cold_counts), (warm_counts, cold_counts)


def test_ipopt_agrees_with_snopt():
    goal = [2.0, 1.5]
    snopt = NmpcProblem(HUSKY, [], OPEN).solve([0.0, 0.0, 0.5], goal)
    ipopt = NmpcProblem(HUSKY, [], OPEN, NmpcParameters(solver="ipopt")).solve(
        [0.0, 0.0, 0.5], goal)
    assert snopt.success and ipopt.success
    # Both stop at an optimality tolerance of 1e-4: the plans agree to about 1 cm.
    np.testing.assert_allclose(ipopt.inputs[0], snopt.inputs[0], atol=1e-2)
    np.testing.assert_allclose(ipopt.poses[-1], snopt.poses[-1], atol=2e-2)


def test_is_safe_checks_the_whole_arc_against_the_exact_obstacles():
    wall = Obstacle(polygon=[[1.0, -1.0], [1.2, -1.0], [1.2, 1.0], [1.0, 1.0]])
    problem = NmpcProblem(HUSKY, [wall], Bounds(min=[-5.0, -5.0], max=[0.5, 5.0]))
    r = HUSKY.radius
    pose = np.array([1.0 - r - 0.01, 0.0, 0.0])  # 1 cm from the wall, facing it
    assert not problem.is_safe(pose, [0.9, 0.0], PERIOD)  # 2.25 cm forward: contact
    assert problem.is_safe(pose, [-0.9, 0.0], PERIOD)
    assert problem.is_safe(pose, [0.0, 1.8], PERIOD)  # turning in place
    # The centre must stay inside the bounds (x ≤ 0.5) as well.
    assert not problem.is_safe(np.array([0.49, -3.0, 0.0]), [0.9, 0.0], PERIOD)
    assert problem.is_safe(np.array([0.49, -3.0, 0.0]), [0.0, 0.0], PERIOD)


def test_parameters_are_checked():
    with pytest.raises(ValueError, match="solver"):
        NmpcParameters(solver="gurobi")
    with pytest.raises(ValueError, match="horizon"):
        dc.replace(NmpcParameters(), horizon_steps=0)


def test_obstacles_set_between_solves_are_avoided_from_the_next_solve():
    # Built with nothing to avoid (the laser has not seen the wall yet), then told of
    # a wall across the way: every node keeps the clearance from it at once. Also the
    # case SNOPT would get wrong if the half-planes had started with no rows.
    wall = Obstacle(polygon=[[2.0, -3.0], [2.4, -3.0], [2.4, 3.0], [2.0, 3.0]], modelled=False)
    post = Obstacle(cylinder=Cylinder(center=[1.0, 4.0], radius=0.3))
    problem = NmpcProblem(HUSKY, [post], OPEN)
    goal = np.array([5.0, 0.0])
    free = problem.solve([0.0, 0.0, 0.0], goal)
    assert ObstacleSet([wall]).signed_distance(free.poses[1:, :2]).min() < problem.clearance
    problem.set_obstacles([post, wall])
    walled = problem.solve([0.0, 0.0, 0.0], goal, (free.poses, free.inputs))
    assert walled.success
    distances = ObstacleSet([wall]).signed_distance(walled.poses[1:, :2])
    assert distances.min() >= problem.clearance - 1e-6
    assert not problem.is_safe([1.2, 0.0, 0.0], [0.9, 0.0], 0.5)  # checked against it too
    # Known no longer, the wall is not avoided (the rows shrink to a vacuous one).
    problem.set_obstacles([post])
    assert not len(problem.pieces)
    again = problem.solve([0.0, 0.0, 0.0], goal)
    np.testing.assert_allclose(again.poses, free.poses, atol=1e-6)


def test_a_cylinder_not_known_now_is_relaxed_away_and_a_new_one_is_refused():
    post = Obstacle(cylinder=Cylinder(center=[2.5, 0.0], radius=0.3), modelled=False)
    problem = NmpcProblem(HUSKY, [post], OPEN)
    goal = np.array([5.0, 0.0])
    around = problem.solve([0.0, 0.0, 0.0], goal)
    assert np.linalg.norm(around.poses[1:, :2] - [2.5, 0.0], axis=1).min() >= (
        0.3 + problem.clearance - 1e-6)
    problem.set_obstacles([])  # the stack does not know the post (yet)
    straight = problem.solve([0.0, 0.0, 0.0], goal)
    np.testing.assert_allclose(straight.poses[1:, 1], 0.0, atol=1e-6)  # through it
    other = Obstacle(cylinder=Cylinder(center=[0.0, 3.0], radius=0.3))
    with pytest.raises(ValueError, match="not built with"):
        problem.set_obstacles([other])


def test_without_reverse_the_robot_never_backs_up():
    # The goal 2 m behind: with reverse the fastest way is backwards, without it the
    # robot turns round and drives forwards.
    behind = np.array([-2.0, 0.0])
    backs = NmpcProblem(HUSKY, [], OPEN).solve([0.0, 0.0, 0.0], behind)
    assert backs.inputs[:, 0].min() < -0.5
    forward = NmpcProblem(HUSKY, [], OPEN, NmpcParameters(reverse=False))
    np.testing.assert_allclose(forward.input_lower, [0.0, -forward.input_limits[1]])
    pose, reached = [0.0, 0.0, 0.0], False
    for pose, solution in _closed_loop(forward, pose, behind, 320):
        assert solution.success and solution.inputs[:, 0].min() >= -1e-9
        if np.linalg.norm(pose[:2] - behind) < 0.05:
            reached = True
            break
    assert reached, f"stopped at {pose}"


def test_without_reverse_a_standing_warm_start_behind_the_goal_still_turns():
    # At rest facing away, warm-started from standing still (the last plan ended at
    # the previous goal): turning in place moves no node, so SQP stays at the saddle
    # unless the problem starts again from the stabilizer's rollout.
    forward = NmpcProblem(HUSKY, [], OPEN, NmpcParameters(reverse=False))
    pose, goal = np.array([0.0, 0.0, 0.0]), np.array([-3.0, 0.5])
    standing = np.zeros((forward.params.horizon_steps, 2))
    warm = (rollout(pose, standing, forward.params.step), standing)
    stuck = forward._solve(pose, goal, warm, (0.0, 0.0))
    assert np.linalg.norm(stuck.poses[-1, :2] - goal) >= np.linalg.norm(pose[:2] - goal) - 1e-3
    solution = forward.solve(pose, goal, warm)
    assert solution.success and abs(solution.inputs[0, 1]) > 1.0  # turning towards it
    assert np.linalg.norm(solution.poses[-1, :2] - goal) < np.linalg.norm(pose[:2] - goal) - 0.5
