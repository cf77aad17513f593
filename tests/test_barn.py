"""BARN worlds as scenarios, and the challenge's metric (docs/results.md)."""

import json

import numpy as np
import pytest

from drake_nav.barn import barn_metric, load_barn_worlds, route_clearance
from drake_nav.errors import InputError
from drake_nav import MODELS_DIR

BARN_DEV = MODELS_DIR.parent.parent / "shared" / "benchmarks" / "barn" / "barn_dev.json"


@pytest.mark.skipif(not BARN_DEV.is_file(), reason="shared/benchmarks is not beside the repo")
def test_development_worlds_load():
    rules, worlds = load_barn_worlds(BARN_DEV)
    assert (rules.success_radius, rules.timeout) == (1.0, 100.0)
    assert len(worlds) == 200
    world = worlds[0]
    scenario = world.scenario
    assert scenario.robot_model.name == "jackal"
    assert scenario.start == [-2.25, 3.0, 1.57] and scenario.goals == [[-2.25, 13.0]]
    assert all(o.cylinder.radius == 0.075 and o.modelled for o in scenario.obstacles)
    assert scenario.goal_tolerance == 1.0 and scenario.time_limit == 100.0


@pytest.mark.parametrize(
    "time_s, expected",
    [(5.0, 0.5), (10.0, 0.5), (24.0, 0.25), (30.0, 0.2), (100.0, 0.125)],
)
def test_metric(time_s, expected):
    # Reference 12 m: t_opt = 6 s; the time is clipped to [12 s, 48 s].
    assert barn_metric(True, time_s, 12.0) == pytest.approx(expected)


def test_failure_scores_zero():
    assert barn_metric(False, 10.0, 12.0) == 0.0


def _write(tmp_path, data):
    path = tmp_path / "worlds.json"
    path.write_text(json.dumps(data))
    return path


WORLD = {"index": 3, "cylinder_radius": 0.075, "cylinders": [[-1.0, 6.0]],
         "start": [-2.25, 3.0, 1.57], "goal": [-2.25, 13.0], "reference_path_length": 10.0}


@pytest.mark.parametrize(
    "change, field",
    [({"cylinder_radius": -0.1}, "worlds[0].cylinder_radius"),
     ({"cylinders": [[0.0, float("nan")]]}, "worlds[0].cylinders"),
     ({"start": [0.0, 1.0]}, "worlds[0].start"),
     ({"goal": [-1.0, 6.0]}, "goals[0]"),
     ({"reference_path_length": 0}, "worlds[0].reference_path_length")],
)
def test_bad_worlds_are_rejected_naming_the_field(tmp_path, change, field):
    path = _write(tmp_path, {"success_radius_m": 1.0, "timeout_s": 100.0,
                             "worlds": [{**WORLD, **change}]})
    with pytest.raises(InputError) as caught:
        load_barn_worlds(path)
    assert caught.value.field == field and str(path) in str(caught.value)


def test_route_clearance_of_a_gap_in_a_wall(tmp_path):
    """A wall of touching cylinders across the bounds with one 1 m gap (centre to
    centre): the widest route keeps half the gap less the cylinder's and the Jackal's
    radii; a cylinder in the middle of the gap leaves no route for the Jackal (a
    negative clearance: a disk that much smaller would pass the two halves)."""
    import dataclasses as dc

    from drake_nav.scenario import Cylinder, Obstacle

    xs = [x for x in np.arange(-6.0, 1.51, 0.15) if abs(x + 2.25) > 0.5 + 1e-9]
    wall = [[float(x), 6.0] for x in xs] + [[-2.75, 6.0], [-1.75, 6.0]]
    path = _write(tmp_path, {"success_radius_m": 1.0, "timeout_s": 100.0,
                             "worlds": [{**WORLD, "cylinders": wall}]})
    _, (world,) = load_barn_worlds(path)
    assert route_clearance(world.scenario) == pytest.approx(0.5 - 0.075 - 0.333, abs=0.003)
    plug = Obstacle(cylinder=Cylinder([-2.25, 6.0], 0.075))
    closed = dc.replace(world.scenario, obstacles=[*world.scenario.obstacles, plug])
    assert route_clearance(closed) == pytest.approx(0.25 - 0.075 - 0.333, abs=0.003)


def test_not_a_worlds_file(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        load_barn_worlds(tmp_path / "none.json")
    (tmp_path / "x.json").write_text("{nope")
    with pytest.raises(InputError, match="not a JSON file"):
        load_barn_worlds(tmp_path / "x.json")


@pytest.mark.skipif(not BARN_DEV.is_file(), reason="shared/benchmarks is not beside the repo")
@pytest.mark.parametrize("index", [5, 25])
def test_barn_smoke_veshp_erg_reaches_the_goal_at_speed(index):
    """Two of the easier development worlds under the challenge's rules (Jackal,
    stop on collision, 1 m success radius): reached, no collision, and fast enough
    for the metric's cap (t ≤ 2 t_opt scores 0.5)."""
    from drake_nav.bench.barn import run_world

    _, worlds = load_barn_worlds(BARN_DEV)
    world = next(w for w in worlds if w.index == index)
    row = run_world(world, "veshp+erg")
    assert row["success"] and not row["collision"], row
    assert row["min_clearance_m"] > 0.0
    assert row["metric"] > 0.45, row
