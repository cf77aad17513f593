"""The trajectory-based dynamic safety margin (paper eqs. 24–33, docs/design.md).

From the current state estimate q, the pre-stabilized closed loop — the unicycle
(7) driven by the polar stabilizer (:func:`~drake_nav.systems.polar_stabilizer.polar_control`,
its terminal-zone law included) towards a *held* reference q_v — is predicted over
the horizon T at step Δt. Each constraint gives a margin, the smallest distance of
the prediction to its boundary:

* position Δp (m): the bounds tightened towards the interior by δ_p × half their
  range (the paper's (1 ± δ)·bound loosens a negative lower bound);
* input Δu: |v| ≤ (1 − δ_u) v_max (m/s) and |ω| ≤ (1 − δ_u) ω_max (rad/s), the
  same rule; the margin is the smaller of the two, each in its own unit;
* obstacles Δo (m): the signed distance from the robot's disk (circumscribed
  radius) to the exact obstacle — cylinder or polygon alike — minus the safety
  margin δ.

The position and obstacle margins shrink by ``std_factor`` standard deviations of
the estimate's position, so a poor estimate makes the robot slower, not unsafe, and
by ``model_margin``, the robustness margin for a base whose velocity lags the
command (the realistic plant, the real Husky): the prediction assumes v = u. With a
first-order lag τ the velocity error e = u − v obeys ė = u̇ − e/τ, so |e| ≤ τ J for
commands changing at most at J (m/s²; the polar law's u = k1 ρ cos α changes at
|u̇| ≤ k1 |ρ̇| ≤ k1 · 2 v_lim while q_v moves at most at v_lim, and the acceleration
limit is not reached while τ J ≤ τ a_max), and the position drifts from the
prediction by ∫ e dt ≤ 2 τ |e|_max ≤ 2 τ² k1 · 2 v_lim: 2.9 cm for the Husky
(τ = 0.1 s, v_lim = 0.9 m/s), within its ``model_margin`` of 0.03 m. The governor
also re-predicts every period from the estimate of the lagged motion, so the drift
never accumulates over more than one prediction. The same lag makes the heading trail
the prediction by up to ~τ |ω|, and the polar law's ω grows with the heading error
(∂ω/∂α ≈ k2 + k1), and near the set-point the polar law's ω grows as 1/ρ with the
estimate's jumps: ``omega_model_margin`` (rad/s, 0 by default) tightens the polar law's
ω limit further for such a base (measured on the Monte Carlo sites with the fast
profile, which uses the whole ω margin: the lagged base commanded up to 0.35 rad/s
above the predicted ω; docs/speed.md). The terminal law's ω = k2 wrap(θ_v − θ) does
not depend on the position, so a robot turning in place is checked against
(1 − δ_u) ω_max alone: the prediction keeps the largest |ω| of each law apart
(within the boundary band below, both count, each against its own limit).
With ``velocity_lag`` τ > 0 (the fast profile, docs/speed.md) the predicted base
follows the command through that first-order lag and the robot model's acceleration
limits, starting from the governor's own estimate of the base's velocity (its
commands through the same model, ``GovernorState.velocity``); the input margin is
still measured on the *commands*. The terminal radius then grows by τ |v| (the base
coasts that far beyond where the command takes it). τ = 0 (the default) is the
kinematic prediction above, exactly.
Δ_T = max(0, min(κ_p Δp, κ_u Δu, κ_o Δo)). Margins above ``margin_cap`` are
reported as the cap; obstacles whose bounding box is farther than that from the
prediction are not looked at.

Why "Δ_T > 0" means safe for all future time (the terminal check). Outside the
stabilizer's terminal zone (ρ ≥ ρ_stop) and without input saturation,
V = ½(ρ² + α² + k3 β²) never increases (docs/design.md); inside it, ρ never increases and
|θ_v − θ| decays (``polar_stabilizer``: the zone is a terminal set), and the
prediction keeps the inputs inside the tightened limits, below the plant's. So after
the horizon, ρ(t) ≤ R_T = √(2 V(T)): the robot stays in the disk of radius R_T around
p_v, |v| ≤ k1 R_T, and |ω| ≤ c_ω R_T with c_ω = √((k1 + k2)² + k1² k3) outside the
zone (Cauchy–Schwarz on |ω| ≤ (k1 + k2)|α| + k1 k3 |β|), |ω| = k2 |α − β| ≤
k2 (1 + 1/√k3) R_T inside it (|α| ≤ R_T, |β| ≤ R_T/√k3 when it is entered). The
margins include that disk and those inputs, so every margin positive over [0, T]
*and* at the terminal set means every constraint holds for all t ≥ 0 while q_v is
held. If the prediction enters the terminal zone, it follows the zone's own law
(v = k1 (p_v − p)·h, ω = k2 wrap(θ_v − θ)) to the horizon's end or to rest: the robot
stays in the disk of the current ρ around p_v with |v| ≤ k1 ρ and |ω| ≤ k2 |θ_v − θ|
for good, and that ρ is the final one, not the zone's radius at entry (in BARN's gaps
the 2 cm of the entry radius would eat the whole clearance). T = 4 s is 3.2 time constants of ρ
(k1 = 0.8 /s) and 10 of the heading (k2 = 2.5 /s): from the largest lag the input
margin allows (k1 ρ ≤ 0.9 m/s, ρ ≤ 1.1 m) R_T is a few centimetres, so the terminal
check costs little. Δt = 0.05 s keeps the fastest closed-loop mode
(k2 + k1(1 + k3) ≈ 5.7 /s) well resolved; the heading used for each step's
translation is the step's mid-point heading (exact for a constant-curvature
step), which keeps the prediction within millimetres of the continuous plant
(``tests/test_safety_margin.py``), far inside δ.

Near the terminal zone's boundary both laws count. The stabilizer switches law on
the *estimate's* ρ, and an estimate corrected by a new measurement (or a noisy one)
moves across ρ = ρ_stop between two predictions: a robot predicted just outside may
be commanded the terminal law's ω = k2 wrap(θ_v − θ), one predicted just inside the
polar law's ω (with α, β of a few centimetres' line of sight). So within
:meth:`SafetyMargin.boundary_band` of ρ_stop (``std_factor`` standard deviations of
the estimate plus one step of the zone's speed) the largest |ω| of *both* laws is the
one checked against the input margin. Without it, the Monte Carlo campaign
(``drake-nav bench montecarlo``: sparse noisy poses, lagged base) commanded |ω| up
to 2.16 rad/s > ω_max = 2 when the estimate crossed the boundary.

The command is not saturated anywhere before the plant (decision; docs/cli.md): the
referee counts the stabilizer's command *before* the plant's saturation, so that an
input the governor failed to keep within its limits is seen as a violation. A
saturation in the stabilizer would hide exactly that (and break the prediction's
model, which has none), so the guarantee must come from the prediction; the plant
(and the Husky's own driver) still saturate, as the last line of defence.

Obstacle distances are unsigned distances to boundaries, which equal the signed
ones wherever the margin is positive: consecutive predicted points are at most
v_max Δt apart, far less than the robot's radius, so a prediction cannot enter an
obstacle without passing a point whose clearance is negative.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from drake_nav import kernels
from drake_nav.errors import InputError
from drake_nav.geometry import ObstacleSet
from drake_nav.governor.parameters import GovernorParameters
from drake_nav.governor import prediction_kernel
from drake_nav.governor.prediction_kernel import predict_loop
from drake_nav.control import StabilizerGains, polar_law, terminal_law, wrap_angle

#: In the terminal zone the robot counts as at rest once its translation along its
#: heading is below this (m) and its heading error below REST_ANGLE (rad).
REST_DISTANCE = 1e-3
REST_ANGLE = 1e-2


@dc.dataclass(frozen=True)
class Margins:
    """Raw component margins: position (m), input (m/s or rad/s), obstacle (m)."""

    position: float
    input: float
    obstacle: float

    def dsm(self, params: GovernorParameters) -> float:
        """Δ_T = max(0, min(κ_p Δp, κ_u Δu, κ_o Δo))."""
        return max(0.0, min(params.kappa_p * self.position, params.kappa_u * self.input,
                            params.kappa_o * self.obstacle))

    def as_array(self) -> np.ndarray:
        return np.array([self.position, self.input, self.obstacle])


@dc.dataclass(frozen=True)
class Prediction:
    """A predicted closed-loop motion with q_v held: ``positions`` (K, 2) at
    t = 0, Δt, ..., the largest |v| and |ω| commanded along it, the terminal radius
    R_T (m: every later position is within R_T of p_v), the margins, whether it breaks
    the constraints themselves (the untightened bounds and limits, zero clearance)
    rather than only the margins, and ``terminal_inputs`` the bounds (m/s, rad/s) on
    |v| and |ω| for every later time."""

    positions: np.ndarray
    max_abs_v: float
    max_abs_omega: float
    terminal_radius: float
    margins: Margins
    violates_hard_limits: bool
    terminal_inputs: tuple = (0.0, 0.0)


class SafetyMargin:
    """Predicts the pre-stabilized loop and measures its margins.

    ``robot`` (:class:`~drake_nav.scenario.RobotModel`) gives the radius and input
    limits; ``bounds_min``, ``bounds_max`` the workspace [x, y] (m).
    """

    def __init__(self, robot, bounds_min, bounds_max,
                 params: GovernorParameters = GovernorParameters(),
                 gains: StabilizerGains = StabilizerGains()):
        self.params, self.gains = params, gains
        self.radius = float(robot.radius)
        self.v_max, self.omega_max = float(robot.v_max), float(robot.omega_max)
        # The base's velocity lag in the prediction (0: the kinematic model, eq. 7):
        # per step the velocity moves by the fraction ``lag_gain`` of the command's
        # difference, at most by the acceleration limits (robot model) times Δt.
        self.lag = float(params.velocity_lag)
        self.lag_gain = 1.0 - math.exp(-params.step / self.lag) if self.lag > 0 else 1.0
        self.dv_max = float(getattr(robot, "accel_max", math.inf)) * params.step
        self.dw_max = float(getattr(robot, "alpha_max", math.inf)) * params.step
        self.v_limit = (1.0 - params.delta_u) * self.v_max
        # The ω limit of the polar law is also tightened by the turn-rate margin for
        # the base's lag and the estimate's jumps; the terminal law's ω = k2 wrap(θ_v − θ)
        # does not depend on the position, so its limit is the tightened one alone.
        self.terminal_omega_limit = (1.0 - params.delta_u) * self.omega_max
        self.omega_limit = self.terminal_omega_limit - params.omega_model_margin
        if not self.omega_limit > 0:
            raise InputError(f"leaves no turn rate: (1 - delta_u) omega_max = "
                             f"{(1.0 - params.delta_u) * self.omega_max}",
                             field="omega_model_margin")
        lo, hi = np.asarray(bounds_min, float), np.asarray(bounds_max, float)
        half = 0.5 * (hi - lo)
        # The tightened bounds [x, y] (m), Python floats for the scalar margins.
        self.lower = tuple((lo + params.delta_p * half).tolist())
        self.upper = tuple((hi - params.delta_p * half).tolist())
        self.tightening = float(np.min(params.delta_p * half))
        self.steps = max(1, round(params.horizon / params.step))
        # |ω| ≤ omega_bound · R_T after the horizon: outside the terminal zone and in it.
        self.omega_bound = max(math.hypot(gains.k1 + gains.k2, gains.k1 * math.sqrt(gains.k3)),
                               gains.k2 * (1.0 + 1.0 / math.sqrt(gains.k3)))
        prediction_kernel.load()  # the compiled loops, if any, ready now
        kernels.load()
        kernels.load_governor()

    def predict(self, q, q_v, obstacles: ObstacleSet, position_std: float = 0.0,
                velocity=None) -> Prediction:
        """The prediction from the pose estimate ``q`` with ``q_v`` held (both
        [x, y, θ], world frame). ``velocity``: the base's current (v, ω) for a lagged
        prediction (``velocity_lag`` > 0; None: at the first command)."""
        points, max_v, max_w, max_wt, radius, terminal, margins = self._measured(
            q, q_v, obstacles, position_std, velocity)
        p = self.params
        hard = (max(max_v, terminal[0]) > self.v_max
                or max(max_w, max_wt, terminal[1], terminal[2]) > self.omega_max
                or margins.position + self.tightening <= 0.0
                or margins.obstacle + p.obstacle_margin <= 0.0)
        return Prediction(points[:-1].copy(), max_v, max(max_w, max_wt), radius, margins,
                          hard, (terminal[0], max(terminal[1], terminal[2])))

    def margins(self, q, q_v, obstacles: ObstacleSet, position_std: float = 0.0,
                velocity=None) -> Margins:
        """The margins of :meth:`predict` (the same numbers), without building its
        :class:`Prediction` (the governor asks for the margins alone at every update)."""
        return self._measured(q, q_v, obstacles, position_std, velocity)[-1]

    def _measured(self, q, q_v, obstacles, position_std, velocity):
        """:meth:`_predicted`'s prediction (without its extremes) and its margins, the
        inputs' largest values along it and after it counted together."""
        points, max_v, max_w, max_wt, radius, terminal, extremes = self._predicted(
            q, q_v, self.boundary_band(position_std), velocity)
        margins = self._margins(points, max(max_v, terminal[0]), max(max_w, terminal[1]),
                                max(max_wt, terminal[2]), radius, q_v, obstacles,
                                position_std, extremes)
        return points, max_v, max_w, max_wt, radius, terminal, margins

    def own_margin(self, q, obstacles: ObstacleSet, position_std: float = 0.0) -> float:
        """The obstacle margin (m) of the robot's disk at the estimate ``q`` alone, as
        the prediction's first point counts it (at most ``margin_cap``); ``-inf`` when
        the estimate's centre is inside an obstacle."""
        cap = self.params.margin_cap
        reach = self._reach(position_std)
        point = np.array([[float(q[0]), float(q[1])]])
        near = obstacles.near(point[0], point[0], reach + cap) if len(obstacles) else []
        if not len(near):
            return cap
        inside = obstacles.containing_boxes(point[0])
        if len(inside) and obstacles.min_signed_distance(point[0], inside) <= 0.0:
            return -math.inf
        return min(cap, float(obstacles.min_boundary_distance(point, near)[0]) - reach)

    def _reach(self, std: float) -> float:
        """How far (m) a predicted centre must keep from an obstacle's boundary for a
        zero obstacle margin: the radius, δ, ``std_factor`` σ and the model margin."""
        p = self.params
        return self.radius + p.obstacle_margin + (p.std_factor * std + p.model_margin)

    def lagged(self, velocity, command, steps: float = 1.0):
        """The base's (v, ω) after ``steps`` prediction steps of ``command`` from
        ``velocity`` (the prediction's lag model; the command itself without lag)."""
        if self.lag <= 0:
            return (float(command[0]), float(command[1]))
        gain = 1.0 - (1.0 - self.lag_gain) ** steps
        dv = _clip(gain * (command[0] - velocity[0]), self.dv_max * steps)
        dw = _clip(gain * (command[1] - velocity[1]), self.dw_max * steps)
        return (velocity[0] + dv, velocity[1] + dw)

    def boundary_band(self, position_std: float = 0.0) -> float:
        """The half-width e (m) of the band around the terminal zone's boundary
        ρ = ρ_stop in which both of the stabilizer's laws count (see the module
        docstring): ``std_factor`` standard deviations of the estimate (a correction
        moves q̂ by less) plus one prediction step of the zone's speed k1 ρ_stop,
        at most ρ_stop / 2."""
        g = self.gains
        band = self.params.std_factor * position_std + g.k1 * g.rho_stop * self.params.step
        return min(0.5 * g.rho_stop, band)

    def _predicted(self, q, q_v, band=0.0, velocity=None, compiled=None):
        """:meth:`_simulate`'s prediction as (``points``, max |v|, max |ω| of the polar
        law, max |ω| of the terminal law, R_T, the terminal bounds (v, ω of the polar
        law, ω of the terminal law: one of the two is 0), (x_min, x_max, y_min, y_max)
        of the positions): ``points``
        (K + 1, 2) holds the K predicted positions and, last, p_v. With Numba (or
        ``compiled=True``) the compiled loop (:mod:`~drake_nav.governor.prediction_kernel`:
        the same numbers); without it (or ``compiled=False``) :meth:`_simulate`."""
        if compiled is None:
            compiled = predict_loop is not None
        xv, yv = float(q_v[0]), float(q_v[1])
        if not compiled:
            xs, ys, max_v, max_w, max_wt, radius, terminal = self._simulate(q, q_v, band,
                                                                            velocity)
            points = np.empty((len(xs) + 1, 2))
            points[:-1, 0], points[:-1, 1], points[-1] = xs, ys, (xv, yv)
            return (points, max_v, max_w, max_wt, radius, terminal,
                    (min(xs), max(xs), min(ys), max(ys)))
        buffer = np.empty((self.steps + 2, 2))
        has_velocity = self.lag > 0 and velocity is not None
        va, wa = (float(velocity[0]), float(velocity[1])) if has_velocity else (0.0, 0.0)
        g = self.gains
        (n, max_v, max_w, max_wt, radius, bound_v, bound_w, bound_wt,
         x_lo, x_hi, y_lo, y_hi) = predict_loop(
            float(q[0]), float(q[1]), float(q[2]), xv, yv, float(q_v[2]), self.steps,
            g.k1, g.k2, g.k3, g.rho_stop, band, self.params.step, self.lag, va, wa,
            has_velocity, self.lag_gain, self.dv_max, self.dw_max, self.omega_bound,
            REST_DISTANCE, REST_ANGLE, buffer)
        points = buffer[:n + 1]
        points[n, 0], points[n, 1] = xv, yv
        return (points, max_v, max_w, max_wt, radius, (bound_v, bound_w, bound_wt),
                (x_lo, x_hi, y_lo, y_hi))

    def _simulate(self, q, q_v, band=0.0, velocity=None):
        """Explicit steps of the closed loop in scalar ``math`` (numpy is slow on
        scalars); the law is the stabilizer's own (:mod:`drake_nav.control.polar`). Returns the
        predicted
        x and y, the largest |v| along them, the largest |ω| of the polar law and of the
        terminal law (within ``band`` of the terminal zone's boundary, of both), the
        terminal radius R_T (m) and the bounds (v, ω of the polar law, ω of the
        terminal law) on the inputs after the prediction."""
        k1, k2, k3, rho_stop = self.gains.k1, self.gains.k2, self.gains.k3, self.gains.rho_stop
        dt = self.params.step
        x, y, th = float(q[0]), float(q[1]), float(q[2])
        xv, yv, tv = float(q_v[0]), float(q_v[1]), float(q_v[2])
        xs, ys = [x], [y]
        max_v = max_w = max_wt = 0.0
        lag = self.lag > 0
        va, wa = velocity if (lag and velocity is not None) else (None, None)
        gain, dv_max, dw_max = self.lag_gain, self.dv_max, self.dw_max
        # The loop runs ~60 000 times per simulated minute: local names, and the
        # builtins abs/min/max as the same comparisons written out (the same numbers).
        hypot, atan2, cos, sin = math.hypot, math.atan2, math.cos, math.sin
        for k in range(self.steps):
            dx, dy = xv - x, yv - y
            rho = hypot(dx, dy)
            if rho < rho_stop:
                # The terminal zone, a terminal set: ρ, |v| ≤ k1 ρ and |ω| = k2 |θ_v − θ|
                # never grow again. Its motion is followed to the horizon's end (or to
                # rest), so that the terminal disk is the final ρ, not the ρ of entry.
                return self._terminal(xs, ys, max_v, max_w, max_wt, x, y, th, xv, yv, tv,
                                      self.steps - k, rho_stop - band, va, wa)
            psi = atan2(dy, dx)
            v, w = polar_law(rho, wrap_angle(psi - th), wrap_angle(psi - tv), k1, k2, k3)
            magnitude = v if v >= 0.0 else -v
            if magnitude > max_v:
                max_v = magnitude
            magnitude = w if w >= 0.0 else -w
            if magnitude > max_w:
                max_w = magnitude
            if rho < rho_stop + band:  # an estimate a little nearer is in the zone
                max_wt = max(max_wt, k2 * abs(wrap_angle(tv - th)))
            if lag:  # the base's velocity follows the command with its lag
                if va is None:
                    va, wa = v, w
                # va += min(dv_max, max(-dv_max, gain (v − va))), and the same for ω
                dv, dw = gain * (v - va), gain * (w - wa)
                dv = dv if dv > -dv_max else -dv_max
                dw = dw if dw > -dw_max else -dw_max
                va += dv if dv < dv_max else dv_max
                wa += dw if dw < dw_max else dw_max
                v, w = va, wa
            heading = th + 0.5 * w * dt
            x += v * dt * cos(heading)
            y += v * dt * sin(heading)
            th += w * dt
            xs.append(x)
            ys.append(y)
        _, a, b = _polar(x, y, th, xv, yv, tv)
        radius = math.sqrt(math.hypot(xv - x, yv - y) ** 2 + a * a + k3 * b * b)
        if lag:  # the base coasts about τ |v| beyond where the command takes it
            radius += self.lag * abs(va)
        return xs, ys, max_v, max_w, max_wt, radius, (
            k1 * radius, self.omega_bound * radius, 0.0)

    def _terminal(self, xs, ys, max_v, max_w, max_wt, x, y, th, xv, yv, tv, steps, inner,
                  va=None, wa=None):
        """The rest of the prediction in the terminal zone: v = k1 (p_v − p)·h, ω =
        k2 wrap(θ_v − θ) (the stabilizer's law there), for at most ``steps`` steps;
        it stops early once the robot is at rest (its translation along the heading
        and its heading error negligible: ρ can then only shrink, and the remaining
        motion stays in the disk of the current ρ around p_v). While ρ ≥ ``inner``
        (m), the polar law's ω counts too: an estimate a little farther is outside
        the zone."""
        k1, k2, k3, dt = self.gains.k1, self.gains.k2, self.gains.k3, self.params.step
        lag = self.lag > 0
        gain, dv_max, dw_max = self.lag_gain, self.dv_max, self.dw_max
        for _ in range(steps):
            v, w = terminal_law(x, y, th, xv, yv, tv, k1, k2)
            if inner <= math.hypot(xv - x, yv - y):
                max_w = max(max_w, abs(polar_law(*_polar(x, y, th, xv, yv, tv), k1, k2, k3)[1]))
            if abs(v) < k1 * REST_DISTANCE and abs(w) < k2 * REST_ANGLE and (
                    not lag or va is None or (abs(va) < REST_DISTANCE and abs(wa) < REST_ANGLE)):
                break
            max_v, max_wt = max(max_v, abs(v)), max(max_wt, abs(w))
            if lag:
                if va is None:
                    va, wa = v, w
                va += min(dv_max, max(-dv_max, gain * (v - va)))
                wa += min(dw_max, max(-dw_max, gain * (w - wa)))
                v, w = va, wa
            heading = th + 0.5 * w * dt
            x += v * dt * math.cos(heading)
            y += v * dt * math.sin(heading)
            th += w * dt
            xs.append(x)
            ys.append(y)
        rho = math.hypot(xv - x, yv - y)
        if lag and va is not None:
            rho += self.lag * abs(va)
        return xs, ys, max_v, max_w, max_wt, rho, (k1 * rho, 0.0,
                                                    k2 * abs(wrap_angle(tv - th)))

    def _margins(self, points, max_v, max_w, max_wt, radius, q_v, obstacles, std,
                 extremes) -> Margins:
        p = self.params
        extra = p.std_factor * std + p.model_margin
        cap = p.margin_cap
        xv, yv = float(q_v[0]), float(q_v[1])
        # Inputs, along the prediction and after it: ω of each law against its limit.
        input_margin = min(self.v_limit - max_v, self.omega_limit - max_w,
                           self.terminal_omega_limit - max_wt)
        # Position: the prediction's extremes and the terminal disk.
        x_min, x_max, y_min, y_max = extremes
        x_lo, x_hi = min(x_min, xv - radius), max(x_max, xv + radius)
        y_lo, y_hi = min(y_min, yv - radius), max(y_max, yv + radius)
        position_margin = min(x_lo - self.lower[0], self.upper[0] - x_hi,
                              y_lo - self.lower[1], self.upper[1] - y_hi) - extra
        # Obstacles: every predicted point, and the terminal disk around p_v (the last
        # of ``points``).
        reach = self._reach(std)
        near = obstacles.near([x_lo, y_lo], [x_hi, y_hi], reach + cap) if len(obstacles) else []
        obstacle_margin = cap
        if len(near):
            distance = obstacles.min_boundary_distance(points, near)
            distance[-1] -= radius
            obstacle_margin = min(cap, float(distance.min()) - reach)
            # The current position is checked with the sign: a robot (estimate)
            # inside an obstacle has no positive margin.
            inside = obstacles.containing_boxes(points[0])
            if len(inside):
                own = obstacles.min_signed_distance(points[0], inside)
                obstacle_margin = min(obstacle_margin, own - reach)
        return Margins(min(cap, position_margin), min(cap, input_margin), obstacle_margin)


def _clip(value, limit):
    return min(limit, max(-limit, value))


def _polar(x, y, th, xv, yv, tv):
    dx, dy = xv - x, yv - y
    psi = math.atan2(dy, dx)
    return math.hypot(dx, dy), wrap_angle(psi - th), wrap_angle(psi - tv)
