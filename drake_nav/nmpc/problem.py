"""The NMPC optimal-control problem, as one Drake ``MathematicalProgram`` built once.

Decision variables over a horizon of N steps of length h: poses q_0..q_N = [x, y, θ]
(world frame, m, rad) and inputs u_0..u_{N-1} = [v, ω] (m/s, rad/s), held constant over
each step (zero-order hold, as the controller applies them).

* **Dynamics** (paper eq. 7), discretised *exactly* under the zero-order hold:
  θ_{k+1} = θ_k + ω_k h and the position moves along the chord of the arc,
  p_{k+1} = p_k + v_k h · sinc(ω_k h/2) · [cos, sin](θ_k + ω_k h/2). sinc is its Taylor
  series to a⁴ (|ω h/2| ≤ 0.09 here: error < 1e-10), so the prediction is the plant's
  motion, not an Euler approximation of it.
* **Inputs**: |v| ≤ (1 − δ_u) v_max, |ω| ≤ (1 − δ_u) ω_max, δ_u = 0.1 like the governor,
  so the commanded input never reaches the robot's limits.
* **Position**: the workspace bounds on p_1..p_N, tightened by the safety margin.
* **Obstacles** (those the stack knows: with the oracle all of them, with the laser the
  modelled map and the mapper's detections, which :meth:`NmpcProblem.set_obstacles`
  replaces between solves), at p_1..p_N, with
  d = R + margin + v̄ h/2 (R the robot radius, v̄ the speed limit): cylinders exactly,
  ‖p_k − c‖² ≥ (r + d)², a non-convex quadratic constraint; polygons as linearised
  separating half-planes of their convex pieces (:mod:`drake_nav.nmpc.halfplanes`),
  sound for any linearisation point. The v̄ h/2 term covers the motion *between* the
  nodes: a point on the arc from p_k to p_{k+1} (length ≤ v̄ h) is within v̄ h/2 of one
  of them. If the robot is *already* closer than d to an obstacle (a start or a goal
  near one, a jump of the estimate), node k need only be at min(d, now + ρ k h) from it,
  ρ = 5 cm/s: demanding d at once can be infeasible (a robot parallel to a wall can move
  only ~8 mm sideways in the first step) and would leave it braking for ever; the
  funnel makes it regain the margin, never lose it. The cylinders' relaxations are
  parameters (variables pinned by a bounding box, like q_0); a cylinder the stack
  does not know now is relaxed away (σ_k = (r + d)²: ‖p_k − c‖² ≥ 0).
* **Inputs without reverse** (``NmpcParameters.reverse`` False): v ≥ 0, for a robot
  whose laser does not see behind it.
* **Cost**: Σ_{k=1..N} w_k ‖p_k − r‖² (progress towards the local goal r at every
  step, w_N the terminal weight), + Σ uᵀ R u (control effort) + Σ Δuᵀ S Δu (smoothness,
  including u_0 against the command applied last).

Only data changes between solves: the initial pose (a bounding box with lb = ub), the
goal (the linear term of the position cost), the half-planes (``UpdateCoefficients``,
one row per convex piece of the polygons known now, never none),
the cylinders' relaxations and the previous command. Nothing is re-parsed per step.

Initial guess: the previous solution shifted by one control period (:func:`shifted`);
with none (the first step, after a brake), the polar stabilizer's rollout towards the
goal (:meth:`NmpcProblem.cold_start`).

Solver: SNOPT by default (SQP, which profits from the warm start: measured along a run,
1-8 major iterations warm, 6-24 from the stabilizer's rollout, 16-32 from rest; and
~8x faster per solve than IPOPT here). Each solve is bounded by
``max_iterations`` major iterations (the SNOPT 7.4 in pydrake has no wall-time option);
IPOPT gets ``max_iter`` and ``max_wall_time``. A solve that stops at a limit is not
"successful" and the controller falls back (see :class:`NmpcController`).

Horizon: N = 25 steps of h = 0.1 s, i.e. 2.5 s ≈ 2.25 m at the speed limit. The
kinematic robot can stop at once, so the horizon is not needed for braking; it must be
long enough to see a way *around* an obstacle: a 0.9 m cube plus the robot's 1.2 m
diameter needs a ~1.1 m sideways swerve, which a 2.5 s horizon contains from ~2 m
away. h = 4 control periods keeps the problem small (128 variables) while the
between-node margin v̄ h/2 stays 4.5 cm.
"""

from __future__ import annotations

import dataclasses as dc
import math
import time
from collections.abc import Sequence

import numpy as np
from pydrake.solvers import (
    IpoptSolver,
    MathematicalProgram,
    QuadraticConstraint,
    SnoptSolver,
    SolverOptions,
)
from pydrake.symbolic import cos, sin

from drake_nav.geometry import ObstacleSet
from drake_nav.nmpc.halfplanes import ConvexPieces
from drake_nav.scenario import Bounds, Obstacle, RobotModel


@dc.dataclass(frozen=True)
class NmpcParameters:
    """Horizon, margins, weights and solver limits of the NMPC (units: s, m, rad)."""

    horizon_steps: int = 25
    step: float = 0.1                   # h (s)
    input_margin: float = 0.1           # δ_u: inputs limited to (1 − δ_u) × the robot's
    safety_margin: float = 0.02         # m, beyond the robot radius and v̄ h/2
    recovery_rate: float = 0.05         # ρ (m/s): regain of clearance when within d
    position_weight: float = 1.0        # w_k, k < N
    terminal_weight: float = 10.0       # w_N
    effort_weights: tuple[float, float] = (0.05, 0.05)   # R = diag(v, ω)
    rate_weights: tuple[float, float] = (0.5, 0.1)       # S = diag(Δv, Δω)
    solver: str = "snopt"               # "snopt" or "ipopt"
    max_iterations: int = 100           # SNOPT major iterations / IPOPT iterations
    time_limit: float = 0.5             # s of wall time per solve (IPOPT only, see below)
    tolerance: float = 1e-4             # optimality tolerance
    reverse: bool = True                # whether v may be < 0 (False: the laser looks
                                        # forward, and backing up would be driving blind)

    def __post_init__(self):
        if self.solver not in ("snopt", "ipopt"):
            raise ValueError(f"solver must be 'snopt' or 'ipopt', got {self.solver!r}")
        if not (self.horizon_steps >= 1 and self.step > 0):
            raise ValueError(f"the horizon needs N ≥ 1 steps of h > 0 s, got "
                             f"N = {self.horizon_steps}, h = {self.step}")

    @property
    def horizon(self) -> float:
        """N h (s)."""
        return self.horizon_steps * self.step


@dc.dataclass(frozen=True)
class NmpcSolution:
    """One solve: ``poses`` (N+1, 3), ``inputs`` (N, 2); ``success`` as the solver
    reports it, ``code`` its status (SNOPT info or IPOPT status), ``solve_time`` the
    solver's wall time (s)."""

    poses: np.ndarray
    inputs: np.ndarray
    success: bool
    code: int
    solve_time: float


def _sinc_half(a):
    """sin(a)/a to a⁴ (symbolic or numeric); exact to 1e-10 for |a| ≤ 0.1."""
    a2 = a * a
    return 1.0 - a2 / 6.0 + a2 * a2 / 120.0


def _progresses(solution: NmpcSolution, goal: np.ndarray) -> bool:
    """Whether some node of the plan is nearer ``goal`` than its start (by 1 mm), or
    the start is within 1 cm of it (nothing left to gain)."""
    distance = np.linalg.norm(solution.poses[:, :2] - goal, axis=1)
    return bool(distance[0] < 0.01 or distance[1:].min() < distance[0] - 1e-3)


def rollout(pose, inputs, step: float) -> np.ndarray:
    """Poses (N+1, 3) of the unicycle from ``pose`` under the zero-order-held
    ``inputs`` (N, 2), each for ``step`` s: the exact solution of eq. (7)."""
    x, y, theta = (float(c) for c in pose)
    poses = [(x, y, theta)]
    for v, omega in np.asarray(inputs, float).reshape(-1, 2).tolist():
        half = 0.5 * omega * step
        chord = v * step * (math.sin(half) / half if half else 1.0)
        x += chord * math.cos(theta + half)
        y += chord * math.sin(theta + half)
        theta += 2 * half
        poses.append((x, y, theta))
    return np.array(poses)


def shifted(inputs, pose, shift: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    """The warm start for the next solve: the previous ``inputs`` (N, 2) advanced by
    ``shift`` s (< ``step``; each new step gets the time average of the old inputs over
    it, and the last input is held), rolled out from the current ``pose``.
    Returns (poses (N+1, 3), inputs (N, 2))."""
    u = np.asarray(inputs, float)
    f = shift / step
    moved = (1.0 - f) * u + f * np.vstack([u[1:], u[-1:]])
    return rollout(pose, moved, step), moved


class NmpcProblem:
    """The receding-horizon problem for one robot, site and parameter set.

    ``obstacles``: every :class:`~drake_nav.scenario.Obstacle` the controller must
    avoid (:meth:`set_obstacles` replaces them); ``bounds``: the workspace.
    :meth:`solve` solves it from a pose towards a local goal; :meth:`is_safe` checks a
    command against the exact obstacles.

    Each solve overwrites the program's coefficients: use one instance per simulation,
    not shared between threads.
    """

    def __init__(
        self,
        robot: RobotModel,
        obstacles: Sequence[Obstacle],
        bounds: Bounds,
        params: NmpcParameters = NmpcParameters(),
    ):
        self.robot, self.params = robot, params
        n, h = params.horizon_steps, params.step
        self._n = n
        self.input_limits = (1.0 - params.input_margin) * robot.input_limits
        #: the inputs' lower bounds: −input_limits, with v ≥ 0 unless ``params.reverse``
        self.input_lower = -self.input_limits * (1.0 if params.reverse else 0.0, 1.0)
        #: distance kept between the robot's centre and every obstacle at the nodes (m)
        self.clearance = robot.radius + params.safety_margin + self.input_limits[0] * h / 2
        self.lower = np.asarray(bounds.min, float)
        self.upper = np.asarray(bounds.max, float)
        self._solver = {"snopt": SnoptSolver, "ipopt": IpoptSolver}[params.solver]()
        if not self._solver.available() or not self._solver.enabled():
            raise RuntimeError(f"the {params.solver} solver is not available in this pydrake")
        self._options = self._solver_options()

        prog = self.prog = MathematicalProgram()
        q = self.q = prog.NewContinuousVariables(n + 1, 3, "q")
        u = self.u = prog.NewContinuousVariables(n, 2, "u")
        self._start = prog.AddBoundingBoxConstraint(np.zeros(3), np.zeros(3), q[0]).evaluator()
        for k in range(n):
            v, omega = u[k]
            half = 0.5 * h * omega
            heading = q[k, 2] + half
            chord = h * v * _sinc_half(half)
            prog.AddConstraint(q[k + 1, 0] - q[k, 0] - chord * cos(heading) == 0)
            prog.AddConstraint(q[k + 1, 1] - q[k, 1] - chord * sin(heading) == 0)
            prog.AddLinearEqualityConstraint(q[k + 1, 2] - q[k, 2] - 2 * half == 0)
        for i in range(2):
            prog.AddBoundingBoxConstraint(self.input_lower[i], self.input_limits[i], u[:, i])
            prog.AddBoundingBoxConstraint(
                self.lower[i] + params.safety_margin, self.upper[i] - params.safety_margin,
                q[1:, i])

        cylinders = [o for o in obstacles if o.cylinder is not None]
        self._centers = np.array([o.cylinder.center for o in cylinders], float).reshape(-1, 2)
        self._radii = np.array([o.cylinder.radius for o in cylinders], float)
        # ‖p_k − c‖² + σ_k ≥ (r + d)², i.e. pᵀp − 2cᵀp + σ_k ≥ (r + d)² − cᵀc, where the
        # relaxation σ_k = (r + d)² − (r + d_k)² is a parameter pinned by a bounding box.
        self._relaxation = prog.NewContinuousVariables(n, len(cylinders), "sigma")
        self._relaxed = prog.AddBoundingBoxConstraint(
            0.0, 0.0, self._relaxation.ravel()).evaluator()
        hessian = np.diag([2.0, 2.0, 0.0])
        lower = (self._radii + self.clearance) ** 2 - np.sum(self._centers ** 2, axis=1)
        for k in range(1, n + 1):
            for c, lb, sigma in zip(self._centers, lower, self._relaxation[k - 1]):
                prog.AddQuadraticConstraint(
                    hessian, np.r_[-2 * c, 1.0], lb, np.inf, np.r_[q[k, :2], sigma],
                    QuadraticConstraint.HessianType.kPositiveSemidefinite)
        self._cylinders = [o.cylinder for o in cylinders]
        self._obstacle_list = None
        self.set_obstacles(obstacles)
        # One row per convex piece at each node, set by _update_obstacles; the count
        # changes with the pieces, and is never 0 (SNOPT drops a constraint added with
        # no rows for good): a vacuous row while there are none.
        rows = max(len(self.pieces), 1)
        self._halfplanes = [
            prog.AddLinearConstraint(np.zeros((rows, 2)), np.full(rows, -np.inf),
                                     np.full(rows, np.inf), q[k, :2]).evaluator()
            for k in range(1, n + 1)]

        weights = np.full(n, params.position_weight)
        weights[-1] = params.terminal_weight
        self._weights = np.repeat(weights, 2)
        self._position_cost = prog.AddQuadraticCost(
            2 * np.diag(self._weights), np.zeros(2 * n), 0.0, q[1:, :2].ravel(),
            is_convex=True).evaluator()
        effort, rate = np.diag(params.effort_weights), np.diag(params.rate_weights)
        difference = np.eye(2 * n) - np.eye(2 * n, k=-2)  # rows: u_k − u_{k−1}, u_0
        self._rate = rate
        self._input_hessian = 2 * (np.kron(np.eye(n), effort)
                                   + difference.T @ np.kron(np.eye(n), rate) @ difference)
        self._input_cost = prog.AddQuadraticCost(
            self._input_hessian, np.zeros(2 * n), 0.0, u.ravel(), is_convex=True).evaluator()
        self._q_index = prog.FindDecisionVariableIndices(q.ravel())
        self._u_index = prog.FindDecisionVariableIndices(u.ravel())

    def set_obstacles(self, obstacles: Sequence[Obstacle]) -> None:
        """Replaces the obstacles avoided and checked (the list the stack knows now,
        e.g. the modelled map and the mapper's growing detections). The cylinders are
        the program's structure: each must be one of the constructor's (a ValueError
        otherwise); one of those not in ``obstacles`` is relaxed away."""
        obstacles = list(obstacles)
        if obstacles == self._obstacle_list:
            return
        known = [o.cylinder for o in obstacles if o.cylinder is not None]
        if any(c not in self._cylinders for c in known):
            raise ValueError("a cylinder the NMPC program was not built with")
        self._known_cylinders = np.array([c in known for c in self._cylinders], bool)
        self._obstacle_list = obstacles
        self.obstacles = ObstacleSet(obstacles)
        self.pieces = ConvexPieces([o.polygon for o in obstacles if o.polygon is not None])

    def _solver_options(self) -> SolverOptions:
        p, options = self.params, SolverOptions()
        if p.solver == "snopt":
            sid = SnoptSolver.id()
            options.SetOption(sid, "Major iterations limit", p.max_iterations)
            options.SetOption(sid, "Major optimality tolerance", p.tolerance)
        else:
            sid = IpoptSolver.id()
            options.SetOption(sid, "max_iter", p.max_iterations)
            options.SetOption(sid, "tol", p.tolerance)
            options.SetOption(sid, "max_wall_time", p.time_limit)
            options.SetOption(sid, "print_level", 0)
            options.SetOption(sid, "mu_init", 1e-3)  # start near the warm start
        return options

    def cold_start(self, pose, goal) -> tuple[np.ndarray, np.ndarray]:
        """The initial guess with no previous solution: the polar stabilizer driving
        towards ``goal`` (set-point heading: the line of sight), inputs clipped to the
        limits, rolled out over the horizon. Not standing still: at rest the unicycle's
        linearisation cannot move sideways, and SQP from there fails whenever the first
        nodes must (e.g. parallel to a wall, inside the margin)."""
        # Imported here: drake_nav.systems imports this package (NmpcController).
        from drake_nav.control import polar_control

        x, y, theta = (float(c) for c in pose)
        gx, gy = (float(c) for c in goal[:2])
        heading = math.atan2(gy - y, gx - x) if math.hypot(gx - x, gy - y) > 1e-9 else theta
        inputs = np.empty((self._n, 2))
        for k in range(self._n):
            inputs[k] = np.clip(polar_control(x, y, theta, gx, gy, heading),
                                self.input_lower, self.input_limits)
            x, y, theta = rollout((x, y, theta), inputs[k:k + 1], self.params.step)[1]
        return rollout(pose, inputs, self.params.step), inputs

    def solve(self, pose, goal, warm_start=None, previous_command=(0.0, 0.0)) -> NmpcSolution:
        """Solves from ``pose`` [x, y, θ] towards ``goal`` [x, y, ...] (world frame).

        ``warm_start`` (poses (N+1, 3), inputs (N, 2)) is the initial guess and the
        point where the polygon constraints are linearised (default: :meth:`cold_start`);
        ``previous_command`` the [v, ω] applied last (for the smoothness cost).

        Without reverse, a robot at rest facing away from the goal is at a saddle: a
        plan that turns in place moves no node, so SQP from a warm start that stands
        still never turns. A warm-started plan that brings no node nearer the goal is
        then solved again from :meth:`cold_start` (which turns towards it), and that
        plan is kept if the solver reports success.
        """
        pose = np.asarray(pose, float)
        goal = np.asarray(goal, float)[:2]
        solution = self._solve(pose, goal, warm_start, previous_command)
        if warm_start is None or self.params.reverse or _progresses(solution, goal):
            return solution
        cold = self._solve(pose, goal, None, previous_command)
        chosen = cold if cold.success else solution
        return dc.replace(chosen, solve_time=solution.solve_time + cold.solve_time)

    def _solve(self, pose, goal, warm_start, previous_command) -> NmpcSolution:
        poses, inputs = self.cold_start(pose, goal) if warm_start is None else warm_start
        self._start.set_bounds(pose, pose)
        # Σ w_k ‖p_k − r‖² = ½ pᵀ(2W)p − 2(W r)ᵀp + Σ w_k ‖r‖²
        self._position_cost.UpdateCoefficients(
            2 * np.diag(self._weights), -2 * self._weights * np.tile(goal, self._n),
            float(np.sum(self._weights) / 2 * goal @ goal), is_convex=True)
        # (u_0 − u_prev)ᵀ S (u_0 − u_prev): the cross and constant terms.
        u_prev = np.asarray(previous_command, float)
        b = np.zeros(2 * self._n)
        b[:2] = -2 * self._rate @ u_prev
        self._input_cost.UpdateCoefficients(
            self._input_hessian, b, float(u_prev @ self._rate @ u_prev), is_convex=True)
        self._update_obstacles(pose, poses)

        guess = np.zeros(self.prog.num_vars())
        guess[self._q_index] = poses.ravel()
        guess[self._u_index] = inputs.ravel()
        started = time.perf_counter()
        result = self._solver.Solve(self.prog, guess, self._options)
        solve_time = time.perf_counter() - started
        details = result.get_solver_details()
        code = int(details.info if self.params.solver == "snopt" else details.status)
        return NmpcSolution(
            result.GetSolution(self.q), result.GetSolution(self.u), result.is_success(),
            code, solve_time)

    def _update_obstacles(self, pose, poses) -> None:
        """Sets the clearance of node k from each obstacle, d_k = min(d, its distance
        from ``pose`` + ρ k h), and re-linearises the polygons at ``poses`` (N+1, 3)."""
        funnel = self.params.recovery_rate * self.params.step * np.arange(1, self._n + 1)
        if len(self._centers):
            now = np.linalg.norm(self._centers - pose[:2], axis=1) - self._radii
            allowed = np.clip(now[None] + funnel[:, None], 0.0, self.clearance)
            relaxation = ((self._radii + self.clearance) ** 2 - (self._radii + allowed) ** 2)
            # A cylinder not known now: ‖p_k − c‖² ≥ 0.
            relaxation[:, ~self._known_cylinders] = (
                self._radii[~self._known_cylinders] + self.clearance) ** 2
            self._relaxed.set_bounds(relaxation.ravel(), relaxation.ravel())
        if not len(self.pieces):
            for constraint in self._halfplanes:
                constraint.UpdateCoefficients(np.zeros((1, 2)), [-np.inf], [np.inf])
            return
        now = self.pieces.distance(pose[:2])[0]
        allowed = np.clip(now[None] + funnel[:, None], 0.0, self.clearance)
        normals, offsets = self.pieces.halfplanes(poses[1:, :2], 0.0, fallback=pose[:2])
        offsets += allowed
        upper = np.full(len(self.pieces), np.inf)
        for constraint, a, b in zip(self._halfplanes, normals, offsets):
            constraint.UpdateCoefficients(a, b, upper)

    def is_safe(self, pose, command, duration: float, samples: int = 8) -> bool:
        """Whether holding ``command`` for ``duration`` s from ``pose`` keeps the robot's
        disk off every (exact) obstacle and its centre inside the bounds, for the whole
        arc: ``samples`` points along it, each checked with a margin of half their
        spacing, which bounds the distance from any point of the arc to a sample."""
        v, omega = command
        s = np.linspace(0.0, duration, samples + 1)[1:]
        half = 0.5 * omega * s
        chord = v * s * np.sinc(half / np.pi)
        heading = pose[2] + half
        points = pose[:2] + np.c_[chord * np.cos(heading), chord * np.sin(heading)]
        slack = 0.5 * abs(v) * duration / samples
        inside = np.all((points >= self.lower + slack) & (points <= self.upper - slack))
        clear = np.all(self.obstacles.clearance(points, self.robot.radius) > slack)
        return bool(inside and clear)
