"""A lower bound on a mission's time: the time-optimal speed profile along its path.

``t_bound`` is the fastest a unicycle with the robot's limits can drive the executed
planned path (docs/design.md, "Time bound"):

* the turn in place from the start heading to the first segment, at ω_max (and α_max
  on the realistic plant);
* along the path, |v| ≤ v_max and |ω| = |v| κ ≤ ω_max, where κ at a waypoint is its
  turning angle over the mean length of the two segments that meet there (a VESHP
  arc of radius R, cut into chords, has κ ≈ 1/R), held over those half-segments: a
  waypoint's turn θ takes at least θ / ω_max, however short its segments;
* on the realistic plant |v̇| ≤ accel_max, from rest to rest (a forward and a backward
  pass over nodes along the path, and the exact time between them); on the kinematic
  plant, no acceleration limit.

``time_ratio`` = simulated time / ``t_bound`` ≥ 1 measures how much of the robot's
ability a governed mission leaves unused.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from drake_nav.planning.path import heading_changes

#: Samples along the path (m).
SAMPLE = 0.02
#: The executed path's wiggles below this (m) are smoothed out (Douglas-Peucker): a
#: replan that starts inside the planner's margin is snapped out of it by a few mm,
#: and NMPC, which replans from the robot's pose, keeps 6.5 cm where the planner
#: inflates by 7 cm; its replans then zigzag through 1-2 cm turns of up to 2.2 rad
#: that no robot drives (docs/design.md, "Time bound").
SMOOTHING = 0.02


def executed_path(paths) -> np.ndarray:
    """The path the mission followed, (P, 2): each planned path up to its segment
    nearest the point where the next one starts (a replan, or the next goal), then
    straight to that point and on along the next one. A replan from a point off the
    path (NMPC replans from the robot's pose) thus joins without a zigzag through the
    foot of that point, whose two sharp turns no robot drives. Wiggles below
    :data:`SMOOTHING` are then smoothed out."""
    pieces = []
    for current, following in zip(paths, list(paths[1:]) + [None]):
        w = np.asarray(current.waypoints, float)
        if following is not None and len(w) > 1:
            w = _cut_at(w, np.asarray(following.waypoints, float)[0])
        if pieces and np.allclose(w[0], pieces[-1][-1]):
            w = w[1:]
        if len(w):
            pieces.append(w)
    if not pieces:
        return np.zeros((0, 2))
    path = np.concatenate(pieces)
    if len(path) < 3:
        return path
    line = shapely.LineString(path).simplify(SMOOTHING, preserve_topology=False)
    return np.asarray(line.coords)


def _cut_at(w: np.ndarray, point: np.ndarray) -> np.ndarray:
    """The polyline ``w`` up to the start of its segment nearest ``point``, then
    ``point``."""
    a, b = w[:-1], w[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", point - a, ab) / np.maximum(
        np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
    foot = a + t[:, None] * ab
    k = int(np.argmin(np.linalg.norm(foot - point, axis=1)))
    head = w[:k + 1]
    return head if np.allclose(head[-1], point) else np.concatenate([head, point[None]])


def time_bound(waypoints, v_max: float, omega_max: float, *, heading: float | None = None,
               accel_max: float = math.inf, alpha_max: float = math.inf) -> float:
    """The fastest time (s) along ``waypoints`` (P, 2, world m) from rest at the first
    waypoint facing ``heading`` (rad; None: already along the path) to rest at the
    last, under the limits (m/s, rad/s, m/s², rad/s²; see the module docstring).

    The path is cut into pieces, one per waypoint: half of each segment beside it.
    An interior waypoint's piece, of length ℓ, turns by its angle θ, so its speed cap
    is min(v_max, ω_max ℓ / θ): without an acceleration limit the piece takes
    max(ℓ / v_max, θ / ω_max) exactly, however short it is. With one, the speed at
    nodes every ≤ ``SAMPLE`` m is capped by the pieces beside them and by |v̇| ≤
    accel_max from rest to rest (a forward and a backward pass), and each interval
    takes the exact time of the fastest profile between its two node speeds."""
    w = np.asarray(waypoints, float)
    keep = np.r_[True, np.any(np.diff(w, axis=0) != 0.0, axis=1)]
    w = w[keep]
    if len(w) < 2:
        return 0.0
    seg = np.diff(w, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    direction = np.arctan2(seg[:, 1], seg[:, 0])
    turn = 0.0 if heading is None else abs(math.remainder(direction[0] - heading, 2 * math.pi))
    angle = heading_changes(direction)
    # Pieces: the first half-segment, one per interior waypoint, the last half-segment.
    piece = np.r_[0.5 * length[0], 0.5 * (length[:-1] + length[1:]), 0.5 * length[-1]]
    cap = np.full(len(piece), float(v_max))
    cap[1:-1] = np.minimum(v_max, np.divide(omega_max * piece[1:-1], angle,
                                            out=np.full(len(angle), np.inf), where=angle > 0))
    if not math.isfinite(accel_max):
        return float(np.sum(piece / cap)) + _turn_time(turn, omega_max, alpha_max)
    return _accelerated(piece, cap, accel_max) + _turn_time(turn, omega_max, alpha_max)


def _accelerated(piece: np.ndarray, cap: np.ndarray, a: float) -> float:
    """The fastest time (s) over consecutive pieces (m) with speed caps (m/s), from
    rest to rest with |v̇| ≤ a (m/s²)."""
    count = np.maximum(1, np.ceil(piece / SAMPLE).astype(int))
    step = np.repeat(piece / count, count)          # the intervals (m)
    ceiling = np.repeat(cap, count)                 # each interval's cap (m/s)
    # A node's speed: at most the caps of the intervals beside it; 0 at both ends.
    v = np.r_[0.0, np.minimum(ceiling[:-1], ceiling[1:]), 0.0]
    for i in range(1, len(v)):
        v[i] = min(v[i], math.sqrt(v[i - 1] ** 2 + 2 * a * step[i - 1]))
    for i in range(len(v) - 2, -1, -1):
        v[i] = min(v[i], math.sqrt(v[i + 1] ** 2 + 2 * a * step[i]))
    va, vb = v[:-1], v[1:]
    # Up from va and down to vb at a, at the cap in between if they reach it.
    rise = (ceiling ** 2 - va ** 2) / (2 * a)
    fall = (ceiling ** 2 - vb ** 2) / (2 * a)
    plateau = step - rise - fall
    peak = np.sqrt(np.maximum(0.5 * (va ** 2 + vb ** 2) + a * step, 0.0))
    time = np.where(plateau >= 0,
                    (2 * ceiling - va - vb) / a + plateau / ceiling,
                    (2 * peak - va - vb) / a)
    return float(np.sum(time))


def _turn_time(angle: float, omega_max: float, alpha_max: float) -> float:
    """The fastest turn in place by ``angle`` (rad) from rest to rest (s)."""
    if angle <= 0.0:
        return 0.0
    if not math.isfinite(alpha_max):
        return angle / omega_max
    if angle <= omega_max ** 2 / alpha_max:  # triangular profile
        return 2.0 * math.sqrt(angle / alpha_max)
    return angle / omega_max + omega_max / alpha_max
