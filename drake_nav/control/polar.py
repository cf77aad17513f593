"""The polar-coordinate posture stabilizer's law (Aicardi et al. 1995; paper §4.1).

With Δx = x_v − x, Δy = y_v − y, ρ = ‖(Δx, Δy)‖ and the line of sight ψ = atan2(Δy, Δx):

* heading error     α = wrap(ψ − θ)     (the paper's δ)
* goal-frame angle  β = wrap(ψ − θ_v)   (the paper's γ)
* v = k1 ρ cos α,   ω = k2 α + k1 (sin α cos α / α)(α + k3 β)

which makes V = ½(ρ² + α² + k3 β²) decrease as V̇ = −k1 ρ² cos²α − k2 α² ≤ 0. The paper
prints the law with its two angle names swapped; this is the law its proof is about.

Terminal zone (ρ < ``rho_stop``): the angles α and β are undefined at ρ = 0, dominated
by the estimate's noise at a few centimetres (ω = k2 α + … then reaches ~18 rad/s on
noise alone), and α jumps by π if the robot passes the set-point. There the law keeps
its translation and drops the line of sight:

    v = k1 ρ cos α = k1 (p_v − p)·h(θ),   ω = k2 · wrap(θ_v − θ)

v is the same (linear in the position, continuous across ρ = ``rho_stop``, insensitive
to noise), and ω no longer depends on the position at all: θ_v − θ = α − β is well
defined for every ρ. In the zone ρ never increases (d(ρ²)/dt = −2 k1 ((p_v − p)·h)² ≤ 0,
whatever ω), so the robot never leaves it; the heading error decays as e^(−k2 t) and
|v| ≤ k1 ρ, |ω| = k2 |θ_v − θ| only decrease: the zone is a terminal set, which the
governor's prediction uses (:mod:`drake_nav.governor.safety_margin`). The robot settles
on the foot of p_v on its heading line (p_v itself when it arrives along θ_v, as the
governor's reference makes it).

``rho_stop`` is sized to the estimate's uncertainty (:meth:`StabilizerGains.for_sensor`:
``TERMINAL_NOISE_FACTOR`` times the pose sensor's position noise, at least 2 cm), so the
estimate's jumps at rest stay inside the zone and outside it the line of sight is
known to a fraction of a radian.

The law is not saturated here: the plant (or the governor) enforces the limits, and
the referee counts commands beyond them.
"""

import dataclasses as dc
import math

from drake_nav.control.kinematics import wrap_angle
from drake_nav.errors import InputError


#: The terminal zone's radius in standard deviations of the sensor's position noise.
TERMINAL_NOISE_FACTOR = 5.0
#: The terminal zone's radius with a perfect sensor (m).
MIN_TERMINAL_RADIUS = 0.02


@dc.dataclass(frozen=True)
class StabilizerGains:
    """Gains of the law (paper §5: k1 = 0.8, k2 = 2.5, k3 = 3) and the terminal zone's
    radius ``rho_stop`` (m)."""

    k1: float = 0.8
    k2: float = 2.5
    k3: float = 3.0
    rho_stop: float = MIN_TERMINAL_RADIUS

    @classmethod
    def for_sensor(cls, noise_xy_m: float, robot=None) -> "StabilizerGains":
        """The paper's gains with the terminal zone sized to a pose sensor of position
        noise ``noise_xy_m`` (m, standard deviation), and the ``stabilizer:`` mapping
        of the ``robot``'s model file applied (k1, k2, k3; e.g. the Jackal's). Raises
        :class:`~drake_nav.errors.InputError` naming the field for an unknown name or a
        value that is not a positive number (V̇ = −k1 ρ² cos²α − k2 α² ≤ 0 holds for
        any positive gains)."""
        overrides = dict(getattr(robot, "stabilizer", None) or {})
        for key, value in overrides.items():
            if key not in ("k1", "k2", "k3"):
                raise InputError("unknown stabilizer gain (known: k1, k2, k3)", field=key)
            if isinstance(value, bool) or not (
                    isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InputError(f"must be a positive number, got {value!r}", field=key)
        return cls(rho_stop=max(MIN_TERMINAL_RADIUS, TERMINAL_NOISE_FACTOR * noise_xy_m),
                   **{k: float(v) for k, v in overrides.items()})


def polar_coordinates(x, y, theta, x_v, y_v, theta_v):
    """(ρ, α, β) of the pose (x, y, θ) relative to the set-point (x_v, y_v, θ_v)."""
    dx, dy = x_v - x, y_v - y
    psi = math.atan2(dy, dx)
    return math.hypot(dx, dy), wrap_angle(psi - theta), wrap_angle(psi - theta_v)


def polar_law(rho, alpha, beta, k1, k2, k3):
    """(v, ω) of the law outside the terminal zone, from the polar coordinates."""
    cos_alpha = math.cos(alpha)
    sinc_alpha = math.sin(alpha) / alpha if abs(alpha) > 1e-8 else 1.0 - alpha * alpha / 6.0
    return k1 * rho * cos_alpha, k2 * alpha + k1 * sinc_alpha * cos_alpha * (alpha + k3 * beta)


def terminal_law(x, y, theta, x_v, y_v, theta_v, k1, k2):
    """(v, ω) in the terminal zone: v = k1 (p_v − p)·h(θ), ω = k2 wrap(θ_v − θ)."""
    v = k1 * ((x_v - x) * math.cos(theta) + (y_v - y) * math.sin(theta))
    return v, k2 * wrap_angle(theta_v - theta)


def polar_control(x, y, theta, x_v, y_v, theta_v, gains=StabilizerGains()):
    """The commanded (v, ω) (m/s, rad/s) of the law, floats in and out."""
    rho, alpha, beta = polar_coordinates(x, y, theta, x_v, y_v, theta_v)
    if rho < gains.rho_stop:
        return terminal_law(x, y, theta, x_v, y_v, theta_v, gains.k1, gains.k2)
    return polar_law(rho, alpha, beta, gains.k1, gains.k2, gains.k3)


def lyapunov(x, y, theta, x_v, y_v, theta_v, gains=StabilizerGains()):
    """V = ½(ρ² + α² + k3 β²)."""
    rho, alpha, beta = polar_coordinates(x, y, theta, x_v, y_v, theta_v)
    return 0.5 * (rho * rho + alpha * alpha + gains.k3 * beta * beta)
