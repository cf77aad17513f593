"""The trajectory-based safety margin: hand-computed margins per component, the
terminal check, and the prediction against the continuous plant in Drake."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_nav.control import polar_control
from drake_nav.geometry import ObstacleSet
from drake_nav.governor import GovernorParameters, SafetyMargin
from drake_nav.scenario import Cylinder, Obstacle, load_robot_model
from drake_nav.systems import PolarStabilizer, StabilizerGains, UnicyclePlant

HUSKY = load_robot_model("husky_a200")
PARAMS = GovernorParameters()


def _margin(obstacles=(), bounds=((-10, -10), (10, 10))):
    return SafetyMargin(HUSKY, *bounds, PARAMS), ObstacleSet(list(obstacles))


def test_at_rest_every_margin_is_hand_computed():
    """Robot at rest on its reference: the prediction is a single point."""
    pillar = Obstacle(cylinder=Cylinder([3.0, 0.0], 0.5))
    safety, obstacles = _margin([pillar])
    prediction = safety.predict([1.0, 2.0, 0.3], [1.0, 2.0, 0.3], obstacles)
    m = prediction.margins
    # Bounds tightened by 0.1 x 10 m: [-9, 9]; nearest bound y = 9 is 7 m away (capped).
    assert m.position == PARAMS.margin_cap
    # Inputs: nothing commanded, margin = (1 - 0.1) v_max = 0.9 (the v margin is smaller).
    assert m.input == pytest.approx(0.9)
    # Obstacle: |(1,2) - (3,0)| - 0.5 - radius 0.6 - delta 0.05.
    assert m.obstacle == pytest.approx(math.hypot(2, 2) - 0.5 - 0.6 - 0.05)
    assert prediction.terminal_radius == 0.0
    assert m.dsm(PARAMS) == pytest.approx(min(1.5 * 2.0, 0.9, m.obstacle))


def test_position_margin_uses_half_range_not_the_bound_itself():
    """Bounds [0, 4] x [-2, 2]: tightened by 0.1 x 2 m and 0.1 x 2 m to [0.2, 3.8]
    x [-1.8, 1.8] (the paper's (1 + δ) 0 = 0 would not tighten x_min at all)."""
    safety, obstacles = _margin(bounds=((0, -2), (4, 2)))
    m = safety.margins([0.5, 0.0, 0.0], [0.5, 0.0, 0.0], obstacles)
    assert m.position == pytest.approx(0.5 - 0.2)


def test_input_margin_of_a_straight_drive():
    """Reference 1 m straight ahead: v = k1 ρ = 0.8 at t = 0 is the largest, ω = 0."""
    safety, obstacles = _margin()
    prediction = safety.predict([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], obstacles)
    assert prediction.max_abs_v == pytest.approx(0.8)
    assert prediction.max_abs_omega == pytest.approx(0.0, abs=1e-12)
    # Each step shrinks ρ by k1 Δt: ρ(T) = (1 - 0.8 * 0.05)^80 (α = β = 0 stay 0).
    assert prediction.terminal_radius == pytest.approx((1 - 0.8 * 0.05) ** 80)
    assert prediction.margins.input == pytest.approx(0.9 - 0.8)
    # Straight motion along +x: the x positions decay towards 1 m, never beyond.
    assert np.all(np.diff(prediction.positions[:, 0]) > 0) and prediction.positions[-1, 0] < 1


def test_obstacle_margin_of_a_straight_drive_towards_a_wall():
    """Driving at a polygon face: the closest predicted point is the terminal disk
    around p_v (x = 1 m), whose face is at x = 2.0: 1.0 - R_T - 0.6 - 0.05."""
    wall = Obstacle(polygon=[[2.0, -1.0], [3.0, -1.0], [3.0, 1.0], [2.0, 1.0]])
    safety, obstacles = _margin([wall])
    prediction = safety.predict([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], obstacles)
    expected = 1.0 - prediction.terminal_radius - 0.6 - 0.05
    assert prediction.margins.obstacle == pytest.approx(expected, abs=1e-9)


def test_position_std_shrinks_obstacle_and_position_margins():
    pillar = Obstacle(cylinder=Cylinder([3.0, 0.0], 0.5))
    safety, obstacles = _margin([pillar])
    exact = safety.margins([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], obstacles)
    blurred = safety.margins([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], obstacles, position_std=0.1)
    assert blurred.obstacle == pytest.approx(exact.obstacle - 3 * 0.1)
    assert blurred.input == exact.input


def test_a_reference_behind_the_robot_is_refused():
    """q_v 1 m behind: the polar law commands |ω| far beyond the limit."""
    safety, obstacles = _margin()
    prediction = safety.predict([0.0, 0.0, 0.0], [-1.0, 0.0, 0.0], obstacles)
    assert prediction.max_abs_omega > 2.0 and prediction.violates_hard_limits
    assert prediction.margins.dsm(PARAMS) == 0.0


def test_terminal_check_catches_what_the_horizon_misses():
    """A reference far ahead: the motion has not settled in T, so the terminal disk
    (radius √(2V(T))) and its input bound count."""
    params = GovernorParameters(horizon=0.5)
    safety = SafetyMargin(HUSKY, (-10, -10), (10, 10), params)
    prediction = safety.predict([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], ObstacleSet([]))
    radius = prediction.terminal_radius
    assert radius == pytest.approx((1 - 0.8 * 0.05) ** 10)
    # |ω| after T is bounded by max(√((k1 + k2)² + k1² k3), k2 (1 + 1/√k3)) R_T (the
    # polar law, the terminal zone's turn): 3.94 R_T, the binding input bound.
    bound = max(math.hypot(3.3, 0.8 * math.sqrt(3)), 2.5 * (1 + 1 / math.sqrt(3)))
    assert bound == pytest.approx(3.943, abs=1e-3)
    assert prediction.margins.input == pytest.approx(1.8 - bound * radius)
    assert prediction.terminal_inputs == pytest.approx((0.8 * radius, bound * radius))


def test_the_prediction_follows_the_terminal_zone_to_rest_within_its_bounds():
    """Robot 5 cm behind p_v, 0.3 rad off θ_v, terminal zone of 10 cm: the prediction
    follows the zone's law (translation along the heading, turn to θ_v) to rest; the
    inputs never exceed the zone's entry bounds |v| ≤ k1 ρ, |ω| ≤ k2 |θ_v − θ|, and the
    terminal disk is the final ρ, smaller than the 5 cm of entry."""
    gains = StabilizerGains.for_sensor(0.02)
    assert gains.rho_stop == pytest.approx(0.1)
    safety = SafetyMargin(HUSKY, (-10, -10), (10, 10), PARAMS, gains)
    prediction = safety.predict([0.0, 0.0, 0.3], [0.05, 0.0, 0.0], ObstacleSet([]))
    assert len(prediction.positions) > 1
    assert prediction.terminal_radius < 0.02
    distances = np.hypot(prediction.positions[:, 0] - 0.05, prediction.positions[:, 1])
    assert np.all(np.diff(distances) <= 1e-12)  # ρ never grows in the zone
    assert prediction.max_abs_v <= 0.8 * 0.05 + 1e-12
    assert prediction.max_abs_omega <= 2.5 * 0.3 + 1e-12
    assert prediction.margins.input >= min(0.9 - 0.04, 1.8 - 0.75) - 1e-12


@pytest.mark.parametrize("q0, q_v", [([0, 0, 0], [1.0, 0.5, 0.3]), ([0, 0, 1.0], [0.8, 0.2, -0.5]),
                                     ([0, 0, 0.2], [0.6, 0.1, 0.1])])
def test_prediction_matches_the_continuous_plant(q0, q_v):
    """The discrete prediction and Drake's integration of the same closed loop agree
    to a few millimetres, far inside the 5 cm safety margin."""
    safety, obstacles = _margin()
    prediction = safety.predict(q0, q_v, obstacles)
    assert not prediction.violates_hard_limits
    builder = DiagramBuilder()
    plant = builder.AddSystem(UnicyclePlant(HUSKY, initial_pose=q0))
    stabilizer = builder.AddSystem(PolarStabilizer())
    reference = builder.AddSystem(ConstantVectorSource(q_v))
    builder.Connect(plant.GetOutputPort("pose"), stabilizer.GetInputPort("pose"))
    builder.Connect(reference.get_output_port(), stabilizer.GetInputPort("reference"))
    builder.Connect(stabilizer.GetOutputPort("command"), plant.GetInputPort("command"))
    log = LogVectorOutput(plant.GetOutputPort("pose"), builder, PARAMS.step)
    simulator = Simulator(builder.Build())
    simulator.get_mutable_integrator().set_maximum_step_size(0.005)
    simulator.AdvanceTo(PARAMS.horizon)
    truth = log.FindLog(simulator.get_context()).data()[:2].T
    n = min(len(truth), len(prediction.positions))
    assert np.max(np.linalg.norm(truth[:n] - prediction.positions[:n], axis=1)) < 0.01


def test_near_the_terminal_zones_boundary_both_laws_omega_count():
    """Robot 0.95 ρ_stop from p_v, facing θ_v, its line of sight 0.5 rad off: the
    terminal law commands ω = 0, but an estimate a few centimetres farther (outside
    the zone) commands the polar law's ω ≈ 2.6 rad/s. With a noisy estimate (the band
    covers 0.95 ρ_stop) the prediction counts it; with a perfect one it does not."""

    robot = load_robot_model("husky_a200")
    gains = StabilizerGains(rho_stop=0.1)
    safety = SafetyMargin(robot, (-10, -10), (10, 10), gains=gains)
    rho, alpha = 0.095, 0.5
    q = (-rho * math.cos(alpha), -rho * math.sin(alpha), 0.0)  # p_v at the origin
    q_v = (0.0, 0.0, 0.0)
    outside = (-0.11 * math.cos(alpha), -0.11 * math.sin(alpha), 0.0)
    polar_omega = abs(polar_control(*outside, *q_v, gains)[1])
    assert polar_omega > robot.omega_max
    assert safety.boundary_band(0.0) < 0.005 < safety.boundary_band(0.02)
    perfect = safety.predict(q, q_v, ObstacleSet([]), position_std=0.0)
    noisy = safety.predict(q, q_v, ObstacleSet([]), position_std=0.02)
    assert perfect.max_abs_omega < 0.1
    assert noisy.max_abs_omega > 0.9 * polar_omega
    assert noisy.margins.input < 0 < perfect.margins.input


@pytest.mark.parametrize("compiled", [True, False])
def test_the_omega_model_margin_tightens_the_polar_law_alone(compiled):
    """``omega_model_margin`` covers the polar law's sensitivity to the position (its
    ω grows as 1/ρ near the set-point); the terminal law's ω = k2 wrap(θ_v − θ) does
    not depend on the position, so a robot turning in place is checked against
    (1 − δ_u) ω_max alone. With a margin of 0.4 rad/s: limits 1.4 and 1.8 rad/s."""
    if compiled:
        pytest.importorskip("numba")
    params = GovernorParameters(omega_model_margin=0.4)
    gains = StabilizerGains(k1=1.5, k2=2.5, k3=1.0, rho_stop=0.05)
    safety = SafetyMargin(HUSKY, (-10, -10), (10, 10), params, gains)
    original = SafetyMargin._predicted
    try:
        SafetyMargin._predicted = lambda self, *a: original(self, *a, compiled=compiled)
        # In place, θ_v 0.68 rad ahead: ω = 2.5 × 0.68 = 1.7 rad/s, the largest.
        in_place = safety.predict([0.0, 0.0, 0.0], [0.0, 0.0, 0.68], ObstacleSet([]))
        assert in_place.max_abs_omega == pytest.approx(2.5 * 0.68)
        assert in_place.margins.input == pytest.approx(1.8 - 2.5 * 0.68)
        # The same robot with p_v 0.5 m away, 0.45 rad to its side: the polar law's ω.
        beside = (0.5 * math.cos(0.45), 0.5 * math.sin(0.45), 0.45)
        polar = safety.predict([0.0, 0.0, 0.0], beside, ObstacleSet([]))
        polar_omega = abs(polar_control(0.0, 0.0, 0.0, *beside, gains)[1])
        assert polar.max_abs_omega == pytest.approx(polar_omega) and 1.4 < polar_omega < 1.8
        assert polar.margins.input == pytest.approx(1.4 - polar_omega)
        assert polar.margins.input < 0 < in_place.margins.input
        # Past (1 − δ_u) ω_max in place: refused too.
        fast_turn = safety.predict([0.0, 0.0, 0.0], [0.0, 0.0, 0.8], ObstacleSet([]))
        assert fast_turn.margins.input == pytest.approx(1.8 - 2.5 * 0.8)
    finally:
        SafetyMargin._predicted = original


def _compare_compiled_and_python(safety, rng, count, near):
    """The compiled prediction (Numba) against the Python loop, the reference: every
    output within 1e-12 (and counts how many are bit-identical)."""
    identical = 0
    for _ in range(count):
        q = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-math.pi, math.pi)])
        if near:  # within a few terminal radii: enters (or starts in) the zone
            reach = rng.choice([0.5, 2.0, 6.0]) * safety.gains.rho_stop
            q_v = q + [rng.uniform(-reach, reach), rng.uniform(-reach, reach),
                       rng.uniform(-1.0, 1.0)]
        else:
            q_v = q + [rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-4.0, 4.0)]
        velocity = [None, (rng.uniform(-1, 1), rng.uniform(-2, 2)), (0.0, 0.0)][
            rng.integers(3)]
        band = safety.boundary_band(rng.choice([0.0, 0.005, 0.05]))
        fast = safety._predicted(q, q_v, band, velocity, compiled=True)
        slow = safety._predicted(q, q_v, band, velocity, compiled=False)
        assert fast[0].shape == slow[0].shape
        np.testing.assert_allclose(fast[0], slow[0], rtol=0, atol=1e-12)
        flat_fast = np.array([*fast[1:5], *fast[5], *fast[6]])
        flat_slow = np.array([*slow[1:5], *slow[5], *slow[6]])
        np.testing.assert_allclose(flat_fast, flat_slow, rtol=0, atol=1e-12)
        identical += bool(np.array_equal(fast[0], slow[0])
                          and np.array_equal(flat_fast, flat_slow))
    return identical


@pytest.mark.parametrize("lag", [0.0, 0.1])
def test_the_compiled_prediction_is_the_python_loop(lag):
    """The Numba kernel (drake_nav.governor.prediction_kernel) gives the Python loop's
    numbers, lagged and not, in and out of the terminal zone, and the margins and
    prediction built on it too."""
    pytest.importorskip("numba")
    rng = np.random.default_rng(14 + int(lag * 10))
    params = GovernorParameters(velocity_lag=lag, horizon=2.0 if lag else 4.0)
    safety = SafetyMargin(HUSKY, (-10, -10), (10, 10), params,
                          StabilizerGains(k1=1.5, k3=1.0, rho_stop=0.05))
    count = 400
    identical = (_compare_compiled_and_python(safety, rng, count, near=False)
                 + _compare_compiled_and_python(safety, rng, count, near=True))
    # Bit for bit, as designed (the kernel's hypot and remainder are CPython's).
    assert identical == 2 * count
    pillar = Obstacle(cylinder=Cylinder([1.0, 0.5], 0.4))
    obstacles = ObstacleSet([pillar])
    q, q_v = [0.0, 0.0, 0.2], [2.0, 1.0, 1.0]
    compiled = safety.predict(q, q_v, obstacles, 0.01, (0.3, 0.1))
    original = SafetyMargin._predicted
    try:
        SafetyMargin._predicted = lambda self, *a: original(self, *a, compiled=False)
        reference = safety.predict(q, q_v, obstacles, 0.01, (0.3, 0.1))
    finally:
        SafetyMargin._predicted = original
    assert compiled.margins == reference.margins
    np.testing.assert_array_equal(compiled.positions, reference.positions)
    assert compiled.terminal_inputs == reference.terminal_inputs
