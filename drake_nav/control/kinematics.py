"""Angles, input saturation and wheel speeds of a differential-drive robot (paper eq. 7).

Units: m, rad, m/s, rad/s. Scalar ``math`` code where the governor's prediction calls
it at every step (numpy is slow on scalars).
"""

import math

import numpy as np

TAU = 2.0 * math.pi


def wrap_angle(angle: float) -> float:
    """The angle in (−π, π]."""
    wrapped = math.remainder(angle, TAU)
    return math.pi if wrapped == -math.pi else wrapped


def clip(value, limit):
    """``value`` clipped to ±``limit``; a NaN or infinite value (a broken command) is 0."""
    if -limit <= value <= limit:  # within the limits (the plant asks at every step)
        return value
    if not abs(value) < math.inf:
        return type(value)(0.0)
    return min(max(value, -limit), limit)


def saturate(robot, v, omega) -> np.ndarray:
    """[v, ω] clipped at the robot's limits ±v_max, ±omega_max, as its base does; a
    non-finite request is applied as 0 (the base stops on a broken command)."""
    return np.array([clip(v, float(robot.v_max)), clip(omega, float(robot.omega_max))])


def wheel_speeds(robot, v, omega) -> np.ndarray:
    """[φ̇_r, φ̇_l] (rad/s) = (v ± ω·track/2) / wheel_radius for an applied [v, ω]."""
    half_track = 0.5 * robot.track
    return np.array([v + omega * half_track, v - omega * half_track]) / robot.wheel_radius
