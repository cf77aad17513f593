"""Polar-coordinate posture stabilizer (Aicardi et al. 1995; paper §4.1, SPEC §3).

With Δx = x_v − x, Δy = y_v − y, ρ = ‖(Δx, Δy)‖ and the line of sight ψ = atan2(Δy, Δx):

* heading error     α = wrap(ψ − θ)     (the paper's δ)
* goal-frame angle  β = wrap(ψ − θ_v)   (the paper's γ)
* v = k1 ρ cos α,   ω = k2 α + k1 (sin α cos α / α)(α + k3 β)

which makes V = ½(ρ² + α² + k3 β²) decrease as V̇ = −k1 ρ² cos²α − k2 α² ≤ 0. The paper
prints the law with its two angle names swapped; this is the law its proof is about.

Terminal behaviour: for ρ < ``rho_stop`` the angles α and β are undefined (ρ = 0) or
dominated by noise, and α jumps by π if the robot passes the set-point. There the
robot stops translating and turns in place to θ_v: v = 0, ω = k2 · wrap(θ_v − θ). Note
that θ_v − θ = α − β is well defined for every ρ, so the heading still converges and
the commanded ω is bounded by k2·π; ρ stays below ``rho_stop`` because v = 0.

The law is not saturated here: the plant (or the governor) enforces the limits, and
the referee counts commands beyond them.
"""

import dataclasses as dc
import math

import numpy as np
from pydrake.systems.framework import LeafSystem


@dc.dataclass(frozen=True)
class StabilizerGains:
    """Gains of the law (paper §5: k1 = 0.8, k2 = 2.5, k3 = 3) and the terminal radius (m)."""

    k1: float = 0.8
    k2: float = 2.5
    k3: float = 3.0
    rho_stop: float = 0.02


def wrap_angle(angle: float) -> float:
    """The angle in (−π, π]."""
    wrapped = math.remainder(angle, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


def polar_coordinates(x, y, theta, x_v, y_v, theta_v):
    """(ρ, α, β) of the pose (x, y, θ) relative to the set-point (x_v, y_v, θ_v)."""
    dx, dy = x_v - x, y_v - y
    psi = math.atan2(dy, dx)
    return math.hypot(dx, dy), wrap_angle(psi - theta), wrap_angle(psi - theta_v)


def polar_control(x, y, theta, x_v, y_v, theta_v, gains=StabilizerGains()):
    """The commanded (v, ω) (m/s, rad/s) of the law, floats in and out (fast scalar code:
    the governor's prediction calls it at every step)."""
    rho, alpha, beta = polar_coordinates(x, y, theta, x_v, y_v, theta_v)
    if rho < gains.rho_stop:
        return 0.0, gains.k2 * wrap_angle(theta_v - theta)
    cos_alpha = math.cos(alpha)
    sinc_alpha = math.sin(alpha) / alpha if abs(alpha) > 1e-8 else 1.0 - alpha * alpha / 6.0
    v = gains.k1 * rho * cos_alpha
    omega = gains.k2 * alpha + gains.k1 * sinc_alpha * cos_alpha * (alpha + gains.k3 * beta)
    return v, omega


def lyapunov(x, y, theta, x_v, y_v, theta_v, gains=StabilizerGains()):
    """V = ½(ρ² + α² + k3 β²)."""
    rho, alpha, beta = polar_coordinates(x, y, theta, x_v, y_v, theta_v)
    return 0.5 * (rho * rho + alpha * alpha + gains.k3 * beta * beta)


class PolarStabilizer(LeafSystem):
    """Drives the robot's pose to the applied reference q_v.

    Inputs ``pose`` q = [x, y, θ] and ``reference`` q_v = [x_v, y_v, θ_v] (world frame,
    m and rad). Output ``command`` u = [v, ω] (m/s, rad/s), unsaturated; a direct
    feedthrough of both inputs with no state.
    """

    def __init__(self, gains: StabilizerGains = StabilizerGains()):
        super().__init__()
        self.gains = gains
        self.DeclareVectorInputPort("pose", 3)
        self.DeclareVectorInputPort("reference", 3)
        self.DeclareVectorOutputPort("command", 2, self._calc_command)

    def _calc_command(self, context, output):
        q = self.get_input_port(0).Eval(context)
        q_v = self.get_input_port(1).Eval(context)
        output.SetFromVector(np.array(polar_control(*q, *q_v, self.gains)))
