"""The navigation field ρ_NF(p_v, r) of the governor (paper §4.2.1, docs/design.md).

The field gives the direction in which the applied reference's position p_v may
move towards the local goal r; the dynamic safety margin Δ_T gives the speed
(``drake_nav.governor.reference_governor``), and every step is *checked* by the
prediction there, so no rule below is needed for safety: each one is there for
liveness, and each is justified by an equation of the paper or a defect of docs/design.md.
Distances are clearances d: the signed distance from the robot's disk at p_v to the
exact obstacle (cylinder or polygon, from :class:`~drake_nav.geometry.ObstacleSet`),
less ``std_factor`` standard deviations of the estimate; for a wall, the distance to
the position bound tightened as in the safety margin.

    F = a + Σ_i b_i n_i + Σ_i w_i (s_i ‖a‖ − a·t_i) t_i,   ρ_NF = F / max(1, ‖F‖)

The paper's field (``erg``):

* attraction (17): a = (r − p_v) / max(‖r − p_v‖, η).
* radial repulsion (19–20) of every obstacle and wall within the influence clearance
  ε, along its outward normal n_i: b_i = 1 − s², s = (d_i − δ_m,i)/(ε − δ_m,i), from 0
  at ε to 1 at the cancellation clearance δ_m,i (the paper's linear b reaches 1 at δ;
  see defects 2 and 4 for the shape and the end point).
* rotational field (21–23) of every obstacle within the vortex clearance ε*: t_i = n_i
  turned by +90°, s_i = ±1 the direction (defect 3). It replaces the attraction's
  tangential part a·t_i by ‖a‖ along s_i t_i — the paper's field "perpendicular to the
  line connecting the robot and the obstacle" — with the weight w_i = min(1, b_i /
  (−a·n_i)), as far as the radial part cancels the attraction (22: it acts "where
  radial-attractive cancellation occurs"), faded in as the attraction turns into the
  obstacle (the paper's α: a·n_i from +0.2 to −0.2, so an obstacle the attraction
  leads away from has no vortex), and faded out as the goal, if the robot can stop
  there, comes nearer to p_v than the obstacle (‖r − p_v‖ − d_i from 0.3 m to 0:
  then the obstacle is not between them and there is nothing to cancel).
  Walls repel but have no vortex (the paper's δ_wall: a straight wall cannot be
  gone round).

The fixes of docs/design.md, and nothing else:

1. ε = 0.9 m (influence) and ε* = 0.7 m (vortex zone), the paper's numbers with the
   names swapped so that ε* ∈ (0, ε); δ_m = 0.15 m, δ (``obstacle_margin``, the
   safety margin of the prediction, the paper's δ_wall) = 0.05 m, and the robot's
   radius is its circumscribed radius (0.6 m for the Husky), all in
   :class:`~drake_nav.governor.parameters.GovernorParameters`, which rejects any
   order other than δ < δ_m < ε* < ε.
2. No cancellation at the vortex boundary: b(ε*) = 1 − ((ε* − δ_m)/(ε − δ_m))² = 0.46
   < 1, so attraction and repulsion cannot cancel outside δ_m, and inside ε* the
   rotational part is at least b: with the goal straight behind an obstacle,
   F = (b − 1) n + s b t, never zero.
3. No chattering: the direction s_i is chosen once, when p_v enters the vortex zone
   with the attraction pointing into the obstacle, and latched until p_v leaves the
   influence zone or the goal changes (hysteresis). For ``erg`` alone (no planner)
   it is chosen *globally*, as docs/design.md allows: the field itself is rolled out from
   p_v for both directions (``lookahead_length`` metres) and the direction whose
   roll-out reaches the goal, or ends nearer to it, wins (a roll-out that stalls
   loses); roll-outs within ``TIE_TOLERANCE`` are a tie, broken by the local rule —
   the side the attraction leans to, then the side θ_v faces, then counter-clockwise
   (deterministic even at exact symmetry). Two obstacles closer together than the
   field lets p_v pass — 2 (r + extra) + δ_m,i + δ_m,j (:meth:`NavigationField.blocked`)
   — are one obstacle for this choice: one entering the vortex zone next to a latched
   blocked neighbour takes its direction (a chattering between two vortices that
   drive p_v into each other's pocket is the same defect). The relation is direct,
   not transitive, so a doorway between two partitions joined through the walls is
   gone through. Behind a planner the path has chosen the side already, and the
   local rule alone is used (no roll-outs, no chaining).
4. No deadlock: the radial magnitude reaches 1 at δ_m,i and grows by ``STIFFNESS``
   per δ_m − δ below it, so at δ_m,i F·n_i = a·n_i + 1 ≥ 0 and p_v stops short of δ:
   a reference at rest always has a positive obstacle margin, and whenever Δ_T falls
   to 0 in a transient the robot settles and Δ_T becomes positive again. A goal
   whose own clearance is below δ_m would be unreachable with this rule, so
   δ_m,i = min(δ_m, (d_i(r) + δ)/2), halfway between the goal's clearance and δ —
   unless the robot cannot stop at r at all (d_i(r) ≤ δ: a waypoint an unmodelled
   obstacle covers), where p_v is kept δ_m off as from any other obstacle.
5. θ_v is designed in ``reference_governor`` (it turns continuously towards the
   direction of this field, at a rate governed by Δ_T, and settles at the goal).

Following a planned path (``follow_path``, ``veshp+erg``). The local goal r is the
next waypoint of the current shortest path, which the planner keeps (with every
obstacle the stack knows modelled or detected) at least δ_m + 5 mm from every
obstacle, swept by the robot's disk; the planner replans from q_v when a detection
blocks it. The repulsion's purpose in (19–23) — to keep p_v off obstacles the
attraction drives it into — is then served by the path itself, and the full field
would only bend p_v off the path (every obstacle within ε repels) and hold it off
waypoints on inflated corners. So behind a planner:

* an obstacle is *engaged* — acts with its full radial and rotational terms, as
  above — only when it is not in the planner's map (``modelled`` False: with
  ``--perception oracle`` an unmodelled obstacle; with ``lidar`` a detection, which
  is in the way only until the replan plans round it) and it is in the way: the straight way from
  p_v to r, swept by the
  disk, comes closer to it than δ_m,i (:meth:`NavigationField.clear_way`). A modelled
  obstacle is never engaged: the path was planned round it. Once engaged (its
  direction latched) an obstacle is released when the way keeps
  ``release_clearance`` (the cruise clearance, capped at r's own clearance): the
  hysteresis of defect 3, which also lets p_v rejoin the path on a way the obstacle
  margin does not slow;
* every other obstacle acts only below its δ_m,i, with the stiff part of the radial
  term alone (0 at δ_m,i, continuous): defect 4's rule that p_v never goes much
  closer than δ_m, so a detour round an engaged obstacle cannot drive p_v into its
  neighbour (a path never comes that close to a known obstacle, so it is not felt
  along one);
* the walls (the tightened bounds) likewise act only near their δ_m: from 0 at
  (1 + ``WALL_BAND``) δ_m (capped at r's own clearance) to 1 at δ_m, continuously,
  so a path along the bounds is not pushed off.
"""

from __future__ import annotations

import dataclasses as dc
import math

from drake_nav import kernels
from drake_nav.geometry import BOX_SLACK, ObstacleSet
from drake_nav.governor.parameters import GovernorParameters

#: |a·t| below which the attraction does not tell a side (local rule, defect 3).
SIDE_THRESHOLD = 0.05
#: The rotational field fades in as a·n goes from +INWARD_BAND to −INWARD_BAND.
INWARD_BAND = 0.2
#: A goal nearer to p_v than the obstacle's clearance cannot be blocked by it: the
#: rotational field fades out as ‖r − p_v‖ − d falls from GOAL_RAMP (m) to 0.
GOAL_RAMP = 0.3
#: Growth of the radial magnitude below the cancellation clearance δ_m, per δ_m − δ
#: of clearance: 1/8 of the way from δ_m to δ it is 2, enough to hold the attraction
#: (1) off; each further obstacle pushing p_v closer costs another 1/8.
STIFFNESS = 8.0
#: Following a path, a wall's radial term grows from 0 to 1 as the clearance falls
#: from (1 + WALL_BAND) δ_m to δ_m (continuously: a term switched on at δ_m made the
#: field's direction jump there and the reference stall along the bounds).
WALL_BAND = 1.0
#: A latched obstacle is released once the way keeps the release clearance, capped at
#: r's own clearance less this (m): the way ends at r, so it can never keep more than
#: r's clearance, and without the slack rounding (or p_v a hair inside r's clearance)
#: kept the obstacle engaged, its radial term holding p_v off r at a crawl.
RELEASE_SLACK = 0.01
#: Roll-outs whose costs differ by less than this (m) are a tie.
TIE_TOLERANCE = 0.3


@dc.dataclass(frozen=True, eq=False)
class FieldTerms:
    """What the field needs of a goal r and an obstacle set, computed once for both
    (:meth:`NavigationField.terms`) and kept by the caller (the governor: in its
    abstract state), never by the field. ``key`` (r_x, r_y, the set's fingerprint);
    per obstacle, ``goal_clearance`` (its signed distance from r less the robot radius,
    m), ``close`` (its close pairs: ``close.pairs()`` is {neighbour: gap (m)} per
    obstacle, found on first use) and ``planned`` (whether
    the planner planned round it: ``modelled``); ``goal_walls`` the four tightened
    bounds' (clearance (m), n_x, n_y) at r. Immutable."""

    key: tuple
    goal_clearance: tuple
    goal_walls: tuple
    close: object
    planned: tuple

    def __deepcopy__(self, memo):
        return self  # immutable: pydrake copies abstract state at every update


class _ClosePairs:
    """The close pairs of one obstacle set for one field, found when first asked
    (:meth:`NavigationField._pairs`): a pure function of the set, so the value may be
    shared by copies of the terms that hold it."""

    def __init__(self, field: "NavigationField", obstacles: ObstacleSet):
        self._field, self._obstacles, self._pairs = field, obstacles, None

    def pairs(self) -> tuple:
        """Per obstacle, {neighbour: gap (m)}."""
        if self._pairs is None:
            self._pairs = self._field._pairs(self._obstacles)
            self._field = self._obstacles = None
        return self._pairs


class NavigationField:
    """The field for a robot of ``radius`` (m) in the tightened workspace
    [``lower``, ``upper``] (m). ``follow_path``: only obstacles in the way to r act
    (see the module docstring), released at ``release_clearance`` (m).

    :meth:`evaluate` returns the field at p_v and the updated latches: a dict
    {obstacle index: +1 (counter-clockwise) or −1}, which the caller keeps, as it keeps
    the :class:`FieldTerms` of its goal: the field itself holds no state and no cache.
    """

    def __init__(self, radius: float, lower, upper,
                 params: GovernorParameters = GovernorParameters(), *,
                 follow_path: bool = False, release_clearance: float = 0.0):
        self.radius = float(radius)
        self.follow_path = bool(follow_path)
        self.release_clearance = float(release_clearance)
        self.lower = (float(lower[0]), float(lower[1]))
        self.upper = (float(upper[0]), float(upper[1]))
        self.params = params
        kernels.load_governor()  # the compiled loops, if any, ready now

    # -- per goal ---------------------------------------------------------------

    def terms(self, goal, obstacles: ObstacleSet, previous: FieldTerms | None = None
              ) -> FieldTerms:
        """The :class:`FieldTerms` of ``goal`` [x, y] (m) and ``obstacles``:
        ``previous`` itself if it is for both, its per-set part reused if it is for
        the same set (the close pairs are found once per obstacle set: the gaps that
        can matter, below 2 (radius + ε), vectorised in
        :meth:`~drake_nav.geometry.ObstacleSet.close_pairs`; behind a planner only
        when :meth:`blocked` first asks, which the field never does there: a detection
        changes the set up to once a scan)."""
        key = (float(goal[0]), float(goal[1]), obstacles.fingerprint)
        if previous is not None and previous.key == key:
            return previous
        if previous is not None and previous.key[2] == key[2]:
            close, planned = previous.close, previous.planned
        else:
            close, planned = _ClosePairs(self, obstacles), tuple(
                bool(getattr(o, "modelled", True)) for o in obstacles.obstacles)
            if not self.follow_path:  # the chaining rule (defect 3) asks every update
                close.pairs()
        gx, gy = key[0], key[1]
        clearance = tuple(d - self.radius for d in obstacles.signed_distances_at(
            (gx, gy), range(len(obstacles))))
        return FieldTerms(key, clearance, self._walls(gx, gy), close, planned)

    def _pairs(self, obstacles: ObstacleSet) -> tuple:
        """Per obstacle, {neighbour: gap (m)} of its close pairs."""
        close = [{} for _ in range(len(obstacles))]
        if len(obstacles) > 1:
            for i, j, gap in zip(*obstacles.close_pairs(
                    2.0 * (self.radius + self.params.influence))):
                close[int(i)][int(j)] = close[int(j)][int(i)] = float(gap)
        return tuple(close)

    def blocked(self, terms: FieldTerms, i: int, j: int, extra: float = 0.0) -> bool:
        """Whether p_v cannot pass between obstacles ``i`` and ``j`` for the current
        goal: the field keeps it δ_m,i from one and δ_m,j from the other (its
        cancellation clearances, the radial part's full strength), so the gap must
        be at least 2 (radius + ``extra``) + δ_m,i + δ_m,j — what the field allows,
        not what the prediction's smaller margin δ would. Such neighbours share a
        vortex direction; a passable gap (a doorway) is gone through."""
        gap = terms.close.pairs()[i].get(j)
        if gap is None:
            return False
        need = (2.0 * (self.radius + extra) + self._dm(terms, i, extra)
                + self._dm(terms, j, extra))
        return gap < need

    def _dm(self, terms: FieldTerms, i: int, extra: float) -> float:
        return self.cancellation(terms.goal_clearance[i] - extra, self.params.obstacle_margin)

    def _reachable(self, terms: FieldTerms, i: int, extra: float) -> bool:
        """Whether the robot can stop at r as far as obstacle ``i`` goes (d(r) > δ)."""
        return terms.goal_clearance[i] - extra > self.params.obstacle_margin

    def _walls(self, x, y):
        """(clearance, n_x, n_y) of the four tightened bounds."""
        (lx, ly), (ux, uy) = self.lower, self.upper
        return ((x - lx, 1.0, 0.0), (ux - x, -1.0, 0.0), (y - ly, 0.0, 1.0), (uy - y, 0.0, -1.0))

    def cancellation(self, goal_clearance: float, margin: float) -> float:
        """δ_m,i for an obstacle (``margin`` δ) or a wall (``margin`` 0) at
        ``goal_clearance`` from r (defect 4): min(δ_m, (d(r) + margin)/2), or δ_m
        where the robot cannot stop at r at all (an obstacle with d(r) ≤ δ)."""
        if margin > 0.0 and goal_clearance <= margin:
            return self.params.cancellation
        return max(0.0, min(self.params.cancellation, 0.5 * (goal_clearance + margin)))

    # -- the field ----------------------------------------------------------------

    def evaluate(self, p_v, goal, obstacles: ObstacleSet, latches: dict, *,
                 heading: float = 0.0, extra: float = 0.0, lookahead: bool = True,
                 terms: FieldTerms | None = None):
        """(F_x, F_y) at ``p_v`` (‖F‖ ≤ 1) and the updated latches. ``heading``: θ_v,
        for the tie-break; ``extra``: the uncertainty margin (m) taken off every
        clearance; ``lookahead``: choose new directions by roll-outs (else by the
        local rule); ``terms``: the goal's and the set's :class:`FieldTerms` (computed
        here if they are not for them)."""
        terms = self.terms(goal, obstacles, terms)
        x, y = float(p_v[0]), float(p_v[1])
        reach = self.radius + extra + self.params.influence
        # Python ints: the field indexes tuples and dicts by them, and keys the latches.
        candidates = obstacles.near((x, y), (x, y), reach).tolist() if len(obstacles) else ()
        latches = dict(latches)
        decide = (self._decide_by_lookahead if lookahead and not self.follow_path
                  else None)
        context = (float(goal[0]), float(goal[1]), obstacles, extra, candidates, terms)
        fx, fy, _ = self._field(x, y, context, latches, math.cos(heading),
                                   math.sin(heading), decide)
        return (fx, fy), latches

    def _field(self, x, y, context, latches, hx, hy, decide):
        """(F_x, F_y, the smallest clearance less its safety margin) at (x, y);
        updates ``latches`` in place. ``decide(i, x, y, latches, hx, hy, context,
        sides)`` chooses a new direction (None: the local rule)."""
        gx, gy, obstacles, extra, candidates, terms = context
        p = self.params
        eps = p.influence
        steep = p.cancellation - p.obstacle_margin
        ax, ay = gx - x, gy - y
        to_goal = math.hypot(ax, ay)
        scale = 1.0 / max(to_goal, p.eta)
        ax, ay = ax * scale, ay * scale
        attraction = math.hypot(ax, ay)
        fx, fy = ax, ay
        lowest = math.inf
        walls = []
        # Where a wall's term ends at the farthest (the band's end from δ_m ≥ inner).
        felt = p.cancellation * (1.0 + WALL_BAND) if self.follow_path else eps
        for (d, nx, ny), (d_goal, _, _) in zip(self._walls(x, y), terms.goal_walls):
            d -= extra
            lowest = min(lowest, d)
            if d >= felt:
                continue
            inner = self.cancellation(d_goal - extra, 0.0)
            # Following a path, a wall is felt only near its δ_m: over a band of
            # WALL_BAND δ_m that ends before r's own clearance, so r stays outside it.
            outer = (min(inner * (1.0 + WALL_BAND), d_goal - extra)
                     if self.follow_path else eps)
            if d < outer:
                walls.append((d, nx, ny, inner, outer))
        near = []
        boxes = obstacles.box_rows() if len(obstacles) else None
        reach = self.radius + extra + eps
        for i in candidates:
            box = boxes[i]
            if x < box[0] - reach or x > box[2] + reach or y < box[1] - reach or y > box[3] + reach:
                continue
            sd, nx, ny = obstacles.distance_and_normal_at(x, y, i)
            d = sd - self.radius - extra
            if d < eps:
                near.append((i, d, nx, ny))
                lowest = min(lowest, d - p.obstacle_margin)
        engaged, aside = near, []
        if self.follow_path:
            engaged = []
            planned = terms.planned
            for o in near:
                clear = planned[o[0]] or self.clear_way(terms, obstacles, x, y, gx, gy,
                                                         o[0], extra, o[0] in latches)
                (aside if clear else engaged).append(o)
        for d, nx, ny, inner, outer in walls:
            b = _profile(d, outer, inner, steep)
            fx, fy = fx + b * nx, fy + b * ny
        seen = set()
        shared = (ax, ay, attraction, to_goal, x, y, hx, hy, context, latches, decide, seen)
        for i, d, nx, ny in engaged:
            dfx, dfy = self._obstacle_term(i, d, nx, ny, *shared)
            fx, fy = fx + dfx, fy + dfy
        for i, d, nx, ny in aside:
            # Not in the way (behind a planner): only defect 4's stiff part below
            # δ_m,i (at most δ_m), so a detour cannot drive p_v into an obstacle beside it.
            if d >= p.cancellation:
                continue
            dm = self._dm(terms, i, extra)
            if d < dm:
                b = STIFFNESS * (dm - d) / steep
                fx, fy = fx + b * nx, fy + b * ny
        for i in [i for i in latches if i not in seen]:
            del latches[i]  # left the influence zone: released
        norm = math.hypot(fx, fy)
        if norm > 1.0:
            fx, fy = fx / norm, fy / norm
        return fx, fy, lowest

    def _obstacle_term(self, i, d, nx, ny, ax, ay, attraction, to_goal, x, y, hx, hy,
                       context, latches, decide, seen):
        """Obstacle ``i``'s radial and rotational terms at clearance ``d`` with outward
        normal n; updates ``latches`` and ``seen``."""
        extra, terms = context[3], context[5]
        p = self.params
        eps, eps_v = p.influence, p.vortex
        seen.add(i)
        b = _profile(d, eps, self._dm(terms, i, extra), p.cancellation - p.obstacle_margin)
        fx, fy = b * nx, b * ny
        inward = -(ax * nx + ay * ny)
        # A blocked neighbour of a latched obstacle is followed in its direction
        # whatever the attraction: the neighbour's vortex drives p_v into it.
        chained = (not self.follow_path and (d < eps_v or i in latches) and
                   next((s for j, s in latches.items() if j != i
                         and self.blocked(terms, i, j, extra)), None))
        if chained or ((d < eps_v or i in latches) and inward > -INWARD_BAND):
            tx, ty = -ny, nx
            side = latches.get(i) or chained
            if not side:
                sides = (ax * tx + ay * ty, hx * tx + hy * ty)
                side = (self._local_rule(*sides) if decide is None
                        else decide(i, x, y, latches, hx, hy, context, sides))
            latches[i] = side
            # Replace the attraction's tangential part by |a| along the chosen
            # direction, as far as the radial part holds p_v off (b / (−a·n)),
            # faded in as a turns inwards (unless chained) and out near the goal.
            weight = ((1.0 if chained else
                       min(1.0, (inward + INWARD_BAND) / (2 * INWARD_BAND)))
                      * min(1.0, b / max(inward, INWARD_BAND))
                      * (max(0.0, min(1.0, (to_goal - d) / GOAL_RAMP))
                         if self._reachable(terms, i, extra) else 1.0))
            along = weight * (side * attraction - (ax * tx + ay * ty))
            fx, fy = fx + along * tx, fy + along * ty
        return fx, fy

    def clear_way(self, terms: FieldTerms, obstacles: ObstacleSet, x, y, gx, gy, i,
                  extra=0.0, latched=False) -> bool:
        """Whether obstacle ``i`` leaves the straight way from p_v = (x, y) to the goal
        clear (``follow_path``: the field then ignores it): the robot's disk swept
        along the segment stays its cancellation clearance δ_m,i from it, or, once
        the field goes round it (``latched``), ``release_clearance`` (capped at the
        goal's own clearance from it, less ``RELEASE_SLACK``): a hysteresis, so that
        p_v leaves the obstacle
        on a way clear enough not to slow it (a way grazing it at δ_m would)."""
        need = self._dm(terms, i, extra)
        if latched:
            need = max(need, min(self.release_clearance,
                                 terms.goal_clearance[i] - extra - RELEASE_SLACK))
        # The way's bounding box's distance from the obstacle's bounds the gap from
        # below: an obstacle that far off leaves the way clear, whatever the exact gap.
        gap = obstacles.box_distance(i, (min(x, gx), min(y, gy)),
                                     (max(x, gx), max(y, gy))) - BOX_SLACK
        if gap - self.radius - extra < need:
            gap = obstacles.segment_distance(x, y, gx, gy, i)
        return gap - self.radius - extra >= need

    @staticmethod
    def _local_rule(attraction_side: float, heading_side: float) -> int:
        """+1 (counter-clockwise) or −1: the side the attraction leans to, else the
        side the heading faces, else counter-clockwise."""
        if abs(attraction_side) > SIDE_THRESHOLD:
            return 1 if attraction_side > 0 else -1
        if abs(heading_side) > 1e-9:
            return 1 if heading_side > 0 else -1
        return 1

    # -- choosing a direction by roll-outs (defect 3) ------------------------------

    def _decide_by_lookahead(self, index, x, y, latches, hx, hy, context, sides) -> int:
        costs = {side: self.rollout(context, x, y, {**latches, index: side}, hx, hy)
                 for side in (1, -1)}
        if abs(costs[1] - costs[-1]) > TIE_TOLERANCE:
            return 1 if costs[1] < costs[-1] else -1
        return self._local_rule(*sides)

    def rollout(self, context, x, y, latches, hx, hy):
        """The cost of following the field from (x, y) with
        ``latches``. The cost is the length travelled if it reaches the goal within
        ``lookahead_length``; else that length plus the remaining distance to the
        goal, plus the length again if it stalls: the field vanishes, p_v circles, or
        p_v is pulled where the robot does not fit (a clearance below the safety
        margin: the governor would stop there)."""
        gx, gy, obstacles, extra, _, terms = context
        p = self.params
        h, steps = p.lookahead_step, max(1, round(p.lookahead_length / p.lookahead_step))
        latches = dict(latches)
        window = max(2, round(1.0 / h))  # stall test over the last metre
        reach = window * h + self.radius + extra + p.influence
        trail = [(x, y)]
        for k in range(steps):
            if k % window == 0:  # the obstacles the next metre can meet
                candidates = (obstacles.near((x, y), (x, y), reach).tolist()
                              if len(obstacles) else ())
                context = (gx, gy, obstacles, extra, candidates, terms)
            remaining = math.hypot(gx - x, gy - y)
            if remaining <= h:
                return k * h + remaining
            fx, fy, lowest = self._field(x, y, context, latches, hx, hy, None)
            norm = math.hypot(fx, fy)
            if norm < 1e-3 or lowest < 0.0:
                return 2 * p.lookahead_length + remaining  # stalled or blocked
            hx, hy = fx / norm, fy / norm
            x, y = x + h * hx, y + h * hy
            trail.append((x, y))
            if k >= window and math.dist(trail[-1], trail[-1 - window]) < 0.3 * window * h:
                # circling
                return 2 * p.lookahead_length + math.hypot(gx - x, gy - y)
        return p.lookahead_length + math.hypot(gx - x, gy - y)


def _profile(d: float, outer: float, inner: float, steep: float) -> float:
    """0 at clearance ``outer``, 1 at ``inner``: 1 − s², s = (d − inner) / (outer −
    inner), so the field is felt early and flattens out at ``inner``; below ``inner``
    it grows by ``STIFFNESS`` per ``steep`` (m, δ_m − δ) of clearance lost, so that the
    attraction and the other obstacles' terms together cannot push p_v far past it."""
    if d >= outer:
        return 0.0
    if d <= inner:
        return 1.0 + STIFFNESS * (inner - d) / steep
    s = (d - inner) / (outer - inner)
    return 1.0 - s * s
