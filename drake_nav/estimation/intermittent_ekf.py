"""The intermittent EKF as a Drake system (paper Assumption 4; Sinopoli et al. 2004)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from drake_nav.estimation.ekf import (
    DEFAULT_GATE_PROBABILITY,
    Outcome,
    ProcessNoise,
    correct_floats,
    gate_threshold,
    position_std,
    predict_floats,
)
from drake_nav.control import wrap_angle

#: Initial uncertainty of the start pose: a robot placed by hand on a marked start,
#: known to 5 cm and 0.05 rad (standard deviations).
DEFAULT_INITIAL_STD = (0.05, 0.05, 0.05)


class IntermittentEkf(LeafSystem):
    """Estimates the pose q = [x, y, θ] from the applied velocities and intermittent pose
    measurements (the math: :mod:`drake_nav.estimation.ekf`).

    Every ``period`` s it predicts with the input ``velocity`` [v, ω] (m/s, rad/s), which
    is the velocity applied since its previous step. When ``pose_measurement``
    [x, y, θ, t_measured, valid] carries a new t_measured (greater than the last one
    seen), it first predicts to t_measured (or stays at its previous step's time if the
    sample is older), corrects there if valid = 1 (with the covariance R from
    ``pose_measurement_covariance``, 9 row-major), then predicts to the current time.
    Each new sample is counted once, as accepted, gated (an outlier, χ² gate) or
    invalid (valid = 0, NaN or infinite values); only accepted ones change the state.
    A non-finite velocity is ignored (the previous one is used).

    Outputs (all from the state, so no input feeds through, world frame):
    ``estimated_pose`` q̂ (θ in (−π, π]); ``estimated_velocity`` q̂̇ = [v cos θ̂, v sin θ̂, ω]
    (m/s, rad/s) from the last velocity used; ``covariance`` P (9, row-major);
    ``position_std`` [σ] (m), √ of the largest eigenvalue of P's xy block;
    ``measurement_counts`` [accepted, gated, invalid].

    Without measurements P grows with the process noise, so ``position_std`` tells the
    governor how far to widen its obstacle margin. The filter never re-initialises
    itself: an estimate that has diverged beyond the gate shows as a growing ``gated``
    count (the gate reopens only as P grows).
    """

    def __init__(
        self,
        initial_pose,
        period: float,
        *,
        initial_std=DEFAULT_INITIAL_STD,
        process_noise: ProcessNoise = ProcessNoise(),
        gate_probability: float = DEFAULT_GATE_PROBABILITY,
    ):
        super().__init__()
        self.period = float(period)
        self.process_noise = process_noise
        self.gate = gate_threshold(gate_probability)
        self._measurement_port = self.DeclareVectorInputPort("pose_measurement", 5)
        self._covariance_port = self.DeclareVectorInputPort("pose_measurement_covariance", 9)
        self._velocity_port = self.DeclareVectorInputPort("velocity", 2)
        q0 = np.array(initial_pose, dtype=float)
        q0[2] = wrap_angle(q0[2])
        P0 = np.diag(np.square(np.asarray(initial_std, dtype=float)))
        self._q = self.DeclareDiscreteState(BasicVector(q0))
        self._P = self.DeclareDiscreteState(BasicVector(P0.ravel()))
        self._u = self.DeclareDiscreteState(2)
        # [time of the filter's state, t_measured of the last sample seen] (s).
        self._clock = self.DeclareDiscreteState(BasicVector([0.0, -math.inf]))
        self._counts = self.DeclareDiscreteState(len(Outcome))
        self.DeclareInitializationDiscreteUpdateEvent(self._start_clock)
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._update)

        self.DeclareStateOutputPort("estimated_pose", self._q)
        self.DeclareVectorOutputPort(
            "estimated_velocity", 3, self._calc_velocity,
            prerequisites_of_calc={self.discrete_state_ticket(self._q),
                                   self.discrete_state_ticket(self._u)})
        self.DeclareStateOutputPort("covariance", self._P)
        self.DeclareVectorOutputPort(
            "position_std", 1,
            lambda context, output: output.SetAtIndex(0, position_std(self._get(context, self._P))),
            prerequisites_of_calc={self.discrete_state_ticket(self._P)})
        self.DeclareVectorOutputPort(
            "heading_std", 1,
            lambda context, output: output.SetAtIndex(
                0, math.sqrt(max(self._get(context, self._P)[8], 0.0))),
            prerequisites_of_calc={self.discrete_state_ticket(self._P)})
        self.DeclareStateOutputPort("measurement_counts", self._counts)

    def measurement_counts(self, context) -> dict[str, int]:
        """{"accepted": n, "gated": n, "invalid": n} so far."""
        counts = self._get(context, self._counts)
        return {outcome.name.lower(): int(counts[outcome]) for outcome in Outcome}

    def _get(self, context, index) -> np.ndarray:
        return context.get_discrete_state(index).CopyToVector()

    def _start_clock(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._clock).SetAtIndex(0, context.get_time())
        return EventStatus.Succeeded()

    def _update(self, context, discrete_state):
        # Python floats for the filter's scalar math (predict_floats, correct_floats);
        # discrete_state comes holding the current values (LeafSystem initialises it from
        # the context), so unchanged groups are not written.
        t, current = context.get_time(), context.get_discrete_state()
        q, p = current.value(self._q).tolist(), current.value(self._P).tolist()
        t_filter, t_seen = current.value(self._clock).tolist()
        u = self._velocity_port.Eval(context)
        v, omega = u.tolist()
        if math.isfinite(v) and math.isfinite(omega):
            discrete_state.set_value(self._u, u)
        else:
            v, omega = current.value(self._u).tolist()
        z = self._measurement_port.Eval(context).tolist()
        if z[3] > t_seen:  # a new sample (NaN never is)
            t_seen = z[3]
            t_correct = min(max(t_seen, t_filter), t)
            q, p = predict_floats(q, p, v, omega, t_correct - t_filter, self.process_noise)
            t_filter = t_correct
            outcome = Outcome.INVALID
            if z[4] == 1.0:
                r = self._covariance_port.Eval(context).tolist()
                q, p, outcome = correct_floats(q, p, z[:3], r, self.gate)
            discrete_state.get_mutable_value(self._counts)[outcome] += 1
        q, p = predict_floats(q, p, v, omega, t - t_filter, self.process_noise)
        discrete_state.set_value(self._q, np.array(q))
        discrete_state.set_value(self._P, np.array(p))
        discrete_state.set_value(self._clock, np.array([t, t_seen]))
        return EventStatus.Succeeded()

    def _calc_velocity(self, context, output):
        theta = context.get_discrete_state(self._q).GetAtIndex(2)
        v, omega = self._get(context, self._u)
        output.SetFromVector([v * math.cos(theta), v * math.sin(theta), omega])
