"""``drake-nav plan`` and ``drake-nav bench planner`` (docs/cli.md)."""

import json

import pytest

from drake_nav.cli import main
from test_cli import assert_exits_2_with_one_line


def test_plan_one_query(tmp_path):
    out = tmp_path / "plan.json"
    assert main(["plan", "construction_site", "--start", "-8", "-6", "--goal", "7", "-2",
                 "--json", str(out)]) == 0
    (answer,) = json.loads(out.read_text())
    assert set(answer) == {"length_m", "waypoints"}
    assert 21.5 < answer["length_m"] < 22.0
    assert answer["waypoints"][0] == [-8.0, -6.0] and answer["waypoints"][-1] == [7.0, -2.0]


def test_plan_a_queries_file_reports_each_failure(tmp_path):
    queries = tmp_path / "queries.json"
    queries.write_text(json.dumps([{"start": [-8, -6], "goal": [7, -2]},
                                   {"start": [1, -5], "goal": [7, -2]},
                                   {"start": [-8, -6], "goal": [-8, -5]}]))
    out = tmp_path / "answers.json"
    assert main(["plan", "construction_site", "--queries", str(queries),
                 "--json", str(out)]) == 0
    answers = json.loads(out.read_text())
    assert [sorted(a) for a in answers] == [["length_m", "waypoints"], ["error"],
                                            ["length_m", "waypoints"]]
    assert "inside obstacle container" in answers[1]["error"]
    assert answers[2]["length_m"] == pytest.approx(1.0)


@pytest.mark.parametrize("argv, message", [
    (["plan", "construction_site", "--start", "1", "-5", "--goal", "7", "-2"],
     "start: [1.0, -5.0] is inside obstacle container"),
    (["plan", "construction_site", "--start", "1", "2"], "give either --start"),
    (["plan", "construction_site"], "give either --start"),
    (["plan", "construction_site", "--queries", "/no/such/file.json"], "cannot be read"),
    (["plan", "no_such_site", "--start", "0", "0", "--goal", "1", "1"], "file not found"),
])
def test_plan_bad_input_exits_2_with_one_line(argv, message):
    assert_exits_2_with_one_line(argv, message)


@pytest.mark.parametrize("content, message", [
    ("{", "not valid JSON"),
    ('{"start": [0, 0]}', "expected a JSON list"),
    ('[{"start": [0, 0]}]', "[0]: expected"),
    ('[{"start": [0, "x"], "goal": [1, 1]}]', "[0].start: expected [x, y]"),
])
def test_plan_bad_queries_file(tmp_path, capsys, content, message):
    path = tmp_path / "q.json"
    path.write_text(content)
    assert main(["plan", "lab_single_cube", "--queries", str(path)]) == 2
    assert message in capsys.readouterr().err


def test_bench_planner_quick_smoke(tmp_path):
    out = tmp_path / "bench.json"
    assert main(["bench", "planner", "--quick", "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    assert report["all_lengths_agree"]
    assert report["extremitypathfinder_numba"]  # the test deps install its numba extra
    for row in report["maps"]:
        for name in ("veshp", "extremitypathfinder", "visibility_graph"):
            assert row[name]["median_query_ms"] > 0
            assert row[name]["max_relative_length_difference"] <= 1e-9
    for row in report["scale"]["rows"]:  # sizes 30 and 60 in their own processes
        assert row["peak_rss_mb"] >= row["baseline_rss_mb"] > 0
        assert row["median_query_ms"] > 0 and row["preprocess_s"] > 0
        assert row["checked_queries"] > 0 and row["lengths_agree"]
