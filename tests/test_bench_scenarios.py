"""The scenarios benchmark: one case simulated as the benchmark does, its row and table."""

import pytest

from drake_nav.bench.scenarios import CASES, case_label, format_table, run_case


def test_a_case_is_simulated_with_its_camera_and_tabulated():
    row = run_case("two_rooms", True, 0.05, "veshp+erg", "realistic", 11)
    assert row["case"] == "two_rooms p = 0.05"
    assert row["reached_goal"] and not row["collision"] and row["constraint_violations"] == 0
    line = format_table([row]).splitlines()[-1]
    assert line.startswith("| `two_rooms p = 0.05` | `veshp+erg` | realistic | yes |")
    assert f"{row['path_length_m']:.2f}" in line


@pytest.mark.parametrize("case", CASES)
def test_every_case_has_its_own_label(case):
    labels = [case_label(*c) for c in CASES]
    assert labels.count(case_label(*case)) == 1


def test_an_unknown_method_is_a_typed_error():
    from argparse import Namespace

    from drake_nav.bench import scenarios
    from drake_nav.errors import InputError

    with pytest.raises(InputError, match="--methods"):
        scenarios.run(Namespace(methods=["erg", "teleport"], seed=0, jobs=1, scheduler=None,
                                results=None, resume=False))
