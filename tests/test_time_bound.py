"""The time-optimal bound along a path: closed forms it must equal, and a lower bound
of every simulated run."""

import math

import numpy as np
import pytest

from drake_nav.planning import Path
from drake_nav.time_bound import executed_path, time_bound


def test_a_straight_line_takes_length_over_speed_without_acceleration_limit():
    assert time_bound([[0, 0], [10, 0]], 1.0, 2.0) == pytest.approx(10.0)


def test_a_straight_line_with_acceleration_is_a_trapezoid_or_a_triangle():
    a, v = 3.0, 1.0  # trapezoid: L/v + v/a
    assert time_bound([[0, 0], [10, 0]], v, 2.0, accel_max=a) == pytest.approx(
        10.0 / v + v / a, rel=2e-3)
    short = 0.2  # triangle: 2 sqrt(L/a)
    assert time_bound([[0, 0], [short, 0]], v, 2.0, accel_max=a) == pytest.approx(
        2 * math.sqrt(short / a), rel=2e-2)


def test_the_start_turn_is_at_omega_max_or_limited_by_alpha():
    assert time_bound([[0, 0], [1, 0]], 1.0, 2.0, heading=math.pi / 2) == pytest.approx(
        1.0 + (math.pi / 2) / 2.0)
    # Triangular turn profile: 2 sqrt(angle / alpha).
    turn = time_bound([[0, 0], [1e-9, 0]], 1.0, 2.0, heading=0.1, alpha_max=6.0,
                      accel_max=3.0)
    assert turn == pytest.approx(2 * math.sqrt(0.1 / 6.0), rel=1e-3)


def test_an_arc_of_radius_r_is_driven_at_omega_max_times_r():
    radius, omega = 0.5, 1.0  # v = omega R = 0.5 < v_max
    angles = np.linspace(0.0, math.pi, 17)  # 11.25° chords, as VESHP's arcs
    arc = radius * np.c_[np.cos(angles), np.sin(angles)]
    length = np.sum(np.linalg.norm(np.diff(arc, axis=0), axis=1))
    t = time_bound(arc, 2.0, omega, heading=math.pi / 2 + 1e-12)
    assert t > length / 2.0  # slower than v_max
    assert t == pytest.approx(length / (omega * radius), rel=0.1)


def test_executed_path_cuts_each_plan_where_the_next_one_starts():
    first = Path([[0, 0], [10, 0]])
    replan = Path([[4, 0], [4, 3], [10, 3]])
    np.testing.assert_allclose(executed_path([first, replan]),
                               [[0, 0], [4, 0], [4, 3], [10, 3]])
    goal_two = Path([[10, 3], [10, 8]])
    assert executed_path([first, replan, goal_two])[-1].tolist() == [10, 8]


def test_a_waypoint_turn_takes_at_least_its_angle_over_omega_however_short_its_piece():
    # Two right angles 4 mm apart: each piece (half the segments beside it, 0.502 m)
    # takes max(ℓ / v_max, θ / ω_max), the end half-segments ℓ / v_max.
    v, omega = 1.0, 2.0
    w = [[0, 0], [1, 0], [1, 0.004], [2, 0.004]]
    corner = max(0.502 / v, (math.pi / 2) / omega)
    assert time_bound(w, v, omega) == pytest.approx(0.5 + 2 * corner + 0.5)
    # The acceleration limit only adds to it, and tends to it as the limit grows.
    slow = time_bound(w, v, omega, accel_max=1.0)
    fast = time_bound(w, v, omega, accel_max=1e6)
    assert slow > fast > time_bound(w, v, omega) - 1e-9
    assert fast == pytest.approx(time_bound(w, v, omega), rel=1e-3)


def test_replans_from_poses_off_the_path_do_not_add_turns(monkeypatch):
    # NMPC's replans: every 5 cm the robot, 1 cm beside the path, replans, and the
    # planner snaps its start 8 mm out of the margin first. Driving straight on
    # takes 10 s; the bound along the executed path must not exceed it.
    paths = [Path([[0, 0], [10, 0]])]
    for x in np.arange(2.0, 3.0, 0.05):
        paths.append(Path([[x, -0.01], [x - 0.004, -0.018], [10, 0]]))
    executed = executed_path(paths)
    bound = time_bound(executed, 1.0, 2.0, heading=0.0)
    assert 9.99 <= bound <= 10.0 + 1e-6
    # Unsmoothed, each replan's zigzag costs two turns of ~2 rad at 2 rad/s.
    import drake_nav.time_bound

    monkeypatch.setattr(drake_nav.time_bound, "SMOOTHING", 0.0)
    assert time_bound(executed_path(paths), 1.0, 2.0, heading=0.0) > 20.0
