"""The Explicit Reference Governor's update (paper eq. 15, docs/design.md), without Drake.

Every ``period`` (1/40 s) the applied reference q_v = [x_v, y_v, θ_v] moves by

    q_v⁺ = q_v + period · Δ_T · ρ(q_v, r)

where ρ's position part is the navigation field (``navigation_field``) and Δ_T the
dynamic safety margin of q_v (``safety_margin``). The update is then *checked*: the
closed loop is predicted from the current estimate with the candidate q_v⁺ held,
and q_v⁺ is applied only if its Δ_T is positive. Otherwise q_v is held (its own
prediction is the tail of the one accepted a period ago, safe), and the next step is
halved; a step whose translation is refused is retried as the turn alone. The Δ_T that scales a
step is the one measured for the applied reference
at the previous update, so one prediction per update suffices (two when a step is
refused). If the held reference is predicted to break a constraint itself — the
untightened bounds and limits or zero clearance, not just a margin: only a model
mismatch, an estimate jump or a newly seen obstacle can cause it — q_v jumps to the
estimate, where the robot stops at once (v = ω = 0). So q_v never moves to where the
prediction is unsafe, and with an admissible start and static obstacles no
constraint is ever violated (``tests/test_erg_invariance.py``).

θ_v (docs/design.md defect 5). The orientation of the reference is part of the governed
state: it turns towards the direction φ of the navigation field,

    θ̇_v = Δ_T · w_g · clip(k_θ · wrap(φ − θ_v), ±max_heading_rate),

(and at most at the prediction's ω limit (1 − δ_u) ω_max − ``omega_model_margin``,
or (1 − δ_u) ω_max where the robot turns in place, which binds only where Δ_T is
large, with the fast profile's κ at rest),
so it changes continuously, never faster than Δ_T allows, and the stabilizer sees
the robot behind a reference that faces its own direction of travel (β ≈ 0). The
position part moves by Δ_T · c(e) · F, where c(e) is 1 while θ_v is within
``alignment_free`` of the field's direction and falls to 0 at ``alignment_cone``
from it: the reference turns first and then goes, as a differential-drive robot
must (a set-point to the side of the robot commands more turn rate than the input
margin allows, and the step would be refused), but a path's gentle turns (VESHP's
arcs turn by at most 22.5° per waypoint) are taken at full speed while θ_v catches
up. Within ``departure_radius`` of the robot, c is also that of the robot's own
heading: near the set-point the polar law's line of sight is dominated by the
estimate's noise, so p_v leaves the robot only along a direction the robot faces
(a robot still turning in place would otherwise see p_v a few centimetres to its
side and command a turn-rate spike). w_g = min(1, ‖r − p_v‖ / ``heading_settle_radius``) fades the
turning
out near the goal, where φ is ill-defined (it would flip by π as the steps shrink);
there the position may also move regardless of c(e). θ_v thus settles at the
goal at the direction of arrival.

Terminal behaviour. The last step lands exactly on r (no overshoot of the
discrete update, whatever η), q_v then stays put, and the stabilizer's own
terminal turn-in-place (ρ < ρ_stop) settles the robot's heading; the prediction
includes it, so its ω is within the limits too. Whenever the robot turns in place
within ρ_stop of a resting p_v that is not (or no longer) the goal, p_v moves to
the robot's position: the command does not change (it does not depend on p_v there),
but the robot then leaves along its heading instead of from a point up to ρ_stop
beside it, which the polar law could only reach with a sharp turn.

Stuck (a goal unreachable without a planner). If p_v has stayed within
``stuck_distance`` of one point for ``stuck_time`` (jittering with the estimate
does not count as moving; turning θ_v by more than ``STUCK_TURN`` on the spot
does, since θ_v only turns towards the field's direction), or within ``loop_radius``
of one point for ``loop_time`` (circling in a trap), while
away from the goal and without coming ``stuck_distance`` closer to it than ever
before (a crawl through a narrow passage is progress), the governor reports ``stuck``: a local
minimum of the field
(a U-shaped trap), a goal inside an obstacle or outside the tightened bounds. It
keeps the robot where it is, safe.
"""

from __future__ import annotations

import dataclasses as dc
import functools
import math


from drake_nav.geometry import ObstacleSet
from drake_nav.governor.navigation_field import FieldTerms, NavigationField
from drake_nav.governor.parameters import GovernorParameters
from drake_nav.governor.safety_margin import Margins, SafetyMargin
from drake_nav.control import StabilizerGains, polar_control, wrap_angle

#: θ_v turned by more than this (rad) since the stuck test's anchor is progress:
#: θ_v only turns towards the field's direction, so the turn is bounded (≤ π).
STUCK_TURN = 0.5
#: The smallest fraction of a step tried after refusals.
MIN_STEP_SCALE = 1.0 / 16.0


@dc.dataclass(frozen=True)
class GovernorState:
    """What the governor remembers between updates.

    ``q_v`` the applied reference; ``margins`` and ``dsm`` Δ_T of it, measured from
    the estimate at the last update; ``latches`` the field's chosen directions
    ((obstacle index, ±1) pairs); ``goal`` the local goal they belong to; ``anchor``
    (x, y, θ, t) where and when q_v last moved, and ``loop_anchor`` (x, y, t) where
    and when it last left a disk of ``loop_radius``, for the stuck test;
    ``step_scale``
    the fraction of the step tried; ``braked`` whether the last update had to stop
    the robot; ``resting`` whether p_v stayed put in the last update; ``closest``
    p_v's smallest distance (m) to the goal so far, for the stuck test; ``velocity``
    the governor's estimate of the base's (v, ω) for a lagged prediction (the
    stabilizer's command through the prediction's lag model); ``field_terms`` the
    field's :class:`~drake_nav.governor.navigation_field.FieldTerms` of the last goal
    and obstacle set (the field keeps no cache of its own)."""

    q_v: tuple
    margins: Margins
    dsm: float
    latches: tuple = ()
    goal: tuple | None = None
    anchor: tuple = (0.0, 0.0, 0.0, 0.0)
    stuck: bool = False
    loop_anchor: tuple = (0.0, 0.0, 0.0)
    step_scale: float = 1.0
    braked: bool = False
    resting: bool = True
    closest: float = math.inf
    velocity: tuple = (0.0, 0.0)
    field_terms: FieldTerms | None = None

    def __deepcopy__(self, memo):
        # Immutable (frozen, of numbers and tuples): Drake clones the abstract state
        # at every update, and a real deep copy was ~5 % of a simulation's time.
        return self

    def __copy__(self):
        return self


class ReferenceGovernor:
    """The governor of a robot (:class:`~drake_nav.scenario.RobotModel`) in the
    workspace [``bounds_min``, ``bounds_max``], updated every ``period`` s.
    ``follow_path``: the goals are a planned path's waypoints (the field's
    path-following mode, released at the cruise clearance)."""

    def __init__(self, robot, bounds_min, bounds_max, *, period: float = 1 / 40,
                 params: GovernorParameters = GovernorParameters(),
                 gains: StabilizerGains = StabilizerGains(), follow_path: bool = False):
        self.params, self.gains, self.period = params, gains, float(period)
        self.safety = SafetyMargin(robot, bounds_min, bounds_max, params, gains)
        self.field = NavigationField(
            robot.radius, self.safety.lower, self.safety.upper, params,
            follow_path=follow_path, release_clearance=params.cruise_clearance(robot.v_max))

    def initial_state(self, pose, obstacles: ObstacleSet, position_std: float = 0.0,
                      time: float = 0.0) -> GovernorState:
        """q_v at the robot's pose, with its margins; finds the obstacles' close pairs
        for the field once, here rather than in the first update."""
        q_v = tuple(float(c) for c in pose)
        terms = self.field.terms(q_v[:2], obstacles)
        margins = self.safety.margins(pose, q_v, obstacles, position_std, (0.0, 0.0))
        return GovernorState(q_v, margins, margins.dsm(self.params),
                             anchor=(*q_v, float(time)),
                             loop_anchor=(*q_v[:2], float(time)), field_terms=terms)

    def update(self, state: GovernorState, pose, goal, obstacles: ObstacleSet,
               position_std: float = 0.0, time: float = 0.0) -> GovernorState:
        """One period: ``pose`` the estimate [x, y, θ], ``goal`` the local goal
        [x, y], ``position_std`` the estimate's position standard deviation (m)."""
        pose = (float(pose[0]), float(pose[1]), float(pose[2]))
        goal = (float(goal[0]), float(goal[1]))
        if goal != state.goal:  # a new goal: forget the directions and the stuck test
            state = dc.replace(state, latches=(), goal=goal, stuck=False,
                               anchor=(*state.q_v, float(time)),
                               loop_anchor=(*state.q_v[:2], float(time)), closest=math.inf)
        terms = self.field.terms(goal, obstacles, state.field_terms)
        if terms is not state.field_terms:
            state = dc.replace(state, field_terms=terms)
        x_v, y_v, theta_v = state.q_v
        # The margin of the robot's disk at the estimate, needed only where a
        # prediction's Δ_T is 0 (:meth:`_dsm`, rare): measured only when asked for.
        own = functools.partial(self.safety.own_margin, pose, obstacles, position_std)
        if (state.resting and (x_v, y_v) != goal
                and math.hypot(pose[0] - x_v, pose[1] - y_v) < self.gains.rho_stop):
            # The robot is in the terminal zone, whatever p_v within ρ_stop: leave from
            # where it is, not from a point beside it (if that is safe too).
            snapped = (*pose[:2], theta_v)
            if self._dsm(self.safety.margins(pose, snapped, obstacles, position_std,
                                             state.velocity), own) > 0.0:
                state = dc.replace(state, q_v=snapped)
        candidate, latches = self._candidate(state, pose, goal, obstacles, position_std)
        step_scale, braked = state.step_scale, False
        # The full step, else the turn alone (the robot may not yet face the way
        # to go), else hold.
        turn_only = (*state.q_v[:2], candidate[2])
        for trial in dict.fromkeys((candidate, turn_only)):
            if trial == state.q_v:
                continue
            margins = self.safety.margins(pose, trial, obstacles, position_std,
                                          state.velocity)
            if self._dsm(margins, own) > 0.0:
                q_v = trial
                if trial == candidate:
                    step_scale = min(1.0, 2.0 * step_scale)
                break
        else:
            step_scale = max(MIN_STEP_SCALE, 0.5 * step_scale)
            q_v = state.q_v
            prediction = self.safety.predict(pose, q_v, obstacles, position_std,
                                             state.velocity)
            margins = prediction.margins
            if prediction.violates_hard_limits:
                # The held reference would break a constraint itself (not only its
                # margin): stop the robot where it is — or, for a lagged base, where
                # it coasts to (τ v ahead along its heading; the polar law would
                # otherwise see the set-point behind it, α = π), if that is safe.
                q_v, braked = pose, True
                margins = self.safety.margins(pose, q_v, obstacles, position_std,
                                              state.velocity)
                ahead = self.safety.lag * state.velocity[0]
                if ahead > 0.0:
                    coast = (q_v[0] + ahead * math.cos(q_v[2]),
                             q_v[1] + ahead * math.sin(q_v[2]), q_v[2])
                    coasting = self.safety.margins(pose, coast, obstacles, position_std,
                                                   state.velocity)
                    if self._dsm(coasting, own) > 0.0:
                        q_v, margins = coast, coasting
        anchor, loop_anchor, stuck, closest = self._stuck_test(state, q_v, goal, time)
        velocity = state.velocity
        if self.safety.lag > 0:  # the base over the next period, under q_v's command
            velocity = self.safety.lagged(
                velocity, polar_control(*pose, *q_v, self.gains),
                self.period / self.params.step)
        return GovernorState(q_v, margins, self._dsm(margins, own), tuple(sorted(latches.items())),
                             goal, anchor, stuck, loop_anchor, step_scale, braked,
                             q_v[:2] == state.q_v[:2], closest, velocity, terms)

    def _dsm(self, margins: Margins, own) -> float:
        """Δ_T of a prediction. Where the map puts the robot itself within its obstacle
        margin (``own()`` ≤ 0, the margin of its disk at the estimate: a detection grew
        into it, or the estimate jumped), no prediction has a positive obstacle
        margin, since it starts there. A prediction that never comes closer to an
        obstacle than the robot is now (its obstacle margin is ``own()``, that of its
        first point) then has the Δ_T of its position and input margins: the robot
        may move, but only away from or along what it is too close to, until it is
        clear again (docs/design.md, "Recovery"). Not when the estimate's centre is
        inside an obstacle (``own()`` = −inf): the robot then stays stopped."""
        p = self.params
        dsm = margins.dsm(p)
        if dsm > 0.0:
            return dsm
        own = own()
        if not -math.inf < own <= 0.0 or margins.obstacle < own - 1e-12:
            return dsm
        return max(0.0, min(p.kappa_p * margins.position, p.kappa_u * margins.input))

    def _candidate(self, state, pose, goal, obstacles, position_std):
        """The stepped reference and the field's latches."""
        p = self.params
        x, y, theta = state.q_v
        (fx, fy), latches = self.field.evaluate(
            (x, y), goal, obstacles, dict(state.latches), heading=theta,
            extra=p.std_factor * position_std, terms=state.field_terms)
        to_goal = math.hypot(goal[0] - x, goal[1] - y)
        settle = min(1.0, to_goal / p.heading_settle_radius)
        norm = math.hypot(fx, fy)
        error = wrap_angle(math.atan2(fy, fx) - theta) if norm > 1e-9 else 0.0
        align = self._alignment(error)
        lead = math.hypot(pose[0] - x, pose[1] - y)  # the robot's distance from p_v (m)
        # Within ρ_stop of p_v the robot turns in place (the terminal law).
        in_place = lead < self.gains.rho_stop
        if lead < p.departure_radius and norm > 1e-9:
            # Leaving the robot: along a direction the robot faces too.
            align = min(align, self._alignment(wrap_angle(math.atan2(fy, fx) - pose[2])))
        align = 1.0 - settle * (1.0 - align)
        turn = settle * min(p.max_heading_rate, max(-p.max_heading_rate, p.heading_gain * error))
        # q_v's speed is capped: at a large Δ_T (at rest, κ_u Δu is tens of m/s) one
        # step would lead the robot by 0.1 m or more, a gap whose line of sight the
        # estimate's next jump turns (the polar law's ω grows as 1/ρ near the robot).
        # The cap is the tightened speed limit v_limit, or ``lead_speed_factor`` times
        # it while q_v leads by less than the cruise lead v_limit / k1 (where the polar
        # law's command reaches the limit): the lead the robot needs to cruise builds
        # sooner at a start and after a slow-down, a few centimetres per step.
        cap = self.safety.v_limit
        if lead < cap / self.gains.k1:
            cap *= p.lead_speed_factor
        ds = self.period * min(state.dsm, cap) * state.step_scale
        dx, dy = ds * align * fx, ds * align * fy
        if math.hypot(dx, dy) >= to_goal:
            x, y = goal
        else:
            x, y = x + dx, y + dy
        # θ_v never turns faster than the prediction lets the robot turn: with large κ
        # (the fast profile) Δ_T at rest reaches tens, and θ_v would jump by tenths of
        # a radian per period (the step would still be checked, but q_v must change
        # continuously, docs/design.md defect 5).
        # Nor past the field's direction: with a large Δ_T the discrete step
        # period · Δ_T · k_θ exceeds 1 and θ_v would overshoot it back and forth.
        # A robot turning in place follows the terminal law, whose ω limit has no
        # margin for the position's noise.
        omega = self.safety.terminal_omega_limit if in_place else self.safety.omega_limit
        limit = min(self.period * omega, abs(error))
        dtheta = min(limit, max(-limit, self._turn_scale(state, in_place) * turn))
        return (x, y, theta + dtheta), latches

    def _turn_scale(self, state, in_place: bool) -> float:
        """The step (s·m) that scales θ_v's turn: that of p_v, except where the robot
        turns in place (``in_place``: within ρ_stop of p_v): there turning θ_v moves the robot's
        disk nowhere, so neither the obstacle margin nor the position margin limits
        it, only the input margin does (a robot started a few centimetres off a wall
        or a bound would otherwise turn round at Δ_o or κ_p Δp × 2 rad/s, for a
        minute). The step is still checked by the prediction like any other."""
        dsm = state.dsm
        if in_place:
            p, m = self.params, state.margins
            dsm = max(dsm, p.kappa_u * m.input)
        return self.period * dsm * state.step_scale

    def _alignment(self, error: float) -> float:
        """c(e): 1 within ``alignment_free`` of the field's direction, 0 beyond
        ``alignment_cone``, linear in cos e between."""
        p = self.params
        lo, hi = math.cos(p.alignment_cone), math.cos(min(p.alignment_free, p.alignment_cone))
        if hi <= lo:
            return 1.0 if abs(error) < p.alignment_cone else 0.0
        return min(1.0, max(0.0, (math.cos(error) - lo) / (hi - lo)))

    def stalled(self, state: GovernorState, time: float) -> bool:
        """Whether p_v, away from its goal, has made no progress for ``stuck_time`` s at
        ``time`` (s): no new closest approach to the goal, and still within
        ``loop_radius`` of where it last made one. The stuck test's first sign, before
        its verdict: in a pocket of the field θ_v can keep turning, which the verdict
        counts as motion, until ``loop_time``."""
        if state.goal is None or state.q_v[:2] == state.goal:
            return False
        return time - state.loop_anchor[2] >= self.params.stuck_time

    def _stuck_test(self, state, q_v, goal, time):
        """(anchor, loop anchor, stuck, closest): stuck when, away from the goal, p_v
        has stayed within ``stuck_distance`` of a point for ``stuck_time`` (held,
        jittering with the estimate), or within
        ``loop_radius`` of a point for ``loop_time`` (circling in a trap). Coming
        ``stuck_distance`` closer to the goal than ever before (for this goal) is
        progress and restarts both clocks: a reference crawling through a narrow
        passage (a few cm/s where the obstacle margin is small) is slow, not stuck,
        while one circling in a trap never beats its best distance."""
        p = self.params
        anchor, loop = state.anchor, state.loop_anchor
        distance = math.hypot(goal[0] - q_v[0], goal[1] - q_v[1])
        closest = state.closest
        if distance < closest - p.stuck_distance or closest == math.inf:
            closest = distance
            anchor, loop = (*q_v, float(time)), (*q_v[:2], float(time))
        if (math.hypot(q_v[0] - anchor[0], q_v[1] - anchor[1]) > p.stuck_distance
                or abs(wrap_angle(q_v[2] - anchor[2])) > STUCK_TURN):
            # Moved, or turned θ_v on the spot to leave (defect 4: a robot started
            # inside δ_m turns round at the input margin's rate, slower than 10 s).
            anchor = (*q_v, float(time))
        if math.hypot(q_v[0] - loop[0], q_v[1] - loop[1]) > p.loop_radius:
            loop = (*q_v[:2], float(time))
        away = distance > 1e-6
        stuck = away and (time - anchor[3] >= p.stuck_time or time - loop[2] >= p.loop_time)
        return anchor, loop, stuck, closest
