"""The static part is saved to a file that cannot run code and loads back identical."""

import numpy as np
import pytest

from drake_nav.bench.maps import random_queries, random_rectangles
from drake_nav.planning import PlannerFileError, VeshpPlanner
from drake_nav.scenario import load_scenario


def test_round_trip_gives_identical_answers(tmp_path):
    obstacles = random_rectangles(15, 5, 20.0)
    planner = VeshpPlanner.build(obstacles, [0, 0], [20, 20], 0.3)
    path = tmp_path / "site.npz"
    planner.save(path)
    loaded = VeshpPlanner.load(path)
    with np.load(path, allow_pickle=False) as data:  # plain arrays only
        assert all(data[k].dtype != object for k in data.files)
    for start, goal in random_queries(15, 6, obstacles, 20.0, clearance=0.35):
        assert np.array_equal(loaded.plan(start, goal).waypoints,
                              planner.plan(start, goal).waypoints)
    assert loaded.fingerprint == planner.fingerprint


def test_load_checks_the_map(tmp_path):
    path = tmp_path / "site.npz"
    scenario = load_scenario("lab_two_cubes")
    VeshpPlanner.from_scenario(scenario).save(path)
    assert VeshpPlanner.load(path, scenario).plan([0, 0], [-5.5, -1.5]).length > 5.5
    with pytest.raises(PlannerFileError, match="another map") as refused:
        VeshpPlanner.load(path, load_scenario("lab_single_cube"))
    assert "corrupt" not in str(refused.value)
    with pytest.raises(PlannerFileError, match="another map"):
        VeshpPlanner.load(path, scenario, clearance=0.1)


@pytest.mark.parametrize("content", [b"not a zip file", b""])
def test_corrupt_files_are_refused(tmp_path, content):
    path = tmp_path / "bad.npz"
    path.write_bytes(content)
    with pytest.raises(PlannerFileError, match="bad.npz"):
        VeshpPlanner.load(path)


def test_an_unrelated_npz_is_refused(tmp_path):
    path = tmp_path / "other.npz"
    np.savez(path, a=np.arange(3))
    with pytest.raises(PlannerFileError, match="not a saved planner"):
        VeshpPlanner.load(path)


def test_a_pickled_array_is_refused(tmp_path):
    path = tmp_path / "pickled.npz"
    planner = VeshpPlanner.build([[[1, 1], [2, 1], [2, 2]]], [0, 0], [5, 5])
    planner.save(path)
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["labels"] = np.array([object()], dtype=object)
    np.savez(path, **arrays)
    with pytest.raises(PlannerFileError):
        VeshpPlanner.load(path)
