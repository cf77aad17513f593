"""A lower bound on a mission's time: the time-optimal speed profile along its path.

``t_bound`` is the fastest a unicycle with the robot's limits can drive the executed
planned path (docs/design.md, "Time bound"):

* the turn in place from the start heading to the first segment, at ω_max (and α_max
  on the realistic plant);
* along the path, |v| ≤ v_max and |ω| = |v| κ ≤ ω_max, where κ at a waypoint is its
  turning angle over the mean length of the two segments that meet there (a VESHP
  arc of radius R, cut into chords, has κ ≈ 1/R), held over those half-segments;
* on the realistic plant |v̇| ≤ accel_max, from rest to rest (a forward and a backward
  pass over samples of the path); on the kinematic plant, no acceleration limit.

``time_ratio`` = simulated time / ``t_bound`` ≥ 1 measures how much of the robot's
ability a governed mission leaves unused.
"""

from __future__ import annotations

import math

import numpy as np

#: Samples along the path (m).
SAMPLE = 0.02


def executed_path(paths) -> np.ndarray:
    """The path the mission followed, (P, 2): each planned path up to the point where
    the next one starts (a replan from q_v, or the next goal), then that one."""
    pieces = []
    for current, following in zip(paths, list(paths[1:]) + [None]):
        w = np.asarray(current.waypoints, float)
        if following is not None and len(w) > 1:
            w = _cut_at(w, np.asarray(following.waypoints, float)[0])
        pieces.append(w if not pieces else w[1:] if np.allclose(w[0], pieces[-1][-1]) else w)
    return np.concatenate(pieces) if pieces else np.zeros((0, 2))


def _cut_at(w: np.ndarray, point: np.ndarray) -> np.ndarray:
    """The polyline ``w`` up to its point nearest ``point``."""
    a, b = w[:-1], w[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", point - a, ab) / np.maximum(
        np.einsum("ij,ij->i", ab, ab), 1e-300), 0.0, 1.0)
    foot = a + t[:, None] * ab
    k = int(np.argmin(np.linalg.norm(foot - point, axis=1)))
    return np.concatenate([w[:k + 1], foot[k][None]])


def time_bound(waypoints, v_max: float, omega_max: float, *, heading: float | None = None,
               accel_max: float = math.inf, alpha_max: float = math.inf) -> float:
    """The fastest time (s) along ``waypoints`` (P, 2, world m) from rest at the first
    waypoint facing ``heading`` (rad; None: already along the path) to rest at the
    last, under the limits (m/s, rad/s, m/s², rad/s²; see the module docstring)."""
    w = np.asarray(waypoints, float)
    keep = np.r_[True, np.any(np.diff(w, axis=0) != 0.0, axis=1)]
    w = w[keep]
    if len(w) < 2:
        return 0.0
    seg = np.diff(w, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    direction = np.arctan2(seg[:, 1], seg[:, 0])
    turn = 0.0 if heading is None else abs(math.remainder(direction[0] - heading, 2 * math.pi))
    # Curvature at the interior waypoints, held over the half-segments beside them.
    angle = np.abs(np.remainder(np.diff(direction) + math.pi, 2 * math.pi) - math.pi)
    kappa = angle / (0.5 * (length[:-1] + length[1:]))
    s = np.r_[0.0, np.cumsum(length)]
    n = max(3, int(math.ceil(s[-1] / SAMPLE)) + 1)
    samples = np.linspace(0.0, s[-1], n)
    # Nearest interior waypoint of each sample (by arc length), and its curvature.
    nearest = np.clip(np.searchsorted(s, samples) - 1, 0, len(s) - 1)
    nearest = np.where(samples - s[nearest] > s[np.minimum(nearest + 1, len(s) - 1)] - samples,
                       nearest + 1, nearest)
    k = np.zeros(n)
    interior = (nearest >= 1) & (nearest <= len(kappa))
    k[interior] = kappa[nearest[interior] - 1]
    cap = np.minimum(v_max, np.divide(omega_max, k, out=np.full(n, np.inf), where=k > 0))
    if math.isfinite(accel_max):
        cap[0] = cap[-1] = 0.0
        step = np.diff(samples)
        for order in (range(1, n), range(n - 2, -1, -1)):  # forward, then backward
            for i in order:
                j = i - 1 if order.start == 1 else i + 1
                cap[i] = min(cap[i], math.sqrt(cap[j] ** 2 + 2 * accel_max * step[min(i, j)]))
    mean = 0.5 * (cap[:-1] + cap[1:])
    travel = float(np.sum(np.diff(samples) / np.maximum(mean, 1e-12)))
    return travel + _turn_time(turn, omega_max, alpha_max)


def _turn_time(angle: float, omega_max: float, alpha_max: float) -> float:
    """The fastest turn in place by ``angle`` (rad) from rest to rest (s)."""
    if angle <= 0.0:
        return 0.0
    if not math.isfinite(alpha_max):
        return angle / omega_max
    if angle <= omega_max ** 2 / alpha_max:  # triangular profile
        return 2.0 * math.sqrt(angle / alpha_max)
    return angle / omega_max + omega_max / alpha_max
