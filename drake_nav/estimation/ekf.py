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
MEASUREMENT_VARIANCE_FLOOR = np.array([1e-6, 1e-6, 1e-6])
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
    v, omega = float(u[0]), float(u[1])
    x, y, theta = q
    half = 0.5 * omega * dt
    sinc = math.sin(half) / half if abs(half) > 1e-6 else 1.0 - half * half / 6.0
    chord = v * dt * sinc
    mid = theta + half
    dx, dy = chord * math.cos(mid), chord * math.sin(mid)
    q_next = np.array([x + dx, y + dy, wrap_angle(theta + 2.0 * half)])
    jacobian = np.array([[1.0, 0.0, -dy], [0.0, 1.0, dx], [0.0, 0.0, 1.0]])
    return q_next, jacobian


def predict(q, P, u, dt: float, noise: ProcessNoise = ProcessNoise()):
    """(q, P) propagated over ``dt`` ≥ 0 s with the applied velocities u = [v, ω]."""
    if dt <= 0.0:
        return np.asarray(q, float), np.asarray(P, float)
    q_next, F = unicycle_step(q, u, dt)
    P_next = F @ P @ F.T + noise.covariance(q[2], dt)
    return q_next, 0.5 * (P_next + P_next.T)


def innovation(q, z) -> np.ndarray:
    """ν = z − q, with the yaw difference wrapped to (−π, π]."""
    nu = np.asarray(z, float)[:3] - np.asarray(q, float)
    nu[2] = wrap_angle(nu[2])
    return nu


def correct(q, P, z, R, threshold: float):
    """(q, P, outcome) after the measurement z = [x, y, θ] with covariance R (3×3):
    unchanged unless the outcome is ``Outcome.ACCEPTED``. ``threshold`` is the gate on
    the squared Mahalanobis distance (:func:`gate_threshold`)."""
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
    if not float(whitened @ whitened) <= threshold:  # also rejects NaN
        return q, P, Outcome.GATED
    K = np.linalg.solve(S, P).T  # P S⁻¹ (P and S symmetric)
    q_next = q + K @ nu
    q_next[2] = wrap_angle(q_next[2])
    A = np.eye(3) - K
    P_next = A @ P @ A.T + K @ R @ K.T
    return q_next, 0.5 * (P_next + P_next.T), Outcome.ACCEPTED


def position_std(P) -> float:
    """√ of the largest eigenvalue of P's xy block (m): the position error's standard
    deviation along its worst direction."""
    P = np.asarray(P, float).reshape(3, 3)
    a, b, c = P[0, 0], P[0, 1], P[1, 1]
    largest = 0.5 * (a + c) + math.hypot(0.5 * (a - c), b)
    return math.sqrt(max(largest, 0.0))


def nees(q_true, q_estimate, P) -> float:
    """The normalised estimation error squared eᵀ P⁻¹ e (yaw error wrapped)."""
    e = innovation(q_estimate, q_true)
    return float(e @ np.linalg.solve(np.asarray(P, float).reshape(3, 3), e))


def resting_position_std(noise_xy_m: float, interval: float,
                         noise: ProcessNoise = ProcessNoise()) -> float:
    """The filter's position standard deviation (m) for a robot at rest, just before a
    correction, in the steady state of one measurement (σ ``noise_xy_m``, m) every
    ``interval`` s: the scalar Riccati recursion along the worse axis (the heading's,
    where σ_v adds to the random walk)."""
    q = (noise.velocity ** 2 + noise.position ** 2) * interval
    r = noise_xy_m ** 2 + float(MEASUREMENT_VARIANCE_FLOOR[0])
    posterior = prior = r
    for _ in range(500):
        prior = posterior + q
        posterior = prior * r / (prior + r)
    return math.sqrt(prior)
