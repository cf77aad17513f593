"""The simulated planar LiDAR: the true world, seen from the true pose."""

from __future__ import annotations

import threading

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
        ranges += _standard_normal(seed, k, len(ranges)) * config.noise_m
        keep_within(ranges, config.range_min, config.range_max)
    return ranges


#: PCG64's multiplier (numpy's pcg64.h) and its state's modulus less one.
_PCG_MULT = (2549297995355413924 << 64) + 4865540595714422341
_MASK128 = (1 << 128) - 1
#: Each thread's generator, re-seeded for every scan.
_LOCAL = threading.local()


def _standard_normal(seed: int, k: int, n: int) -> np.ndarray:
    """(n,) ``numpy.random.default_rng((seed, k)).standard_normal(n)``. With Numba, the
    same PCG64 state (the SeedSequence words of (seed, k), ``kernels.seed_words``, then
    PCG64's seeding: inc = 2 i + 1, state = (inc + s) · mult + inc mod 2^128) is set
    on a generator kept per thread: a third of the time of building default_rng's
    three objects."""
    if kernels.seed_words is None:
        return np.random.default_rng((seed, k)).standard_normal(n)
    entropy = [word for value in (seed, k) for word in _uint32_words(value)]
    w = kernels.seed_words(np.array(entropy, np.uint64)).tolist()
    u = [w[j] | w[j + 1] << 32 for j in range(0, 8, 2)]  # generate_state(4, uint64)
    s, i = u[0] << 64 | u[1], u[2] << 64 | u[3]
    inc = ((i << 1) | 1) & _MASK128
    state = ((inc + s) * _PCG_MULT + inc) & _MASK128
    generator = getattr(_LOCAL, "generator", None)
    if generator is None:
        generator = _LOCAL.generator = np.random.Generator(np.random.PCG64())
    generator.bit_generator.state = {"bit_generator": "PCG64", "state": {
        "state": state, "inc": inc}, "has_uint32": 0, "uinteger": 0}
    return generator.standard_normal(n)


def _uint32_words(value: int) -> list[int]:
    """The 32-bit words of ``value`` ≥ 0, lowest first ([0] for 0), as SeedSequence
    splits an integer."""
    words = [value & 0xFFFFFFFF]
    while value > 0xFFFFFFFF:
        value >>= 32
        words.append(value & 0xFFFFFFFF)
    return words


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
