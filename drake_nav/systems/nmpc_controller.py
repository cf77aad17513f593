"""The NMPC baseline as a Drake system: one warm-started solve per control period."""

from __future__ import annotations

import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from drake_nav.geometry import ObstacleSet
from drake_nav.nmpc import NmpcParameters, NmpcProblem, shifted
from drake_nav.nmpc.guidance import Guidance
from drake_nav.planning import Path
from drake_nav.systems.timing import UpdateLog

#: Wall times of an update (ms), in ``update_log`` only (not state).
STEP_TIMES = (
    "step_ms",      # the whole update: warm start, solve, checks
    "solve_ms",     # the solver alone
)
#: Layout of the discrete state ``solve_info`` (and its output).
SOLVE_STATE = (
    "code",         # the solver's status (SNOPT info / IPOPT status)
    "fallback",     # 0 the new solution's u_0, 1 the previous plan's next input, 2 brake
    "failures",     # solves the solver did not report successful, so far
    "rejections",   # successful solves whose u_0 failed the exact safety check, so far
    "brakes",       # steps that commanded zero, so far
)
#: Layout of ``update_log``'s rows (after the time): one per update.
SOLVE_INFO = STEP_TIMES + SOLVE_STATE
FRESH, PREVIOUS_PLAN, BRAKE = 0, 1, 2
_CODE, _FALLBACK, _FAILURES, _REJECTIONS, _BRAKES = range(len(SOLVE_STATE))


class NmpcController(LeafSystem):
    """Receding-horizon control of the unicycle towards a local goal, avoiding the
    obstacles the stack knows — the method a user would pick instead of the ERG.

    Inputs ``pose`` q = [x, y, θ] (world frame, m, rad; the truth or an estimate) and
    ``local_goal`` r = [x, y, θ] (the heading is ignored). Every ``period`` s (a discrete
    update) it solves :class:`~drake_nav.nmpc.NmpcProblem` from q, warm-started from
    the previous solution shifted by one period, and holds the first input.

    Safety does not rest on the solver: the input to be applied is accepted only if
    the solver reports success *and* :meth:`NmpcProblem.is_safe` confirms, against the
    exact obstacles, that holding it for one period keeps the robot clear. Otherwise
    the previous plan's next input is used if it passes the same check, else the robot
    brakes (u = 0, always safe for a kinematic robot at a safe pose). Counters of
    solver failures, rejected solutions and brakes are kept in the state.

    Optional input ``path`` (abstract :class:`~drake_nav.planning.Path`, the planned
    path r belongs to): where an obstacle the planner did not plan round stands in the
    straight way to r, the NMPC heads along a path round it instead
    (:class:`~drake_nav.nmpc.guidance.Guidance`). Unconnected: r alone.

    Optional input ``obstacles`` (abstract :class:`~drake_nav.geometry.ObstacleSet`,
    as the governor's): the obstacles the stack knows now (with the laser, the modelled
    map and the mapper's detections), which replace ``obstacles`` (every cylinder
    among them also in ``obstacles``: the program's structure) before each solve.
    Unconnected: ``obstacles`` throughout.

    Discrete state (and outputs): ``command`` u = [v, ω] (m/s, rad/s), the applied input,
    always within (1 − δ_u) × the robot's limits; ``solve_info`` (:data:`SOLVE_STATE`);
    and the current plan, output as ``predicted_poses`` ((N+1)·3: [x, y, θ] per node,
    every ``params.step`` s from now). The wall times are not state: ``update_log``
    (:class:`~drake_nav.systems.timing.UpdateLog`) has a row of :data:`SOLVE_INFO`
    (times, then the state's values) per update.
    """

    def __init__(self, robot, obstacles, bounds, params: NmpcParameters = NmpcParameters(),
                 period: float = 1 / 40):
        super().__init__()
        if not 0 < period < params.step:
            raise ValueError(
                f"the period {period} s must be shorter than the step {params.step} s")
        self.problem = NmpcProblem(robot, obstacles, bounds, params)
        self.period = float(period)
        self.update_log = UpdateLog(SOLVE_INFO)
        n = params.horizon_steps
        self._shape = ((n + 1) * 3, n * 2)
        self.DeclareVectorInputPort("pose", 3)
        self.DeclareVectorInputPort("local_goal", 3)
        self._path = self.DeclareAbstractInputPort("path", AbstractValue.Make(
            Path(np.zeros((1, 2)))))
        self._obstacles = self.DeclareAbstractInputPort("obstacles", AbstractValue.Make(
            ObstacleSet()))
        self._known = None  # the ObstacleSet the problem and the guidance were given last
        self.guidance = Guidance(obstacles, bounds, robot.radius, self.problem.clearance,
                                 params.safety_margin,
                                 self.problem.input_limits[0] * params.horizon)
        self._command = self.DeclareDiscreteState(2)
        self._info = self.DeclareDiscreteState(len(SOLVE_STATE))
        # The plan: poses, inputs, and a flag "holds a plan" (0 before the first solve
        # and after a brake, when the next solve starts cold).
        self._plan = self.DeclareDiscreteState(BasicVector(np.zeros(sum(self._shape) + 1)))
        self.DeclarePeriodicDiscreteUpdateEvent(self.period, 0.0, self._update)
        self.DeclareStateOutputPort("command", self._command)
        self.DeclareStateOutputPort("solve_info", self._info)
        self.DeclareVectorOutputPort("predicted_poses", self._shape[0], self._calc_predicted)

    def plan(self, context) -> tuple[np.ndarray, np.ndarray] | None:
        """The plan held in ``context``: (poses (N+1, 3), inputs (N, 2)) from the last
        update's pose; None before the first solve and after a brake."""
        values = context.get_discrete_state(self._plan).get_value()
        if values[-1] == 0:
            return None
        n = self.problem.params.horizon_steps
        return (values[: self._shape[0]].reshape(n + 1, 3),
                values[self._shape[0]: -1].reshape(n, 2))

    def info(self, context) -> dict:
        """:data:`SOLVE_STATE` of the last update, by name."""
        values = context.get_discrete_state(self._info).get_value()
        return dict(zip(SOLVE_STATE, values.tolist()))

    def _update(self, context, discrete_state):
        started = time.perf_counter()
        pose = self.get_input_port(0).Eval(context)
        goal = self.get_input_port(1).Eval(context)
        if self._obstacles.HasValue(context):
            self._know(self._obstacles.Eval(context))
        if self._path.HasValue(context):
            goal = self.guidance.target(pose, goal, self._path.Eval(context))
        command = context.get_discrete_state(self._command).get_value()
        info = context.get_discrete_state(self._info).get_value().copy()
        problem, params = self.problem, self.problem.params
        previous = self.plan(context)
        warm = None if previous is None else shifted(previous[1], pose, self.period, params.step)
        solution = problem.solve(pose, goal, warm, command)
        candidate = np.clip(solution.inputs[0], problem.input_lower, problem.input_limits)
        if solution.success and problem.is_safe(pose, candidate, self.period):
            fallback, plan = FRESH, (solution.poses, solution.inputs)
        else:
            info[_FAILURES if not solution.success else _REJECTIONS] += 1
            if warm is not None and problem.is_safe(pose, warm[1][0], self.period):
                fallback, plan, candidate = PREVIOUS_PLAN, warm, warm[1][0]
            else:
                fallback, plan, candidate = BRAKE, None, np.zeros(2)
                info[_BRAKES] += 1
        discrete_state.get_mutable_vector(self._command).SetFromVector(candidate)
        flat = (np.zeros(sum(self._shape) + 1) if plan is None
                else np.concatenate([plan[0].ravel(), plan[1].ravel(), [1.0]]))
        discrete_state.get_mutable_vector(self._plan).SetFromVector(flat)
        info[_CODE], info[_FALLBACK] = solution.code, fallback
        discrete_state.get_mutable_vector(self._info).SetFromVector(info)
        self.update_log.record(context.get_time(), (time.perf_counter() - started) * 1e3,
                               solution.solve_time * 1e3, *info)
        return EventStatus.Succeeded()

    def _know(self, known) -> None:
        """Gives the problem and the guidance the obstacle set ``known`` (a memo of
        the input's value: each update sets what its own input says)."""
        if known is not self._known:
            self.problem.set_obstacles(known.obstacles)
            self.guidance.set_obstacles(known.obstacles)
            self._known = known

    def _calc_predicted(self, context, output):
        plan = self.plan(context)
        if plan is None:  # standing still
            poses = np.tile(self.get_input_port(0).Eval(context), self._shape[0] // 3)
        else:
            poses = plan[0].ravel()
        output.SetFromVector(poses)


def step_statistics(controller_log: np.ndarray) -> dict:
    """Per-step compute time (median and p95 of ``step_ms`` and ``solve_ms``, ms) and the
    final counters of a run, from its ``controller_log`` (rows of :data:`SOLVE_INFO`,
    one per update; rows with no update, all zero, are skipped)."""
    rows = np.asarray(controller_log, float).reshape(-1, len(SOLVE_INFO))
    rows = rows[rows[:, 0] > 0]
    stats = {"steps": len(rows)}
    for column in ("step_ms", "solve_ms"):
        values = rows[:, SOLVE_INFO.index(column)]
        stats[f"{column}_median"] = float(np.median(values)) if len(rows) else None
        stats[f"{column}_p95"] = float(np.percentile(values, 95)) if len(rows) else None
    stats["step_ms_max"] = float(rows[:, 0].max()) if len(rows) else None
    for column in ("failures", "rejections", "brakes"):
        stats[column] = int(rows[-1, SOLVE_INFO.index(column)]) if len(rows) else 0
    return stats
