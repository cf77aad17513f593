"""The governor's invariance property (docs/design.md): from an admissible start, with
static obstacles, no constraint is violated at any sample, whatever the reference
does.

Thirty random scenes of cylinders and polygons, with adversarial goals (inside or
behind obstacles, outside the bounds), run by the governor's core against the true
plant integrated independently (RK4, ten substeps a period, every substep checked), not
against the governor's own prediction."""

import math

import numpy as np
import pytest
import shapely

from drake_nav.geometry import ObstacleSet
from drake_nav.governor import GovernorParameters, ReferenceGovernor
from drake_nav.scenario import Cylinder, Obstacle, load_robot_model
from drake_nav.control import StabilizerGains, polar_control

HUSKY = load_robot_model("husky_a200")
LO, HI = (-6.0, -6.0), (6.0, 6.0)
PERIOD, SUBSTEPS = 1 / 40, 10


def _scene(rng):
    obstacles = []
    for _ in range(rng.integers(3, 9)):
        center = rng.uniform(-4.5, 4.5, 2)
        if rng.random() < 0.4:
            obstacles.append(Obstacle(cylinder=Cylinder(center.tolist(), rng.uniform(0.2, 0.8))))
        else:
            angles = np.sort(rng.uniform(0, 2 * np.pi, rng.integers(3, 7)))
            radii = rng.uniform(0.3, 1.2, angles.size)
            vertices = center + np.c_[radii * np.cos(angles), radii * np.sin(angles)]
            polygon = shapely.Polygon(vertices)
            if polygon.is_valid and polygon.area > 0.05:
                obstacles.append(Obstacle(polygon=vertices.tolist()))
    obstacles = ObstacleSet(obstacles)
    while True:  # an admissible start: inside the tightened bounds, clear of obstacles
        start = rng.uniform(-4.5, 4.5, 2)
        if obstacles.clearance([start], HUSKY.radius)[0] > 0.1:
            break
    kind = rng.integers(3)
    if kind == 0:  # inside an obstacle
        goal = obstacles.obstacles[0].shape().representative_point().coords[0]
    elif kind == 1:  # outside the bounds
        goal = rng.uniform(6.5, 9.0, 2) * rng.choice([-1, 1], 2)
    else:  # anywhere, often behind an obstacle
        goal = rng.uniform(-5.5, 5.5, 2)
    return obstacles, [*start, rng.uniform(-math.pi, math.pi)], goal


def _step(q, q_v, error=np.zeros(3), gains=StabilizerGains()):
    """One governor period of the true plant, integrated independently of the
    governor's own prediction: RK4 in ``SUBSTEPS`` steps with the saturated polar law,
    acting on the estimate q + ``error``. Returns the pose, every substep's position
    and command."""
    def f(s):
        v, w = polar_control(*(s + error), *q_v, gains)
        v = min(max(v, -HUSKY.v_max), HUSKY.v_max)
        w = min(max(w, -HUSKY.omega_max), HUSKY.omega_max)
        return np.array([v * math.cos(s[2]), v * math.sin(s[2]), w])

    dt = PERIOD / SUBSTEPS
    commands, positions = [], []
    for _ in range(SUBSTEPS):
        commands.append(polar_control(*(q + error), *q_v, gains))
        k1 = f(q)
        k2 = f(q + 0.5 * dt * k1)
        k3 = f(q + 0.5 * dt * k2)
        k4 = f(q + dt * k3)
        q = q + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        positions.append(q[:2])
    return q, positions, commands


def assert_no_violation(obstacles, positions, commands):
    """The true motion keeps the robot's disk off every obstacle and inside the
    bounds, and every command within the input limits."""
    positions, commands = np.array(positions), np.array(commands)
    assert np.all(obstacles.clearance(positions, HUSKY.radius) > 0.0)
    assert np.all(np.abs(commands) <= HUSKY.input_limits + 1e-9)
    assert np.all((positions >= LO) & (positions <= HI))


@pytest.mark.parametrize("seed", range(30))
def test_no_constraint_is_ever_violated(seed):
    rng = np.random.default_rng(seed)
    obstacles, start, goal = _scene(rng)
    governor = ReferenceGovernor(HUSKY, LO, HI)
    q = np.array(start, float)
    state = governor.initial_state(q, obstacles)
    positions, commands = [], []
    for k in range(400):  # 10 s
        state = governor.update(state, q, goal, obstacles, 0.0, k * PERIOD)
        assert not state.braked  # with an exact estimate, never an emergency stop
        q, step_positions, step_commands = _step(q, state.q_v)
        positions.extend(step_positions)
        commands.extend(step_commands)
    assert_no_violation(obstacles, positions, commands)


#: The noisy estimate: 2 cm / 0.02 rad sensor noise, the EKF's error (σ) about 1.5 cm,
#: a correction (a jump of the error) in a fifth of the periods.
NOISE_STD, HEADING_STD, JUMP_PROBABILITY = 0.015, 0.015, 0.2


@pytest.mark.parametrize("seed", range(30))
def test_no_constraint_is_violated_on_noisy_estimates(seed):
    """The same scenes and adversarial goals, with governor and stabilizer acting on a
    noisy estimate whose error jumps at random (as the intermittent EKF's does at its
    corrections) and the terminal zone sized to that sensor: the true motion still
    violates nothing, and q_v only moves where the prediction from the estimate is
    safe."""
    rng = np.random.default_rng(seed)
    obstacles, start, goal = _scene(rng)
    gains = StabilizerGains.for_sensor(0.02)
    governor = ReferenceGovernor(HUSKY, LO, HI, gains=gains)
    noise = np.random.default_rng(1000 + seed)
    q, error = np.array(start, float), np.zeros(3)
    state = governor.initial_state(q, obstacles, NOISE_STD)
    positions, commands = [], []
    for k in range(600):  # 15 s: most scenes end at rest, where the noise matters most
        if noise.random() < JUMP_PROBABILITY:
            error = noise.normal(0.0, [NOISE_STD, NOISE_STD, HEADING_STD])
        estimate = q + error
        state = governor.update(state, estimate, goal, obstacles, NOISE_STD, k * PERIOD)
        q, step_positions, step_commands = _step(q, state.q_v, error, gains)
        positions.extend(step_positions)
        commands.extend(step_commands)
    assert_no_violation(obstacles, positions, commands)


def _fast_governor(**params):
    """A governor with the fast profile's κ, horizon and stabilizer gains, and
    ``params`` besides; and those gains."""
    gains = StabilizerGains(k1=1.5, k3=1.0)
    params = GovernorParameters(kappa_u=30.0, kappa_o=40.0, kappa_p=10.0, horizon=2.0,
                                **params)
    return ReferenceGovernor(HUSKY, LO, HI, params=params, gains=gains), gains


def test_a_robot_turning_in_place_uses_the_terminal_laws_limit():
    """With a turn-rate margin for the polar law (``omega_model_margin`` 0.4 rad/s: ω
    limit 1.4 rad/s), a robot turning in place (the terminal law, whose ω does not
    depend on the position) turns at up to (1 − δ_u) ω_max = 1.8 rad/s, and no
    faster: it faces a goal behind it sooner than 1.4 rad/s would allow, and leaves."""
    governor, gains = _fast_governor(omega_model_margin=0.4)
    obstacles = ObstacleSet([])
    q = np.array([2.0, 0.0, 0.0])
    state = governor.initial_state(q, obstacles)
    positions, commands, turned = [], [], None
    for k in range(160):  # 4 s
        state = governor.update(state, q, (-4.0, 0.0), obstacles, 0.0, k * PERIOD)
        q, step_positions, step_commands = _step(q, state.q_v, gains=gains)
        positions.extend(step_positions)
        commands.extend(step_commands)
        if turned is None and abs(abs(q[2]) - math.pi) < 0.05:
            turned = (k + 1) * PERIOD
    assert_no_violation(obstacles, positions, commands)
    peak = np.max(np.abs(np.array(commands)[:, 1]))
    assert 1.4 + 0.2 < peak <= 1.8 + 1e-9
    # At 1.4 rad/s θ_v alone takes π / 1.4 s, and the heading trails it by the
    # terminal law's time constant 1 / k2 (2.85 s measured with one limit for both).
    assert turned is not None and turned < math.pi / 1.4 + 1.0 / gains.k2
    assert q[0] < 1.0  # and it left towards the goal


def _straight_start(factor):
    """From rest, 8 m of open straight line with the fast profile's κ and gains and
    ``lead_speed_factor``: per update (the lead before it, q_v's step), and the time
    at which the robot has covered its first metre."""
    governor, gains = _fast_governor(lead_speed_factor=factor)
    obstacles = ObstacleSet([])
    q = np.array([-4.0, 0.0, 0.0])
    state = governor.initial_state(q, obstacles)
    positions, commands, steps, metre = [], [], [], None
    for k in range(120):  # 3 s
        lead = math.hypot(state.q_v[0] - q[0], state.q_v[1] - q[1])
        before = state.q_v
        state = governor.update(state, q, (4.0, 0.0), obstacles, 0.0, k * PERIOD)
        steps.append((lead, math.hypot(state.q_v[0] - before[0], state.q_v[1] - before[1])))
        q, step_positions, step_commands = _step(q, state.q_v, gains=gains)
        positions.extend(step_positions)
        commands.extend(step_commands)
        if metre is None and q[0] >= -3.0:
            metre = (k + 1) * PERIOD
    assert_no_violation(obstacles, positions, commands)
    return steps, metre, gains.k1


def test_the_reference_builds_its_lead_at_the_lead_speed_factor():
    """q_v moves at most at v_limit = 0.9 m/s, or at ``lead_speed_factor`` × v_limit
    while it leads the robot by less than the cruise lead v_limit / k1 = 0.6 m. With
    1, the robot follows q_v at v_limit as a first-order lag, x(t) = v_limit (t − (1 −
    e^(−k1 t)) / k1); with 2 it covers its first metre sooner. No violation either way."""
    v_limit = 0.9 * HUSKY.v_max
    times = {}
    for factor in (1.0, 2.0):
        steps, times[factor], k1 = _straight_start(factor)
        for lead, step in steps:
            allowed = factor if lead < v_limit / k1 else 1.0
            assert step <= allowed * v_limit * PERIOD + 1e-12
        assert max(step for _, step in steps) > 0.99 * factor * v_limit * PERIOD
    t = np.linspace(0.0, 3.0, 30001)
    lag = t[np.argmax(v_limit * (t - (1.0 - np.exp(-k1 * t)) / k1) >= 1.0)]
    assert times[1.0] == pytest.approx(lag, abs=2 * PERIOD)
    assert times[2.0] < times[1.0] - 0.25
