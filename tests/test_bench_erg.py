"""``drake-nav bench erg``: the docs/cli.md keys (``--quick``), and the scenario runs."""

import json

from drake_nav.bench.erg import scenario_rows
from drake_nav.cli import main


def test_bench_erg_quick(tmp_path):
    out = tmp_path / "erg.json"
    assert main(["bench", "erg", "--quick", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    for key in ("erg_step_ms_median", "erg_step_ms_p95", "erg_step_ms_median_10",
                "erg_step_ms_p95_10", "erg_step_ms_median_300", "erg_step_ms_p95_300",
                "erg_first_update_ms_max", "nmpc_step_ms_median", "nmpc_step_ms_p95"):
        assert result[key] > 0
    assert result["ratio_median"] == (result["nmpc_step_ms_median"]
                                      / result["erg_step_ms_median"])
    assert "scenarios" not in result  # --quick: no scenario runs


def test_scenario_rows_time_both_controllers_on_the_same_run():
    rows = scenario_rows(methods=("veshp+erg", "veshp+nmpc"), runs=(("lab_two_cubes", True),))
    assert [r["method"] for r in rows] == ["veshp+erg", "veshp+nmpc"]
    for row in rows:
        assert row["scenario"] == "lab_two_cubes" and row["unmodelled"]
        assert row["reached_goal"] and not row["collision"]
        assert row["constraint_violations"] == 0
        assert 0 < row["step_ms_median"] <= row["step_ms_p95"]
