"""The intermittent extended Kalman filter of the unicycle, as plain numpy (docs/design.md).

State q = [x, y, θ] (world frame, m, m, rad; θ kept in (−π, π]) with covariance P (3×3).
The drake systems (:class:`~drake_nav.systems.IntermittentEkf`) and the tests call these
functions; they hold no state of their own.

Prediction (every filter step, from the applied velocities u = [v, ω] held over dt):
the exact arc of the unicycle (paper eq. 7) for constant u,

    Δθ = ω dt,   x += v dt sinc(Δθ/2) cos(θ + Δθ/2),   y += v dt sinc(Δθ/2) sin(θ + Δθ/2),

so a noise-free robot driven by piecewise-constant commands is predicted exactly, with
the Jacobian F = ∂q⁺/∂q and P ← F P Fᵀ + Q(θ, dt).

Process noise (:class:`ProcessNoise`): the robot's true velocities differ from the applied
ones by white noise of spectral density diag(σ_v², σ_ω²), plus an isotropic position
random walk σ_p (lateral slip of a skid-steer base), so that

    Q = (B(θ) diag(σ_v², σ_ω²) B(θ)ᵀ + diag(σ_p², σ_p², 0)) dt,
    B(θ) = [[cos θ, 0], [sin θ, 0], [0, 1]].

Defaults σ_v = 0.05 m/s/√Hz, σ_ω = 0.05 rad/s/√Hz, σ_p = 0.01 m/√s: without a
measurement for 1 s at 1 m/s the position standard deviation grows by about 5 cm and the
heading's by 0.05 rad, the dead-reckoning drift of a Husky's wheel odometry on a flat
site (a few per cent of the distance), so that sparse measurements widen the governor's
margin at a realistic pace. The simulated plant follows its commands exactly, so in
simulation these values are conservative (the filter over-estimates its error).

Correction (only when a new, valid pose measurement z with covariance R arrives; H = I):
the innovation ν = z − q with its yaw wrapped to (−π, π], S = P + R, the squared
Mahalanobis distance d² = νᵀ S⁻¹ ν. The measurement is

* ``INVALID`` (never absorbed) if z, R or S is not finite or S is not positive definite;
* ``GATED`` (an outlier) if d² exceeds the χ²(3) quantile of ``gate_probability``
  (default 0.999: d² > 16.27, so 0.1 % of good measurements are dropped);
* ``ACCEPTED`` otherwise: K = P S⁻¹, q += K ν, P ← (I − K) P (I − K)ᵀ + K R Kᵀ (Joseph form).

A variance floor (1 mm, 1 mrad squared) is added to R so that a perfect sensor (R = 0)
does not make S singular.
"""

from __future__ import annotations

import dataclasses as dc
import enum
import math

import numpy as np
from scipy.stats import chi2

from drake_nav.control import wrap_angle

#: Added to the diagonal of every measurement covariance (m², m², rad²).
MEASUREMENT_VARIANCE_FLOOR = (1e-6, 1e-6, 1e-6)
DEFAULT_GATE_PROBABILITY = 0.999


class Outcome(enum.IntEnum):
    """What a correction did with a measurement (also the index of its counter)."""

    ACCEPTED = 0
    GATED = 1
    INVALID = 2


@dc.dataclass(frozen=True)
class ProcessNoise:
    """Spectral densities of the motion's uncertainty (see the module docstring).

    ``velocity`` σ_v (m/s/√Hz) and ``yaw_rate`` σ_ω (rad/s/√Hz) of the velocity error,
    ``position`` σ_p (m/√s) of the isotropic position random walk.
    """

    velocity: float = 0.05
    yaw_rate: float = 0.05
    position: float = 0.01

    def covariance(self, theta: float, dt: float) -> np.ndarray:
        """Q (3×3) accumulated over ``dt`` s at heading ``theta``."""
        c, s = math.cos(theta), math.sin(theta)
        qv, qw, qp = self.velocity**2, self.yaw_rate**2, self.position**2
        return dt * np.array([
            [qv * c * c + qp, qv * c * s, 0.0],
            [qv * c * s, qv * s * s + qp, 0.0],
            [0.0, 0.0, qw],
        ])


def gate_threshold(probability: float = DEFAULT_GATE_PROBABILITY) -> float:
    """The χ²(3) quantile below which a measurement's d² is accepted."""
    return float(chi2.ppf(probability, 3))


def unicycle_step(q: np.ndarray, u, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(q⁺, F): the pose after ``dt`` s at constant u = [v, ω] (exact arc; θ wrapped),
    and the Jacobian ∂q⁺/∂q."""
    x, y, theta = q
    q_next, dx, dy = _arc(x, y, theta, float(u[0]), float(u[1]), dt)
    jacobian = np.array([[1.0, 0.0, -dy], [0.0, 1.0, dx], [0.0, 0.0, 1.0]])
    return np.array(q_next), jacobian


def _arc(x, y, theta, v, omega, dt):
    """(q⁺, dx, dy): the pose after ``dt`` s along the arc of constant (v, ω) from
    [x, y, θ] (a list, θ wrapped), and its translation (m), which F's last column holds."""
    half = 0.5 * omega * dt
    sinc = math.sin(half) / half if abs(half) > 1e-6 else 1.0 - half * half / 6.0
    chord = v * dt * sinc
    mid = theta + half
    dx, dy = chord * math.cos(mid), chord * math.sin(mid)
    return [x + dx, y + dy, wrap_angle(theta + 2.0 * half)], dx, dy


def predict(q, P, u, dt: float, noise: ProcessNoise = ProcessNoise()):
    """(q, P) propagated over ``dt`` ≥ 0 s with the applied velocities u = [v, ω]
    (:func:`predict_floats` on arrays)."""
    q_next, p_next = predict_floats(np.asarray(q, float).tolist(),
                                    np.asarray(P, float).ravel().tolist(),
                                    float(u[0]), float(u[1]), dt, noise)
    return np.array(q_next), np.array(p_next).reshape(3, 3)


def predict_floats(q: list, p: list, v: float, omega: float, dt: float,
                   noise: ProcessNoise) -> tuple[list, list]:
    """:func:`predict` on Python floats: q [x, y, θ] and P row-major (9) as lists,
    u = (v, ω); returns (q⁺, P⁺) as lists (``q`` and ``p`` themselves if ``dt`` ≤ 0).

    Scalar arithmetic (numpy's per-call cost dominates on 3×3 arrays): the step of
    :func:`unicycle_step` and F P Fᵀ + Q written out for F's structure (the products
    with F's zeros and ones dropped), the same numbers as the matrix products up to
    their rounding (``tests/test_ekf_core.py``)."""
    if dt <= 0.0:
        return q, p
    x, y, theta = q
    q_next, dx, dy = _arc(x, y, theta, v, omega, dt)
    p00, p01, p02, p10, p11, p12, p20, p21, p22 = p
    # M = F P with F = [[1, 0, −dy], [0, 1, dx], [0, 0, 1]]; N = M Fᵀ.
    a, b = -dy, dx
    m00, m01, m02 = p00 + a * p20, p01 + a * p21, p02 + a * p22
    m10, m11, m12 = p10 + b * p20, p11 + b * p21, p12 + b * p22
    n00, n01, n02 = m00 + a * m02, m01 + b * m02, m02
    n10, n11, n12 = m10 + a * m12, m11 + b * m12, m12
    n20, n21, n22 = p20 + a * p22, p21 + b * p22, p22
    # + Q (ProcessNoise.covariance's elements), then the symmetric part.
    c, s = math.cos(theta), math.sin(theta)
    qv, qw, qp = noise.velocity ** 2, noise.yaw_rate ** 2, noise.position ** 2
    n00 += dt * (qv * c * c + qp)
    n01 += dt * (qv * c * s)
    n10 += dt * (qv * c * s)
    n11 += dt * (qv * s * s + qp)
    n22 += dt * qw
    o01, o02, o12 = 0.5 * (n01 + n10), 0.5 * (n02 + n20), 0.5 * (n12 + n21)
    return q_next, [n00, o01, o02, o01, n11, o12, o02, o12, n22]


def innovation(q, z) -> np.ndarray:
    """ν = z − q, with the yaw difference wrapped to (−π, π]."""
    nu = np.asarray(z, float)[:3] - np.asarray(q, float)
    nu[2] = wrap_angle(nu[2])
    return nu


def correct(q, P, z, R, threshold: float):
    """(q, P, outcome) after the measurement z = [x, y, θ] with covariance R (3×3):
    unchanged unless the outcome is ``Outcome.ACCEPTED``. ``threshold`` is the gate on
    the squared Mahalanobis distance (:func:`gate_threshold`). :func:`correct_floats`
    on arrays."""
    q_next, p_next, outcome = correct_floats(
        np.asarray(q, float).tolist(), np.asarray(P, float).reshape(9).tolist(),
        np.asarray(z, float)[:3].tolist(), np.asarray(R, float).reshape(9).tolist(), threshold)
    if outcome is not Outcome.ACCEPTED:
        return q, P, outcome
    return np.array(q_next), np.array(p_next).reshape(3, 3), outcome


def correct_floats(q: list, p: list, z: list, r: list, threshold: float):
    """:func:`correct` on Python floats: q and z [x, y, θ], P and R row-major (9) as
    lists; returns (q⁺, P⁺, outcome), q⁺ and P⁺ lists (``q`` and ``p`` themselves
    unless the outcome is ``Outcome.ACCEPTED``).

    Scalar arithmetic for the 3×3 algebra (numpy's per-call cost dominates): S's
    Cholesky factor L (S not positive definite, or not finite, when a pivot is not
    > 0, as LAPACK's test), d² = |L⁻¹ν|², K = P S⁻¹ by the two triangular solves, the
    Joseph form written out; the same numbers as numpy's up to rounding
    (``tests/test_ekf_core.py``)."""
    if not all(map(math.isfinite, z)) or not all(map(math.isfinite, r)):
        return q, p, Outcome.INVALID
    f0, f1, f2 = MEASUREMENT_VARIANCE_FLOOR
    # R ← ½(R + Rᵀ) + diag(floor).
    r00, r11, r22 = r[0] + f0, r[4] + f1, r[8] + f2
    r01, r02, r12 = 0.5 * (r[1] + r[3]), 0.5 * (r[2] + r[6]), 0.5 * (r[5] + r[7])
    q0, q1, q2 = q
    nu0, nu1 = z[0] - q0, z[1] - q1
    nu2 = wrap_angle(z[2] - q2)
    p00, p01, p02, _, p11, p12, _, _, p22 = p
    s00, s01, s02, s11, s12, s22 = p00 + r00, p01 + r01, p02 + r02, p11 + r11, p12 + r12, \
        p22 + r22
    # S = L Lᵀ (the lower triangle).
    if not s00 > 0.0:
        return q, p, Outcome.INVALID
    l00 = math.sqrt(s00)
    l10, l20 = s01 / l00, s02 / l00
    d = s11 - l10 * l10
    if not d > 0.0:
        return q, p, Outcome.INVALID
    l11 = math.sqrt(d)
    l21 = (s12 - l20 * l10) / l11
    d = s22 - l20 * l20 - l21 * l21
    if not d > 0.0:
        return q, p, Outcome.INVALID
    l22 = math.sqrt(d)
    w0 = nu0 / l00
    w1 = (nu1 - l10 * w0) / l11
    w2 = (nu2 - l20 * w0 - l21 * w1) / l22
    if not w0 * w0 + w1 * w1 + w2 * w2 <= threshold:  # also rejects NaN
        return q, p, Outcome.GATED

    def solve(b0, b1, b2):
        """Row of K = P S⁻¹: solves S k = b (P's row; P and S symmetric)."""
        y0 = b0 / l00
        y1 = (b1 - l10 * y0) / l11
        y2 = (b2 - l20 * y0 - l21 * y1) / l22
        x2 = y2 / l22
        x1 = (y1 - l21 * x2) / l11
        return (y0 - l10 * x1 - l20 * x2) / l00, x1, x2

    k00, k01, k02 = solve(p00, p01, p02)
    k10, k11, k12 = solve(p01, p11, p12)
    k20, k21, k22 = solve(p02, p12, p22)
    q_next = [q0 + (k00 * nu0 + k01 * nu1 + k02 * nu2),
              q1 + (k10 * nu0 + k11 * nu1 + k12 * nu2),
              wrap_angle(q2 + (k20 * nu0 + k21 * nu1 + k22 * nu2))]
    # P ← A P Aᵀ + K R Kᵀ with A = I − K: the rows of A P and K R (P, R symmetric) ...
    a00, a01, a02 = 1.0 - k00, -k01, -k02
    a10, a11, a12 = -k10, 1.0 - k11, -k12
    a20, a21, a22 = -k20, -k21, 1.0 - k22

    def times_symmetric(c0, c1, c2, m00, m01, m02, m11, m12, m22):
        """The row (c0, c1, c2) times the symmetric matrix M (its upper triangle)."""
        return (c0 * m00 + c1 * m01 + c2 * m02, c0 * m01 + c1 * m11 + c2 * m12,
                c0 * m02 + c1 * m12 + c2 * m22)

    pu, ru = (p00, p01, p02, p11, p12, p22), (r00, r01, r02, r11, r12, r22)
    ap00, ap01, ap02 = times_symmetric(a00, a01, a02, *pu)
    ap10, ap11, ap12 = times_symmetric(a10, a11, a12, *pu)
    ap20, ap21, ap22 = times_symmetric(a20, a21, a22, *pu)
    kr00, kr01, kr02 = times_symmetric(k00, k01, k02, *ru)
    kr10, kr11, kr12 = times_symmetric(k10, k11, k12, *ru)
    kr20, kr21, kr22 = times_symmetric(k20, k21, k22, *ru)
    # ... times the columns of Aᵀ and Kᵀ, the upper triangle (the lower one would be the
    # same products in another order; the upper one is used for both).
    j00 = (ap00 * a00 + ap01 * a01 + ap02 * a02) + (kr00 * k00 + kr01 * k01 + kr02 * k02)
    j01 = (ap00 * a10 + ap01 * a11 + ap02 * a12) + (kr00 * k10 + kr01 * k11 + kr02 * k12)
    j02 = (ap00 * a20 + ap01 * a21 + ap02 * a22) + (kr00 * k20 + kr01 * k21 + kr02 * k22)
    j11 = (ap10 * a10 + ap11 * a11 + ap12 * a12) + (kr10 * k10 + kr11 * k11 + kr12 * k12)
    j12 = (ap10 * a20 + ap11 * a21 + ap12 * a22) + (kr10 * k20 + kr11 * k21 + kr12 * k22)
    j22 = (ap20 * a20 + ap21 * a21 + ap22 * a22) + (kr20 * k20 + kr21 * k21 + kr22 * k22)
    return q_next, [j00, j01, j02, j01, j11, j12, j02, j12, j22], Outcome.ACCEPTED


def position_std(P) -> float:
    """√ of the largest eigenvalue of P's xy block (m): the position error's standard
    deviation along its worst direction."""
    a, b, _, _, c = np.asarray(P, float).reshape(9)[:5].tolist()  # Python floats
    largest = 0.5 * (a + c) + math.hypot(0.5 * (a - c), b)
    return math.sqrt(max(largest, 0.0))


def nees(q_true, q_estimate, P) -> float:
    """The normalised estimation error squared eᵀ P⁻¹ e (yaw error wrapped)."""
    e = innovation(q_estimate, q_true)
    return float(e @ np.linalg.solve(np.asarray(P, float).reshape(3, 3), e))


def sensor_resting_std(sensor) -> float:
    """:func:`resting_position_std` for a pose ``sensor`` (a
    :class:`~drake_nav.scenario.SensorConfig`): its noise, at its mean interval between
    poses, 1 / (rate × arrival probability)."""
    return resting_position_std(sensor.noise_xy_m,
                                1.0 / (sensor.rate_hz * sensor.arrival_probability))


def resting_position_std(noise_xy_m: float, interval: float,
                         noise: ProcessNoise = ProcessNoise()) -> float:
    """The filter's position standard deviation (m) for a robot at rest, just before a
    correction, in the steady state of one measurement (σ ``noise_xy_m``, m) every
    ``interval`` s: the scalar Riccati recursion along the worse axis (the heading's,
    where σ_v adds to the random walk)."""
    q = (noise.velocity ** 2 + noise.position ** 2) * interval
    r = noise_xy_m ** 2 + MEASUREMENT_VARIANCE_FLOOR[0]
    posterior = prior = r
    for _ in range(500):
        prior = posterior + q
        posterior = prior * r / (prior + r)
    return math.sqrt(prior)
