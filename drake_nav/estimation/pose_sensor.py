"""The simulated pose sensor: a camera reading AprilTags at 60 Hz, losing frames."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from drake_nav.options import check_seed
from drake_nav.scenario import SensorConfig
from drake_nav.control import wrap_angle

#: The sensor's output before its first delivered sample: no pose, never taken, invalid.
NO_MEASUREMENT = (0.0, 0.0, 0.0, -math.inf, 0.0)


def scenario_sensor(scenario) -> SensorConfig:
    """The scenario's ``sensor``; without one, a perfect sensor (:class:`SensorConfig`'s
    defaults: 60 Hz, every sample delivered, no noise), so that the shipped scenarios,
    which describe the paper's lab runs, behave as if the pose were known. The filter
    still runs (with its variance floor on R and its process noise) and the loop is
    still closed on its estimate."""
    return scenario.sensor if scenario.sensor is not None else SensorConfig()


def measurement_covariance(config: SensorConfig) -> np.ndarray:
    """R = diag(σ_xy², σ_xy², σ_θ²) (m², m², rad²) of a sensor, 3×3."""
    return np.diag([config.noise_xy_m**2, config.noise_xy_m**2, config.noise_theta_rad**2])


def draw_pose_sample(config: SensorConfig, seed: int, k: int, pose) -> np.ndarray | None:
    """Sample k of the true ``pose`` [x, y, θ]: the pose plus independent Gaussian noise
    (σ = ``noise_xy_m`` on x and y, ``noise_theta_rad`` on θ), θ wrapped to (−π, π] as
    a camera reports it; None if the sample is lost (probability 1 −
    ``arrival_probability``). Draws from ``numpy.random.default_rng((seed, k))``: the
    same (seed, k) always gives the same sample. Shared by the simulated
    :class:`PoseSensor` and the fake Husky's pose publisher.

    A perfect sensor (no noise, every sample delivered) draws nothing: whatever the
    draws, its sample is the pose (θ wrapped), so the generator, the costliest part of
    a sample, is not built (the same numbers; only a coordinate that is exactly −0.0
    may come out +0.0)."""
    if (config.noise_xy_m == 0.0 and config.noise_theta_rad == 0.0
            and config.arrival_probability >= 1.0):
        z = np.asarray(pose, dtype=float) + 0.0
        z[2] = wrap_angle(z[2])
        return z
    rng = np.random.default_rng((seed, k))
    noise = rng.standard_normal(3) * [config.noise_xy_m, config.noise_xy_m,
                                      config.noise_theta_rad]
    if rng.random() >= config.arrival_probability:
        return None
    z = np.asarray(pose, dtype=float) + noise
    z[2] = wrap_angle(z[2])
    return z


class PoseSensor(LeafSystem):
    """Samples the true pose every 1/``config.rate_hz`` s (from t = 0), adds Gaussian
    noise (σ = ``noise_xy_m`` on x and y, ``noise_theta_rad`` on θ, independent) and
    delivers the sample with probability ``arrival_probability``.

    Input ``pose``: the true pose [x, y, θ] (world frame, m, rad).
    Output ``pose_measurement`` [x, y, θ, t_measured, valid]: the last delivered sample
    (θ wrapped to (−π, π], as a camera reports it), the time it was taken (s) and
    valid = 1; a lost sample leaves it unchanged. Before the first delivery it is
    :data:`NO_MEASUREMENT` (t_measured = −inf, valid = 0).
    Output ``pose_measurement_covariance``: R row-major (9), constant.

    Randomness is counter-based (:func:`draw_pose_sample`): sample k draws from
    ``numpy.random.default_rng((seed, k))``, so a run is reproducible from ``seed``
    alone, whatever else the diagram does and however its context is copied.
    """

    def __init__(self, config: SensorConfig = SensorConfig(), seed: int = 0):
        super().__init__()
        self.config = config
        self.seed = check_seed(seed)
        self.period = 1.0 / config.rate_hz
        self._covariance = measurement_covariance(config).ravel()
        self._pose = self.DeclareVectorInputPort("pose", 3)
        self._measurement = self.DeclareDiscreteState(BasicVector(np.array(NO_MEASUREMENT)))
        self._count = self.DeclareDiscreteState(1)  # samples taken so far
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._sample)
        self.DeclareStateOutputPort("pose_measurement", self._measurement)
        self.DeclareVectorOutputPort(
            "pose_measurement_covariance", 9,
            lambda context, output: output.SetFromVector(self._covariance),
            prerequisites_of_calc={self.nothing_ticket()},
        )

    def _sample(self, context, discrete_state):
        # discrete_state comes holding the current values (LeafSystem initialises it
        # from the context).
        count = discrete_state.get_mutable_value(self._count)
        k = int(count[0])
        count[0] = k + 1
        z = draw_pose_sample(self.config, self.seed, k, self._pose.Eval(context))
        if z is None:
            return EventStatus.Succeeded()  # lost: the last sample stays
        discrete_state.set_value(self._measurement,
                                 np.array([*z.tolist(), context.get_time(), 1.0]))
        return EventStatus.Succeeded()
