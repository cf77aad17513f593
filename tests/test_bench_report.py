"""``drake-nav report``: the summary table and figure from a campaign's Parquet
results, with missing columns (``time_ratio``) and error rows; typed errors for a
missing or non-Parquet file."""

import math

import pytest

from drake_nav.bench.report import report
from drake_nav.bench.results import ResultStore, read_rows
from drake_nav.cli import main


def _store(tmp_path):
    path = tmp_path / "runs.parquet"
    store = ResultStore(path)
    store.write([
        {"run_id": "a", "plant": "kinematic", "success": True, "time_ratio": 1.5, "error": None},
        {"run_id": "b", "plant": "kinematic", "success": False, "time_ratio": 2.5, "error": None},
    ])
    store.write([  # a later batch without time_ratio, with an error row
        {"run_id": "c", "plant": "realistic", "success": True, "error": None},
        {"run_id": "d", "plant": "realistic", "error": "ValueError: bad"},
    ])
    return path


def test_the_table_counts_runs_errors_and_success_by_swept_parameter(tmp_path):
    path = _store(tmp_path)
    assert len(read_rows(path)) == 4
    lines = report(path, tmp_path / "figure.png").splitlines()
    assert lines[2] == "| all |  | 4 | 1 | 0.500 | 2.00 |"
    assert lines[3] == "| plant | kinematic | 2 | 0 | 0.500 | 2.00 |"
    assert lines[4] == "| plant | realistic | 2 | 1 | 0.500 | — |"
    assert (tmp_path / "figure.png").stat().st_size > 0


def test_the_cli_prints_the_table_and_writes_the_figure_beside_the_results(tmp_path, capsys):
    path = _store(tmp_path)
    assert main(["report", str(path)]) == 0
    out = capsys.readouterr().out
    assert "| plant | realistic |" in out and f"wrote {tmp_path / 'runs.png'}" in out
    assert (tmp_path / "runs.png").exists()


def test_rows_without_time_ratio_or_success_report_reached_goal(tmp_path):
    path = tmp_path / "r"
    ResultStore(path).write([{"run_id": "x", "reached_goal": True, "error": None}])
    assert "| all |  | 1 | 0 | 1.000 | — |" in report(path, None)


@pytest.mark.parametrize("make, reason", [
    (lambda p: None, "no such file or directory"),
    (lambda p: p.write_text("plant: [x]\n"), "not a Parquet file"),
    (lambda p: p.mkdir(), "holds no Parquet results"),
])
def test_a_missing_or_non_parquet_file_exits_2(tmp_path, capsys, make, reason):
    path = tmp_path / "results.parquet"
    make(path)
    assert main(["report", str(path)]) == 2
    message = capsys.readouterr().err.strip()
    assert message.startswith(f"drake-nav: error: {path}: {reason}"), message
    assert len(message.splitlines()) == 1


def test_nan_is_not_a_time_ratio(tmp_path):
    path = tmp_path / "r"
    ResultStore(path).write([{"run_id": "x", "success": True, "time_ratio": math.nan,
                              "error": None}])
    assert report(path, None).splitlines()[2].endswith("| — |")
