"""``drake-nav bench erg --quick`` runs and reports the SPEC §10 keys."""

import json

from drake_nav.cli import main


def test_bench_erg_quick(tmp_path):
    out = tmp_path / "erg.json"
    assert main(["bench", "erg", "--quick", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    for key in ("erg_step_ms_median", "erg_step_ms_p95", "erg_step_ms_median_10",
                "erg_step_ms_p95_10", "erg_step_ms_median_300", "erg_step_ms_p95_300",
                "erg_first_update_ms_max"):
        assert result[key] > 0
