"""PoseSensor: rate, noise statistics, arrival fraction, seeding, ports."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_nav.control import wrap_angle
from drake_nav.errors import InputError
from drake_nav.estimation import PoseSensor
from drake_nav.estimation.pose_sensor import NO_MEASUREMENT
from drake_nav.scenario import SensorConfig

POSE = np.array([1.0, -2.0, 0.5])


def _samples(config, seed=0, n=2000, pose=POSE):
    """The sensor's output after each of its first ``n`` periodic updates, (n, 5)."""
    sensor = PoseSensor(config, seed)
    context = sensor.CreateDefaultContext()
    sensor.get_input_port().FixValue(context, pose)
    out = []
    for k in range(n):
        context.SetTime(k / config.rate_hz)
        context.SetDiscreteState(sensor.EvalUniquePeriodicDiscreteUpdate(context))
        out.append(sensor.GetOutputPort("pose_measurement").Eval(context))
    return np.array(out)


def test_samples_at_its_rate_from_time_zero():
    for rate in (60.0, 25.0):
        sensor = PoseSensor(SensorConfig(rate_hz=rate))
        context = sensor.CreateDefaultContext()
        sensor.get_input_port().FixValue(context, POSE)
        Simulator(sensor, context).AdvanceTo(1.0)
        z = sensor.GetOutputPort("pose_measurement").Eval(context)
        # Samples at 0, 1/rate, ..., (rate - 1)/rate (Drake handles the update at 1 s
        # in the step that leaves t = 1 s).
        assert context.get_discrete_state(1).GetAtIndex(0) == rate
        assert z[3] == pytest.approx(1.0 - 1.0 / rate) and z[4] == 1.0
        np.testing.assert_allclose(z[:3], POSE)


def test_noise_statistics():
    config = SensorConfig(noise_xy_m=0.02, noise_theta_rad=0.05)
    z = _samples(config, n=4000)
    error = z[:, :3] - POSE
    np.testing.assert_allclose(error.mean(axis=0), 0.0, atol=4 * 0.05 / math.sqrt(4000))
    np.testing.assert_allclose(error.std(axis=0), [0.02, 0.02, 0.05], rtol=0.05)
    assert abs(np.corrcoef(error.T)[0, 1]) < 0.05  # x and y independent
    assert np.all(z[:, 4] == 1.0)


@pytest.mark.parametrize("p", [0.5, 0.2, 0.05])
def test_arrival_fraction_and_lost_samples_leave_the_output_unchanged(p):
    n = 4000
    z = _samples(SensorConfig(arrival_probability=p, noise_xy_m=0.01), n=n)
    delivered = z[:, 3] == np.arange(n) / 60.0
    assert abs(delivered.mean() - p) <= 4 * math.sqrt(p * (1 - p) / n)
    lost = np.flatnonzero(~delivered[1:]) + 1
    np.testing.assert_array_equal(z[lost], z[lost - 1])  # a lost sample changes nothing


def test_nothing_before_the_first_delivery():
    sensor = PoseSensor(SensorConfig(arrival_probability=0.05))
    context = sensor.CreateDefaultContext()
    np.testing.assert_array_equal(sensor.GetOutputPort("pose_measurement").Eval(context),
                                  NO_MEASUREMENT)


def test_seeded_runs_are_reproducible_and_seeds_differ():
    config = SensorConfig(arrival_probability=0.5, noise_xy_m=0.02, noise_theta_rad=0.02)
    a, b, c = (_samples(config, seed, n=300) for seed in (3, 3, 4))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_heading_is_wrapped_like_a_camera_reports_it():
    z = _samples(SensorConfig(noise_theta_rad=0.01), n=50, pose=[0.0, 0.0, math.pi + 4 * math.pi])
    assert np.all(np.abs(z[:, 2]) <= math.pi)
    assert np.all(np.abs(np.abs(z[:, 2]) - math.pi) < 0.05)


def test_covariance_port_and_no_feedthrough():
    sensor = PoseSensor(SensorConfig(noise_xy_m=0.03, noise_theta_rad=0.02))
    context = sensor.CreateDefaultContext()
    R = sensor.GetOutputPort("pose_measurement_covariance").Eval(context).reshape(3, 3)
    np.testing.assert_allclose(R, np.diag([0.0009, 0.0009, 0.0004]))
    assert not any(sensor.HasDirectFeedthrough(0, j) for j in range(2))


@pytest.mark.parametrize("seed", [-1, 1.5, "7"])
def test_bad_seed_is_an_input_error(seed):
    with pytest.raises(InputError, match="seed"):
        PoseSensor(SensorConfig(), seed)


def test_a_perfect_sensor_gives_what_its_draws_would():
    """No noise and every sample delivered: the sample is built without a generator,
    and is the same as the one the seeded draws give (the pose, θ wrapped)."""
    from drake_nav.estimation.pose_sensor import draw_pose_sample

    config = SensorConfig()
    rng = np.random.default_rng(5)
    for k in range(200):
        pose = [*rng.uniform(-10, 10, 2), rng.uniform(-10, 10)]
        draws = np.random.default_rng((7, k))
        expected = np.asarray(pose) + draws.standard_normal(3) * [0.0, 0.0, 0.0]
        assert not draws.random() >= config.arrival_probability
        expected[2] = wrap_angle(expected[2])
        np.testing.assert_array_equal(draw_pose_sample(config, 7, k, pose), expected)
