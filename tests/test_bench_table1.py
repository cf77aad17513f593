"""Table 1: the pattern check and layout on hand-made rows, and on the measured runs."""

from argparse import Namespace

from drake_nav.bench.table1 import METHODS, PAPER, format_table, paper_pattern, run


def _rows(changes=None):
    changes = changes or {}
    rows = []
    for method in METHODS:
        for k, unmodelled in enumerate((False, True)):
            path, time, collided = PAPER[method][k]
            row = {"method": method, "unmodelled": unmodelled, "path_length_m": path,
                   "time_s": float(time), "collision": collided}
            row.update(changes.get((method, unmodelled), {}))
            rows.append(row)
    return rows


def test_the_papers_own_numbers_show_its_pattern():
    assert paper_pattern(_rows())["holds"]


def test_each_broken_finding_is_reported():
    broken = paper_pattern(_rows({("erg", True): {"collision": True},
                                  ("veshp+pd", False): {"collision": True}}))
    assert not broken["holds"]
    assert not broken["erg_never_collides"]
    assert not broken["veshp_pd_safe_only_without_unmodelled"]
    assert broken["pd_collides"] and broken["veshp_erg_shorter_than_erg"]
    longer = paper_pattern(_rows({("veshp+erg", False): {"path_length_m": 30.0}}))
    assert not longer["veshp_erg_shorter_than_erg"]
    stopped_early = paper_pattern(_rows({("veshp+erg", True): {"path_length_m": 4.4,
                                                              "reached_goal": False}}))
    assert not stopped_early["veshp_erg_shorter_than_erg"]


def test_table_lists_measured_beside_paper():
    text = format_table(_rows({("pd", False): {"path_length_m": 15.48}}))
    pd_line = next(line for line in text.splitlines() if line.startswith("pd "))
    assert "15.480" in pd_line and "15.529" in pd_line
    assert len(text.splitlines()) == 2 + len(METHODS)


def test_the_measured_table_shows_the_papers_pattern(capsys):
    """The four methods simulated on construction_site, with and without the bucket
    (the paper's Table 1): the pattern holds, the governed runs reach the goal with no
    violated constraint, and each path is within 10 % of the paper's length."""
    result = run(Namespace(scenario="construction_site", jobs=1, scheduler=None, results=None,
                           resume=False))
    assert result["pattern"]["holds"], result["pattern"]
    for row in result["rows"]:
        path, _, _ = PAPER[row["method"]][int(row["unmodelled"])]
        assert abs(row["path_length_m"] - path) < 0.10 * path, row
        if "erg" in row["method"]:
            assert row["reached_goal"] and row["constraint_violations"] == 0, row
    assert "veshp+erg" in capsys.readouterr().out
