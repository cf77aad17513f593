"""A stalled governor's obstacles go to the planner (oracle perception; docs/design.md,
"Stuck: the planner is told"), and the planner weighs a start joined to a wider
margin against a narrower clearance's crawl."""

import dataclasses as dc
import math

import numpy as np
import pytest

from drake_nav.geometry import ObstacleSet
from drake_nav.governor import ReferenceGovernor
from drake_nav.planning import FallbackPlanner, FreeStartPlanner, Path
from drake_nav.planning.errors import InsideObstacleError
from drake_nav.scenario import Cylinder, Obstacle, load_scenario
from drake_nav.simulation import simulate
from drake_nav.sitegen import random_construction_site
from drake_nav.systems import ObstacleHandover
from planning_helpers import FixedPlanner

BUCKET = Obstacle(cylinder=Cylinder([1.0, 2.0], 0.3), modelled=False)


def _update(system, context, stalled: float, time: float):
    context.SetTime(time)
    system.GetInputPort("stalled").FixValue(context, [stalled])
    context.SetDiscreteState(system.EvalUniquePeriodicDiscreteUpdate(context))


def test_the_handover_gives_the_obstacles_once_the_governor_stalls():
    handover = ObstacleHandover([BUCKET], period=0.025)
    context = handover.CreateDefaultContext()
    detections = handover.GetOutputPort("detections")
    _update(handover, context, 0.0, 1.0)
    assert detections.Eval(context) == [] and handover.pending(context)
    _update(handover, context, 1.0, 2.0)
    assert handover.handed_over_at(context) == 2.0
    assert detections.Eval(context) == [BUCKET]
    context.SetTime(2.075)  # the planner, the selector and the governor pass it on
    assert handover.pending(context)
    context.SetTime(2.1)
    assert not handover.pending(context)
    _update(handover, context, 1.0, 3.0)  # once only: the map only grows
    assert handover.handed_over_at(context) == 2.0
    _update(handover, context, 0.0, 4.0)
    assert detections.Eval(context) == [BUCKET]


def test_the_governor_is_stalled_after_stuck_time_without_progress():
    robot = load_scenario("lab_single_cube").robot_model
    governor = ReferenceGovernor(robot, (-10, -10), (10, 10))
    state = governor.initial_state((0.0, 0.0, 0.0), ObstacleSet([]))
    held = dc.replace(state, goal=(3.0, 0.0), loop_anchor=(0.0, 0.0, 1.0))
    stuck_time = governor.params.stuck_time
    assert not governor.stalled(held, 1.0 + stuck_time - 0.01)
    assert governor.stalled(held, 1.0 + stuck_time)
    at_goal = dc.replace(held, goal=(0.0, 0.0))
    assert not governor.stalled(at_goal, 100.0)


@pytest.mark.parametrize("narrow_speed, expected", [(0.0, "joined"), (1.0, "narrow")])
def test_a_start_inside_the_wide_margin_is_joined_to_it_where_the_narrow_path_crawls(
        narrow_speed, expected):
    """The start lies inside the wide clearance's margin: its path joined to that
    margin (1 m aside first) against the narrow clearance's from the start itself."""
    joined = Path([[0.0, 0.0], [0.0, -1.0], [10.0, -1.0]])
    narrow = Path([[0.0, 0.0], [10.0, -1.0]])
    wide = FreeStartPlanner(FixedPlanner(InsideObstacleError("inside", field="start")),
                            FixedPlanner(joined))
    planners = {0.5: wide, 0.1: FixedPlanner(narrow)}
    planner = FallbackPlanner(planners.__getitem__, [0.5, 0.1],
                              speed=lambda c: 1.0 if c > 0.2 else narrow_speed)
    assert planner.plan([0.0, 0.0], [10.0, -1.0]) == {"joined": joined,
                                                      "narrow": narrow}[expected]


def test_an_oracle_pocket_is_left_by_replanning_round_what_the_governor_knows():
    """Random site 0 with the oracle: the planner does not know the bucket on its
    route, which closes the way with a column (1.18 m apart) and pallets (0.6 m); the
    field's detour ends in the pocket beside the column. Stalled there, the governor's
    obstacles go to the planner, which replans from q_v round them."""
    scenario = random_construction_site(0)
    result = simulate(scenario, "veshp+erg", seed=0, perception="oracle", time_limit=90.0)
    summary = result.summary
    assert summary["outcome"] == "reached" and summary["replans"] >= 1, summary
    assert summary["constraint_violations"] == 0 and not summary["collision"]
    bucket = next(o for o in scenario.obstacles if not o.modelled)
    last = np.asarray(result.paths[-1].waypoints)
    assert ObstacleSet([bucket]).clearance(last[1:-1], scenario.robot_model.radius).min() > 0.1
    assert math.isfinite(summary["time_s"])


def test_with_the_laser_a_stalled_governor_gets_a_path_at_a_wider_clearance():
    """Random site 69 with the laser, realistic plant: the grown bucket closes the way
    west, and the one path left keeps 0.179 m; at a corner between a building and the
    yard's tightened bound the reference stalls (its obstacle margin, less 3 σ, is
    spent). The planner then replans from q_v on the clearances wider than 0.179 m,
    and the robot gets there (before: the run ended `stuck` at 46.5 s)."""
    scenario = random_construction_site(69)
    result = simulate(scenario, "veshp+erg", seed=69, perception="lidar", plant="realistic")
    summary = result.summary
    assert summary["outcome"] == "reached", summary
    assert summary["constraint_violations"] == 0 and not summary["collision"]
    radius = scenario.robot_model.radius
    known = ObstacleSet([o for o in scenario.obstacles if o.modelled] + result.detections)
    narrowest = [float(known.clearance(p.waypoints[1:-1], radius).min()) for p in result.paths]
    assert min(narrowest[:3]) < 0.18 < narrowest[-1]  # the last path is wider
