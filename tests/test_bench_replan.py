"""``drake-nav bench replan --quick``: the JSON rows, lengths exact."""

import json

from drake_nav.cli import main


def test_bench_replan_quick(tmp_path):
    out = tmp_path / "replan.json"
    assert main(["bench", "replan", "--quick", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert [r["map"] for r in result["rows"]] == ["construction_site", "random_12_seed0"]
    for row in result["rows"]:
        assert row["cases"] == 2 and row["brute_force_cases"] == 1
        assert 0 < row["replan_ms_median"] <= row["replan_ms_p95"]
        assert row["rebuild_ms_median"] > 0 and row["speedup"] > 1
        assert row["max_length_rel_diff"] <= 1e-9
        assert row["max_length_rel_diff_brute_force"] <= 1e-9
        assert row["outcome"] == "exact"
    assert result["all_exact"] and set(result["goal"]) == {
        "target_replan_ms_median", "target_speedup", "met"}
