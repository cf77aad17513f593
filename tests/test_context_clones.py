"""All state lives in the Context: one diagram drives two contexts, stepped interleaved,
and both give the same logs as a context stepped alone (no system keeps state, or a
cache keyed by it, in Python attributes)."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from diagrams import MakeNavigationDiagram
from drake_nav.scenario import load_scenario


def _logs(diagram, context):
    return {name: diagram.GetSubsystemByName(name).FindLog(context).data().copy()
            for name in ("pose_log", "reference_log", "command_log")}


@pytest.mark.parametrize("method, perception", [("veshp+erg", "lidar"), ("erg", "oracle"),
                                                ("veshp+pd", "lidar")])
def test_two_contexts_stepped_interleaved_match_one_stepped_alone(method, perception):
    scenario = load_scenario("construction_site")
    diagram = MakeNavigationDiagram(scenario, method, perception=perception)
    context = diagram.CreateDefaultContext()
    first = Simulator(diagram, context.Clone())
    second = Simulator(diagram, context.Clone())
    alone = Simulator(diagram, context)
    for simulator in (first, second, alone):
        simulator.Initialize()
    for k in range(1, 41):  # 8 s in 0.2 s slices, alternating between the two
        first.AdvanceTo(0.2 * k)
        second.AdvanceTo(0.2 * k)
    alone.AdvanceTo(8.0)
    a, b, c = (_logs(diagram, s.get_context()) for s in (first, second, alone))
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
        np.testing.assert_array_equal(a[name], c[name], err_msg=name)
    assert np.ptp(a["pose_log"][0]) > 1.0  # the robot moved
