"""IntermittentEkf as a Drake system: fixed inputs -> one discrete update -> outputs."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_nav.estimation import IntermittentEkf
from drake_nav.estimation.ekf import correct, gate_threshold, position_std, predict

PERIOD = 1 / 60
R = np.diag([0.02**2, 0.02**2, 0.02**2]).ravel()
START = [1.0, 2.0, 0.3]


def _ekf(measurement=(0.0, 0.0, 0.0, -math.inf, 0.0), velocity=(0.0, 0.0), start=START):
    ekf = IntermittentEkf(start, PERIOD)
    context = ekf.CreateDefaultContext()
    ekf.GetInputPort("pose_measurement").FixValue(context, list(measurement))
    ekf.GetInputPort("pose_measurement_covariance").FixValue(context, R)
    ekf.GetInputPort("velocity").FixValue(context, list(velocity))
    return ekf, context


def _step(ekf, context):
    """One periodic update at the next multiple of the period."""
    context.SetTime(context.get_time() + PERIOD)
    context.SetDiscreteState(ekf.EvalUniquePeriodicDiscreteUpdate(context))


def _output(ekf, context, name):
    return ekf.GetOutputPort(name).Eval(context)


def _P(ekf, context):
    return _output(ekf, context, "covariance").reshape(3, 3)


def test_no_input_feeds_through():
    ekf, _ = _ekf()
    assert not any(ekf.HasDirectFeedthrough(i, j)
                   for i in range(ekf.num_input_ports()) for j in range(ekf.num_output_ports()))


def test_predicts_from_the_velocity_without_measurements():
    ekf, context = _ekf(velocity=(0.8, 0.5))
    P0 = _P(ekf, context)
    _step(ekf, context)
    q, P = predict(np.array(START), P0, [0.8, 0.5], PERIOD)
    np.testing.assert_allclose(_output(ekf, context, "estimated_pose"), q)
    np.testing.assert_allclose(_P(ekf, context), P)
    np.testing.assert_allclose(_output(ekf, context, "estimated_velocity"),
                               [0.8 * math.cos(q[2]), 0.8 * math.sin(q[2]), 0.5])
    assert _output(ekf, context, "position_std")[0] == pytest.approx(position_std(P))
    assert ekf.measurement_counts(context) == {"accepted": 0, "gated": 0, "invalid": 0}


def test_corrects_once_per_new_measurement_time():
    ekf, context = _ekf()
    ekf.GetInputPort("pose_measurement").FixValue(context, [1.03, 2.0, 0.3, 0.0, 1.0])
    _step(ekf, context)
    assert ekf.measurement_counts(context)["accepted"] == 1
    x_after = _output(ekf, context, "estimated_pose")[0]
    assert 1.0 < x_after < 1.03
    std_after = _output(ekf, context, "position_std")[0]
    for _ in range(3):  # the same sample again: not new, only predicted
        _step(ekf, context)
    assert ekf.measurement_counts(context)["accepted"] == 1
    assert _output(ekf, context, "estimated_pose")[0] == x_after
    assert _output(ekf, context, "position_std")[0] > std_after
    np.testing.assert_array_equal(_output(ekf, context, "measurement_counts"), [1, 0, 0])


def test_corrects_at_the_time_the_sample_was_taken():
    """A sample taken between two steps: predict to it, correct, predict to now."""
    u = (1.0, 0.4)
    ekf, context = _ekf(velocity=u)
    _step(ekf, context)
    q, P = _output(ekf, context, "estimated_pose"), _P(ekf, context)
    t_sample = context.get_time() + 0.4 * PERIOD
    z = np.array([1.05, 2.01, 0.32])
    ekf.GetInputPort("pose_measurement").FixValue(context, [*z, t_sample, 1.0])
    _step(ekf, context)
    q, P = predict(q, P, u, 0.4 * PERIOD)
    q, P, _ = correct(q, P, z, R, gate_threshold())
    q, P = predict(q, P, u, 0.6 * PERIOD)
    np.testing.assert_allclose(_output(ekf, context, "estimated_pose"), q, atol=1e-12)
    np.testing.assert_allclose(_P(ekf, context), P, atol=1e-15)


def test_gates_an_outlier_and_counts_it():
    ekf, context = _ekf()
    ekf.GetInputPort("pose_measurement").FixValue(context, [2.0, 2.0, 0.3, 0.0, 1.0])
    _step(ekf, context)
    assert ekf.measurement_counts(context) == {"accepted": 0, "gated": 1, "invalid": 0}
    np.testing.assert_allclose(_output(ekf, context, "estimated_pose"), START)


@pytest.mark.parametrize("measurement", [
    [1.0, 2.0, 0.3, 0.0, 0.0],         # flagged invalid
    [math.nan, 2.0, 0.3, 0.0, 1.0],     # NaN
    [1.0, math.inf, 0.3, 0.0, 1.0],     # infinite
    [1.0, 2.0, 0.3, 0.0, math.nan],     # NaN flag
])
def test_invalid_measurements_are_counted_and_never_absorbed(measurement):
    ekf, context = _ekf()
    ekf.GetInputPort("pose_measurement").FixValue(context, measurement)
    P0 = _P(ekf, context)
    _step(ekf, context)
    assert ekf.measurement_counts(context) == {"accepted": 0, "gated": 0, "invalid": 1}
    np.testing.assert_allclose(_output(ekf, context, "estimated_pose"), START)
    assert np.all(np.diag(_P(ekf, context)) > np.diag(P0))


def test_a_nan_time_is_no_measurement_and_a_nan_velocity_is_ignored():
    ekf, context = _ekf(measurement=[1.0, 2.0, 0.3, math.nan, 1.0], velocity=(0.5, 0.0))
    _step(ekf, context)
    ekf.GetInputPort("velocity").FixValue(context, [math.nan, 0.0])
    _step(ekf, context)
    q = _output(ekf, context, "estimated_pose")
    assert np.all(np.isfinite(q)) and q[0] > START[0]
    assert sum(ekf.measurement_counts(context).values()) == 0


def test_starts_its_clock_at_initialization():
    """Started at t = 5 s, its first step predicts over one period, not 5 s."""
    ekf, context = _ekf(velocity=(1.0, 0.0))
    context.SetTime(5.0)
    simulator = Simulator(ekf, context)
    simulator.Initialize()
    simulator.AdvanceTo(5.0 + 1.5 * PERIOD)  # the updates at 5 s and 5 s + 1 period
    assert _output(ekf, context, "estimated_pose")[0] == pytest.approx(
        START[0] + PERIOD * math.cos(START[2]))


def test_heading_estimate_stays_wrapped():
    ekf, context = _ekf(velocity=(0.0, 2.0), start=[0.0, 0.0, 3.1])
    for _ in range(10):
        _step(ekf, context)
    theta = _output(ekf, context, "estimated_pose")[2]
    assert theta == pytest.approx(3.1 + 20 * PERIOD - 2 * math.pi)
