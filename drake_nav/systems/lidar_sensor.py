"""The simulated planar LiDAR: the true world, seen from the true pose."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from drake_nav import kernels
from drake_nav.geometry import ObstacleSet
from drake_nav.options import check_seed
from drake_nav.perception.lidar import LidarConfig, cast_rays, keep_within


def draw_scan(config: LidarConfig, world: ObstacleSet, seed: int, k: int, pose,
              angles=None) -> np.ndarray:
    """Scan k from the true ``pose`` [x, y, θ] (W): the exact ranges
    (:func:`~drake_nav.perception.lidar.cast_rays`) plus independent Gaussian noise
    (σ = ``config.noise_m``) on every return, drawn from
    ``numpy.random.default_rng((seed, k))`` (the same (seed, k) always gives the same
    scan). A noisy range outside [range_min, range_max] becomes ``inf`` (no return),
    as does every ray without one."""
    angles = config.angles() if angles is None else angles
    ranges = cast_rays(pose, angles, world, config.range_max, config.range_min)
    if config.noise_m > 0:
        ranges += np.random.default_rng((seed, k)).standard_normal(len(ranges)) * config.noise_m
        keep_within(ranges, config.range_min, config.range_max)
    return ranges


class LidarSensor(LeafSystem):
    """Scans the true world every 1/``config.rate_hz`` s (from t = 0).

    ``obstacles``: the true world (every obstacle, unmodelled ones included), a list of
    :class:`~drake_nav.scenario.Obstacle` or an :class:`~drake_nav.geometry.ObstacleSet`.
    Input ``pose``: the true pose [x, y, θ] (W, m, rad).
    Output ``scan`` (B): the last scan's ranges (m) along :meth:`angles` (body frame,
    rad); ``inf`` = no return (nothing within range, see
    :mod:`drake_nav.perception.lidar`). Before the first scan every range is ``inf``.
    Output ``scan_time`` (1): when the last scan was taken (s), −inf before the first.

    Randomness is counter-based (:func:`draw_scan`): scan k draws from
    ``numpy.random.default_rng((seed, k))``; the count is in the discrete state, so a
    cloned context continues identically.
    """

    def __init__(self, config: LidarConfig, obstacles, seed: int = 0):
        super().__init__()
        self.config = config.check()
        self.seed = check_seed(seed)
        self.period = config.period
        self.world = obstacles if isinstance(obstacles, ObstacleSet) else ObstacleSet(
            list(obstacles))
        self._angles = config.angles()
        self._angles.flags.writeable = False
        kernels.load()  # the compiled ray casting, if any, ready now
        self._pose = self.DeclareVectorInputPort("pose", 3)
        self._scan = self.DeclareDiscreteState(BasicVector(np.full(len(self._angles), np.inf)))
        self._time = self.DeclareDiscreteState(BasicVector([-np.inf]))
        self._count = self.DeclareDiscreteState(1)  # scans taken so far
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._sample)
        self.DeclareStateOutputPort("scan", self._scan)
        self.DeclareStateOutputPort("scan_time", self._time)

    def angles(self) -> np.ndarray:
        """(B,) beam angles in the body frame (rad), as ``config.angles()``."""
        return self._angles

    def _sample(self, context, discrete_state):
        k = int(context.get_discrete_state(self._count).GetAtIndex(0))
        pose = self._pose.Eval(context)
        discrete_state.get_mutable_vector(self._count).SetAtIndex(0, k + 1)
        discrete_state.get_mutable_vector(self._scan).SetFromVector(
            draw_scan(self.config, self.world, self.seed, k, pose, self._angles))
        discrete_state.get_mutable_vector(self._time).SetAtIndex(0, context.get_time())
        return EventStatus.Succeeded()
