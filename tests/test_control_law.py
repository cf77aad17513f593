"""One law, one home: the governor's prediction steps with the stabilizer's law."""

import math

import numpy as np
import pytest

from drake_nav.control import StabilizerGains, clip, polar_control
from drake_nav.geometry import ObstacleSet
from drake_nav.governor.parameters import GovernorParameters
from drake_nav.governor.safety_margin import SafetyMargin
from drake_nav.scenario import load_robot_model

HUSKY = load_robot_model("husky_a200")


@pytest.mark.parametrize("seed", range(20))
def test_the_predictions_first_step_is_the_stabilizers_command(seed):
    """From random poses and references, inside and outside the terminal zone, the
    prediction's first midpoint step is the unicycle driven by polar_control."""
    rng = np.random.default_rng(seed)
    gains = StabilizerGains(rho_stop=0.05)
    params = GovernorParameters()
    safety = SafetyMargin(HUSKY, (-50, -50), (50, 50), params, gains)
    q = np.r_[rng.uniform(-2, 2, 2), rng.uniform(-math.pi, math.pi)]
    reach = rng.choice([0.03, 1.5])  # in the terminal zone, or outside it
    angle = rng.uniform(-math.pi, math.pi)
    q_v = (q[0] + reach * math.cos(angle), q[1] + reach * math.sin(angle),
           rng.uniform(-math.pi, math.pi))
    prediction = safety.predict(q, q_v, ObstacleSet([]))
    v, w = polar_control(*q, *q_v, gains)
    dt = params.step
    expected = q[:2] + v * dt * np.array([math.cos(q[2] + 0.5 * w * dt),
                                          math.sin(q[2] + 0.5 * w * dt)])
    np.testing.assert_allclose(prediction.positions[1], expected, atol=1e-12)
    assert prediction.max_abs_v >= abs(v) - 1e-12


@pytest.mark.parametrize("value, expected", [
    (0.3, 0.3), (-0.0, -0.0), (1.0, 1.0), (-1.0, -1.0), (1.5, 1.0), (-7.0, -1.0),
    (np.float64(0.2), 0.2), (math.nan, 0.0), (math.inf, 0.0), (-math.inf, 0.0)])
def test_clip_saturates_and_zeroes_a_broken_value(value, expected):
    """Within ±limit the value itself (its type and the sign of a zero kept), beyond
    it the limit, a NaN or infinite value 0."""
    clipped = clip(value, 1.0)
    assert clipped == expected and type(clipped) is type(value)
    assert math.copysign(1.0, clipped) == math.copysign(1.0, expected)
