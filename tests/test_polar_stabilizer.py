"""The corrected Aicardi law (docs/design.md): fixed inputs, the Lyapunov property, ρ → 0."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_nav.scenario import load_robot_model
from drake_nav.systems import PolarStabilizer, StabilizerGains, UnicyclePlant
from drake_nav.control import lyapunov, polar_control, wrap_angle

GAINS = StabilizerGains()


def _command(pose, reference):
    stabilizer = PolarStabilizer()
    context = stabilizer.CreateDefaultContext()
    stabilizer.GetInputPort("pose").FixValue(context, pose)
    stabilizer.GetInputPort("reference").FixValue(context, reference)
    return stabilizer.GetOutputPort("command").Eval(context)


def test_hand_computed_command():
    # Robot at the origin facing +y, set-point 2 m ahead along +x facing +x:
    # rho = 2, psi = 0, alpha = -pi/2, beta = 0.
    v, omega = _command([0.0, 0.0, math.pi / 2], [2.0, 0.0, 0.0])
    alpha = -math.pi / 2
    assert v == pytest.approx(0.8 * 2 * math.cos(alpha), abs=1e-12)
    expected = 2.5 * alpha + 0.8 * (math.sin(alpha) / alpha) * math.cos(alpha) * alpha
    assert omega == pytest.approx(expected)


def test_uses_the_heading_error_not_the_goal_frame_angle():
    # Facing the set-point (alpha = 0) with the set-point turned by 90 degrees
    # (beta = -pi/2): full speed ahead, and the k3*beta term steers.
    v, omega = _command([0.0, 0.0, 0.0], [1.0, 0.0, math.pi / 2])
    assert v == pytest.approx(0.8)
    assert omega == pytest.approx(0.8 * 3.0 * (-math.pi / 2))


def test_at_the_set_point_it_is_at_rest():
    np.testing.assert_allclose(_command([1.0, 1.0, 0.5], [1.0, 1.0, 0.5]), [0.0, 0.0])


@pytest.mark.parametrize("rho", [0.0, 1e-12, 1e-6, 0.5 * GAINS.rho_stop])
def test_inside_rho_stop_it_turns_to_the_set_point_heading(rho):
    """In the terminal zone: v = k1 (p_v − p)·h (here p_v is behind-left of the
    robot's heading 0.2), ω = k2 (θ_v − θ) whatever the line of sight."""
    v, omega = _command([rho, 0.0, 0.2], [0.0, 0.0, 1.0])
    assert v == pytest.approx(0.8 * (-rho * math.cos(0.2)), abs=1e-15)
    assert omega == pytest.approx(2.5 * 0.8)
    assert np.isfinite(omega)


def test_the_terminal_zone_ignores_position_noise():
    """A robot at rest on p_v, its estimate jumping by up to 4 cm (the two-room
    sensor's estimate, 2 cm noise): in the zone sized for that sensor (10 cm) the
    command stays within the limits and the turn does not depend on the noise."""
    gains = StabilizerGains.for_sensor(0.02)
    rng = np.random.default_rng(3)
    for _ in range(2000):
        dx, dy = rng.uniform(-0.04, 0.04, 2)
        v, omega = polar_control(dx, dy, 0.01, 0.0, 0.0, 0.0, gains)
        assert abs(v) <= 0.8 * math.hypot(dx, dy) + 1e-12
        assert omega == pytest.approx(2.5 * -0.01)
    # Sized to the noise, never below 2 cm.
    assert StabilizerGains.for_sensor(0.0).rho_stop == 0.02


def test_just_outside_rho_stop_the_command_is_bounded():
    bound = GAINS.k2 * math.pi + GAINS.k1 * (1 + GAINS.k3) * math.pi
    for phi in np.linspace(-math.pi, math.pi, 37):
        for theta in np.linspace(-math.pi, math.pi, 13):
            rho = 1.01 * GAINS.rho_stop
            v, omega = polar_control(rho * math.cos(phi), rho * math.sin(phi), theta,
                                     0.0, 0.0, 0.3)
            assert abs(v) <= GAINS.k1 * rho + 1e-12
            assert abs(omega) <= bound


def test_wrap_angle_range():
    for angle in (-math.pi, math.pi, 3 * math.pi, -3 * math.pi, 0.0, 7.0):
        wrapped = wrap_angle(angle)
        assert -math.pi < wrapped <= math.pi
        assert math.isclose(math.cos(wrapped), math.cos(angle), abs_tol=1e-12)


def _closed_loop(q, q_v, dt=0.01, duration=40.0):
    """RK4 of eq. (7) under the unsaturated law: the system the Lyapunov proof is about."""

    def f(state):
        v, omega = polar_control(*state, *q_v, GAINS)
        return np.array([v * math.cos(state[2]), v * math.sin(state[2]), omega])

    states = [np.array(q, float)]
    for _ in range(int(duration / dt)):
        s = states[-1]
        k1 = f(s)
        k2 = f(s + 0.5 * dt * k1)
        k3 = f(s + 0.5 * dt * k2)
        k4 = f(s + dt * k3)
        states.append(s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4))
        if abs(wrap_angle(q_v[2] - states[-1][2])) < 1e-4 and math.hypot(
                q_v[0] - states[-1][0], q_v[1] - states[-1][1]) < GAINS.rho_stop:
            break
    return np.array(states)


def test_lyapunov_decreases_and_robot_converges_from_200_random_poses():
    rng = np.random.default_rng(2024)
    for trial in range(200):
        q = [*rng.uniform(-8, 8, 2), rng.uniform(-math.pi, math.pi)]
        q_v = [*rng.uniform(-8, 8, 2), rng.uniform(-math.pi, math.pi)]
        states = _closed_loop(q, q_v)
        rho = np.hypot(q_v[0] - states[:, 0], q_v[1] - states[:, 1])
        polar = rho >= GAINS.rho_stop
        V = np.array([lyapunov(*s, *q_v, GAINS) for s in states])
        # V never increases while the polar law acts (RK4 at 10 ms: 1e-9 slack).
        steps = np.flatnonzero(polar[:-1] & polar[1:])
        assert np.all(np.diff(V)[steps] <= 1e-9 * (1 + V[steps])), f"trial {trial}"
        # Inside rho_stop (the terminal zone): ρ and the heading error never grow.
        inside = np.flatnonzero(~polar)
        assert inside.size, f"trial {trial}: never reached rho_stop"
        assert np.all(~polar[inside[0]:]), f"trial {trial}: left rho_stop"
        assert np.all(np.diff(rho[inside[0]:]) <= 1e-12)
        heading_error = np.abs([wrap_angle(q_v[2] - s[2]) for s in states[inside]])
        assert np.all(np.diff(heading_error) <= 1e-12)
        assert heading_error[-1] < 1e-4, f"trial {trial}: did not settle"


def test_drake_closed_loop_converges_with_saturated_plant():
    """The systems themselves, wired in a diagram with the Husky's saturation."""
    husky = load_robot_model("husky_a200")
    rng = np.random.default_rng(7)
    for _ in range(10):
        q0 = [*rng.uniform(-5, 5, 2), rng.uniform(-math.pi, math.pi)]
        q_v = [*rng.uniform(-5, 5, 2), rng.uniform(-math.pi, math.pi)]
        builder = DiagramBuilder()
        plant = builder.AddSystem(UnicyclePlant(husky, initial_pose=q0))
        stabilizer = builder.AddSystem(PolarStabilizer())
        reference = builder.AddSystem(ConstantVectorSource(q_v))
        builder.Connect(plant.GetOutputPort("pose"), stabilizer.GetInputPort("pose"))
        builder.Connect(reference.get_output_port(), stabilizer.GetInputPort("reference"))
        builder.Connect(stabilizer.GetOutputPort("command"), plant.GetInputPort("command"))
        log = LogVectorOutput(plant.GetOutputPort("pose"), builder, 0.05)
        diagram = builder.Build()
        simulator = Simulator(diagram)
        simulator.AdvanceTo(40.0)
        final = log.FindLog(simulator.get_context()).data()[:, -1]
        assert math.hypot(final[0] - q_v[0], final[1] - q_v[1]) < GAINS.rho_stop
        assert abs(wrap_angle(final[2] - q_v[2])) < 1e-3
