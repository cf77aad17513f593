"""VESHP in the diagram: the planner system as an event source, the goal-request
port, and veshp+pd on the shipped scenarios."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from diagrams import METHODS, MakeNavigationDiagram
from diagrams.navigation import PD_CLEARANCE
from drake_nav.planning import VeshpPlanner
from drake_nav.scenario import load_scenario
from drake_nav.simulation import simulate
from drake_nav.systems import PlannerSystem


def test_veshp_methods_are_registered():
    assert "veshp+pd" in METHODS


def test_planner_system_plans_the_shortest_path_once_per_goal():
    scenario = load_scenario("lab_single_cube")
    planner = VeshpPlanner.from_scenario(scenario)
    system = PlannerSystem(planner)
    context = system.CreateDefaultContext()
    system.GetInputPort("goal").FixValue(context, [-4.0, 0.0])
    system.GetInputPort("pose").FixValue(context, [0.0, 0.0, np.pi])
    simulator = Simulator(system, context)
    simulator.Initialize()
    simulator.AdvanceTo(0.2)
    paths = system.planned_paths(simulator.get_context())
    assert len(paths) == 1
    assert paths[0] == planner.plan([0.0, 0.0], [-4.0, 0.0])
    assert 4.0 < paths[0].length < 5.0  # around the cube, not through it


def test_goal_request_port_replaces_the_goal_sequence():
    scenario = load_scenario("lab_two_cubes")
    diagram = MakeNavigationDiagram(scenario, "veshp+pd", goal_request=True)
    context = diagram.CreateDefaultContext()
    diagram.GetInputPort("goal_request").FixValue(context, [-3.0, 2.0])
    simulator = Simulator(diagram, context)
    simulator.Initialize()
    simulator.AdvanceTo(0.1)
    planner = diagram.GetSubsystemByName("planner")
    paths = planner.planned_paths(planner.GetMyContextFromRoot(simulator.get_context()))
    assert len(paths) == 1 and np.allclose(paths[0].waypoints[-1], [-3.0, 2.0])
    diagram.GetInputPort("goal_request").FixValue(simulator.get_mutable_context(), [2.0, 2.0])
    simulator.AdvanceTo(0.2)
    paths = planner.planned_paths(planner.GetMyContextFromRoot(simulator.get_context()))
    assert len(paths) == 2 and np.allclose(paths[1].waypoints[-1], [2.0, 2.0])


def test_veshp_pd_on_the_construction_site_is_collision_free():
    """The paper's Table 1 pattern without the unmodelled obstacle: the planned path
    keeps PD_CLEARANCE, and the PD robot stays within a few mm of it."""
    summary = simulate(load_scenario("construction_site"), "veshp+pd",
                       include_unmodelled=False).summary
    assert summary["reached_goal"] and not summary["collision"]
    assert summary["min_clearance_m"] > PD_CLEARANCE - 0.01
    assert 21.5 < summary["planned_length_m"] < 22.2
    assert summary["path_length_m"] == pytest.approx(summary["planned_length_m"], rel=0.02)


def test_veshp_pd_meets_the_unmodelled_obstacle():
    """The paper's Table 1: with the unmodelled bucket on the shortest path and unknown to
    the planner (oracle perception: only the governor would know it), the ungoverned
    robot hits it."""
    summary = simulate(load_scenario("construction_site"), "veshp+pd",
                       perception="oracle").summary
    assert summary["collision"]
