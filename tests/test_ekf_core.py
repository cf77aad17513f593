"""The intermittent EKF's math (drake_nav.estimation.ekf): consistency, growth and
shrinkage of the covariance, the gate, yaw wrapping and invalid measurements."""

import math

import numpy as np
import pytest
from scipy.stats import chi2

from drake_nav.control import wrap_angle
from drake_nav.estimation.ekf import (
    MEASUREMENT_VARIANCE_FLOOR,
    Outcome,
    ProcessNoise,
    correct,
    gate_threshold,
    innovation,
    nees,
    position_std,
    predict,
    unicycle_step,
)

DT = 1 / 60
R = np.diag([0.02**2, 0.02**2, 0.02**2])
GATE = gate_threshold()


def _monte_carlo(filter_noise, truth_noise, runs=100, steps=360, arrival=0.3, seed=7):
    """NEES (runs, steps) of the filter on unicycles whose true velocities deviate from
    the applied ones as ``truth_noise`` says, measured with noise R, each sample arriving
    with probability ``arrival``, and no measurement at all during steps 120-239."""
    rng = np.random.default_rng(seed)
    P0 = np.diag([0.05**2, 0.05**2, 0.05**2])
    density = np.array([truth_noise.velocity, truth_noise.yaw_rate])
    errors = np.zeros((runs, steps))
    for r in range(runs):
        q_true = np.array([0.0, 0.0, rng.uniform(-math.pi, math.pi)])
        q = q_true + rng.multivariate_normal(np.zeros(3), P0)
        P = P0.copy()
        phase = rng.uniform(0, 2 * math.pi)
        for k in range(steps):
            s = k * DT + phase
            u = np.array([0.8 + 0.2 * math.sin(0.5 * s), 1.5 * math.cos(s)])
            u_true = u + rng.standard_normal(2) * density / math.sqrt(DT)
            q_true, _ = unicycle_step(q_true, u_true, DT)
            q_true[:2] += rng.standard_normal(2) * truth_noise.position * math.sqrt(DT)
            q, P = predict(q, P, u, DT, filter_noise)
            if not 120 <= k < 240 and rng.random() < arrival:
                z = q_true + rng.multivariate_normal(np.zeros(3), R)
                z[2] = math.remainder(z[2], 2 * math.pi)
                q, P, _ = correct(q, P, z, R, GATE)
            errors[r, k] = nees(q_true, q, P)
    return errors


def test_filter_is_consistent_over_a_monte_carlo_of_100_runs():
    """The ensemble-averaged NEES stays within its 95 % χ²(3·100)/100 bounds, through
    intermittent arrivals and a 2 s blackout (Bar-Shalom's consistency test)."""
    runs = 100
    average = _monte_carlo(ProcessNoise(), ProcessNoise(), runs=runs).mean(axis=0)
    low, high = chi2.ppf([0.025, 0.975], 3 * runs) / runs
    inside = np.mean((average >= low) & (average <= high))
    assert inside >= 0.9, f"only {inside:.0%} of the steps within [{low:.2f}, {high:.2f}]"
    assert low <= average.mean() <= high


def test_the_consistency_test_catches_an_overconfident_filter():
    """A filter that assumes a tenth of the true process noise fails the same test."""
    truth = ProcessNoise()
    overconfident = ProcessNoise(truth.velocity / 10, truth.yaw_rate / 10, truth.position / 10)
    average = _monte_carlo(overconfident, truth, runs=30, steps=240).mean(axis=0)
    assert average[120:].mean() > chi2.ppf(0.975, 3 * 30) / 30


def test_covariance_grows_without_measurements_and_shrinks_with_them():
    q, P = np.zeros(3), np.diag([1e-4, 1e-4, 1e-4])
    stds = [position_std(P)]
    for _ in range(60):  # 1 s at 1 m/s, no measurement
        q, P = predict(q, P, [1.0, 0.3], DT)
        stds.append(position_std(P))
        assert np.all(np.linalg.eigvalsh(P) > 0)
    assert np.all(np.diff(stds) > 0)
    assert np.trace(P) > 3e-4 + 1e-3
    traces = [np.trace(P)]
    for _ in range(5):
        q, P, outcome = correct(q, P, q, R, GATE)
        assert outcome is Outcome.ACCEPTED
        traces.append(np.trace(P))
    assert np.all(np.diff(traces) < 0)
    assert position_std(P) < stds[-1] / 2


def test_covariance_grows_at_rest_too():
    P0 = np.diag([1e-4, 1e-4, 1e-4])
    _, P = predict(np.zeros(3), P0, [0.0, 0.0], 1.0)
    assert np.all(np.diag(P) > np.diag(P0))


def test_correction_pulls_towards_the_measurement_by_the_kalman_gain():
    q, P = np.array([1.0, 2.0, 0.5]), np.diag([0.04**2, 0.04**2, 0.03**2])
    z = q + [0.03, -0.02, 0.01]
    q_next, P_next, outcome = correct(q, P, z, R, GATE)
    assert outcome is Outcome.ACCEPTED
    R_used = R + np.diag([1e-6] * 3)
    gain = np.diag(P) / (np.diag(P) + np.diag(R_used))
    np.testing.assert_allclose(q_next, q + gain * (z - q), rtol=1e-12)
    np.testing.assert_allclose(np.diag(P_next), np.diag(P) * (1 - gain), rtol=1e-12)


def test_gate_rejects_a_measurement_1_m_off():
    q, P = np.array([2.0, 1.0, 0.3]), np.diag([0.03**2, 0.03**2, 0.02**2])
    for offset in ([1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.7071, 0.7071, 0.0]):
        q_next, P_next, outcome = correct(q, P, q + offset, R, GATE)
        assert outcome is Outcome.GATED
        np.testing.assert_array_equal(q_next, q)
        np.testing.assert_array_equal(P_next, P)
    # A plausible measurement, a few centimetres off, passes.
    assert correct(q, P, q + [0.04, -0.03, 0.02], R, GATE)[2] is Outcome.ACCEPTED


def test_gate_threshold_is_the_chi2_quantile():
    assert gate_threshold(0.999) == pytest.approx(16.266, abs=1e-3)
    assert gate_threshold(0.99) == pytest.approx(11.345, abs=1e-3)


def test_yaw_innovation_wraps_across_pi():
    q, P = np.array([0.0, 0.0, math.pi - 0.01]), np.diag([1e-4, 1e-4, 0.02**2])
    z = np.array([0.0, 0.0, -math.pi + 0.01])  # 0.02 rad further on, across ±π
    assert innovation(q, z)[2] == pytest.approx(0.02)
    q_next, _, outcome = correct(q, P, z, R, GATE)
    assert outcome is Outcome.ACCEPTED
    # Moved forward by about half of 0.02 rad, wrapped, not by −2π.
    assert abs(math.remainder(q_next[2] - (math.pi - 0.01), 2 * math.pi) - 0.01) < 0.003
    assert -math.pi < q_next[2] <= math.pi
    q_after, _ = predict(np.array([0.0, 0.0, 3.1]), P, [0.0, 1.0], 0.1)
    assert q_after[2] == pytest.approx(3.2 - 2 * math.pi)


@pytest.mark.parametrize("bad", [
    ("z", 0, math.nan), ("z", 2, math.inf), ("z", 1, -math.inf),
    ("R", 4, math.nan), ("R", 0, math.inf),
])
def test_nan_or_infinite_measurement_is_rejected_never_absorbed(bad):
    which, index, value = bad
    q, P = np.array([1.0, 1.0, 0.1]), np.diag([1e-3, 1e-3, 1e-3])
    z, R_bad = q.copy(), R.copy().ravel()
    (z if which == "z" else R_bad)[index] = value
    q_next, P_next, outcome = correct(q, P, z, R_bad, GATE)
    assert outcome is Outcome.INVALID
    np.testing.assert_array_equal(q_next, q)
    np.testing.assert_array_equal(P_next, P)


def test_a_covariance_that_makes_s_indefinite_is_rejected():
    q, P = np.zeros(3), np.diag([1e-3, 1e-3, 1e-3])
    assert correct(q, P, q, -np.eye(3), GATE)[2] is Outcome.INVALID


def test_unicycle_step_is_the_exact_arc_and_its_jacobian():
    q0, u, dt = np.array([0.3, -0.2, 0.4]), (0.9, 1.7), 0.2
    q_fine = q0.copy()
    for _ in range(20000):  # fine Euler integration of paper eq. (7)
        theta = q_fine[2]
        q_fine += dt / 20000 * np.array([u[0] * math.cos(theta), u[0] * math.sin(theta), u[1]])
    q1, F = unicycle_step(q0, u, dt)
    np.testing.assert_allclose(q1, q_fine, atol=1e-5)
    np.testing.assert_allclose(unicycle_step(q0, (0.9, 0.0), dt)[0],
                               q0 + [0.18 * math.cos(0.4), 0.18 * math.sin(0.4), 0.0])
    h = 1e-7
    numeric = np.column_stack([
        (unicycle_step(q0 + h * e, u, dt)[0] - unicycle_step(q0 - h * e, u, dt)[0]) / (2 * h)
        for e in np.eye(3)])
    np.testing.assert_allclose(F, numeric, atol=1e-6)


def test_process_noise_follows_the_heading():
    Q = ProcessNoise(velocity=0.1, yaw_rate=0.2, position=0.0).covariance(math.pi / 2, 2.0)
    np.testing.assert_allclose(Q, np.diag([0.0, 0.02, 0.08]), atol=1e-15)


def test_position_std_is_the_largest_xy_standard_deviation():
    A = np.array([[0.04, 0.01, 0.002], [0.01, 0.02, 0.0], [0.002, 0.0, 0.5]])
    assert position_std(A) == pytest.approx(math.sqrt(np.linalg.eigvalsh(A[:2, :2]).max()))
    assert position_std(np.diag([0.09, 0.01, 9.0])) == pytest.approx(0.3)


def _numpy_predict(q, P, u, dt, noise=ProcessNoise()):
    """The matrix form of ``predict`` (the code before its scalar version)."""
    if dt <= 0.0:
        return np.asarray(q, float), np.asarray(P, float)
    q_next, F = unicycle_step(q, u, dt)
    P_next = F @ P @ F.T + noise.covariance(q[2], dt)
    return q_next, 0.5 * (P_next + P_next.T)


def _numpy_correct(q, P, z, R, threshold):
    """The matrix form of ``correct`` (the code before its scalar version)."""
    z = np.asarray(z, float)[:3]
    R = np.asarray(R, float).reshape(3, 3)
    if not (np.all(np.isfinite(z)) and np.all(np.isfinite(R))):
        return q, P, Outcome.INVALID
    R = 0.5 * (R + R.T) + np.diag(MEASUREMENT_VARIANCE_FLOOR)
    nu = innovation(q, z)
    S = P + R
    try:
        L = np.linalg.cholesky(S)
    except np.linalg.LinAlgError:
        return q, P, Outcome.INVALID
    whitened = np.linalg.solve(L, nu)
    if not float(whitened @ whitened) <= threshold:
        return q, P, Outcome.GATED
    K = np.linalg.solve(S, P).T
    q_next = q + K @ nu
    q_next[2] = wrap_angle(q_next[2])
    A = np.eye(3) - K
    P_next = A @ P @ A.T + K @ R @ K.T
    return q_next, 0.5 * (P_next + P_next.T), Outcome.ACCEPTED


def _random_covariance(rng, scale):
    root = rng.normal(size=(3, 3)) * scale
    P = root @ root.T + np.diag(rng.uniform(0.1, 1.0, 3)) * scale ** 2
    return 0.5 * (P + P.T)


def test_the_scalar_predict_and_correct_are_the_matrix_forms():
    """predict and correct in scalar arithmetic give the matrix forms' numbers to
    1e-12 (rounding), and the same outcomes, over random filters, velocities,
    measurements and covariances (gated and accepted ones)."""
    rng = np.random.default_rng(2024)
    threshold = gate_threshold()
    outcomes = {outcome: 0 for outcome in Outcome}
    for _ in range(3000):
        scale = 10.0 ** rng.uniform(-3, 0)
        q = np.array([*rng.uniform(-20, 20, 2), rng.uniform(-math.pi, math.pi)])
        P = _random_covariance(rng, scale)
        u = [rng.uniform(-1, 1), rng.choice([0.0, 1e-7, rng.uniform(-2, 2)])]
        dt = rng.choice([0.0, 0.025, rng.uniform(0, 1)])
        q1, P1 = predict(q, P, u, dt)
        q2, P2 = _numpy_predict(q, P, u, dt)
        np.testing.assert_allclose(q1, q2, rtol=0, atol=1e-12)
        np.testing.assert_allclose(P1, P2, rtol=0, atol=1e-12)
        assert np.array_equal(P1, P1.T)
        R = _random_covariance(rng, 10.0 ** rng.uniform(-3, -1)) * rng.choice([0.0, 1.0])
        z = q2 + rng.normal(size=3) * np.sqrt(np.diag(P2 + R)) * rng.choice([0.5, 3.0])
        z[2] += rng.choice([0.0, 2 * math.pi])  # an unwrapped yaw too
        q3, P3, outcome = correct(q2, P2, z, R, threshold)
        q4, P4, expected = _numpy_correct(q2, P2, z, R, threshold)
        assert outcome == expected
        outcomes[outcome] += 1
        np.testing.assert_allclose(q3, q4, rtol=0, atol=1e-12)
        np.testing.assert_allclose(P3, P4, rtol=0, atol=1e-12)
    assert outcomes[Outcome.ACCEPTED] > 1000 and outcomes[Outcome.GATED] > 100
    # Not finite, or not positive definite: INVALID in both.
    P = np.eye(3) * 1e-4
    for R in (np.full((3, 3), np.nan), -np.eye(3), np.diag([1.0, -0.5, 1.0]),
              np.diag([1.0, 1.0, -0.5])):
        assert correct(q, P, q, R, threshold)[2] == Outcome.INVALID
        assert _numpy_correct(q, P, q, R, threshold)[2] == Outcome.INVALID
