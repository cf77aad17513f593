"""``drake-nav report RESULTS.parquet``: a campaign's summary table and figure.

Reads a campaign's Parquet dataset (:mod:`drake_nav.bench.results`) and, over all runs
and against each swept parameter (a parameter column with more than one value), counts
runs and errors and gives the success rate and the median ``time_ratio`` (a column the
rows may not have: then "—"). A run succeeded if its ``success`` column (Monte Carlo,
BARN) says so, else its ``reached_goal``; a run that raised did not. The figure plots
success and time ratio against each swept parameter.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from drake_nav.bench.results import read_rows
from drake_nav.bench.sweep import PARAMETERS

#: Columns that may be a campaign's parameters, besides the sweep's.
PARAMETER_COLUMNS = tuple(dict.fromkeys(
    ("method", "plant", "case", "unmodelled", "time_limit", *PARAMETERS)))


def report(path, figure=None) -> str:
    """The markdown table of the results at ``path``; writes the figure to ``figure``."""
    rows = read_rows(path)
    swept = swept_parameters(rows)
    lines = ["| parameter | value | runs | errors | success | median time ratio |",
             "|---|---|---|---|---|---|", _line("all", "", rows)]
    for key in swept:
        for value, group in groups(rows, key):
            lines.append(_line(key, _text(value), group))
    if figure is not None:
        write_figure(rows, swept, figure)
    return "\n".join(lines)


def swept_parameters(rows) -> list[str]:
    """The parameter columns with more than one value."""
    return [key for key in PARAMETER_COLUMNS
            if len({_text(row.get(key)) for row in rows if key in row}) > 1]


def groups(rows, key) -> list[tuple[object, list[dict]]]:
    """The rows grouped by their value of ``key``, in the values' order."""
    values = {}
    for row in rows:
        values.setdefault(row.get(key), []).append(row)
    return sorted(values.items(), key=lambda item: _order(item[0]))


def success_rate(rows) -> float:
    return float(np.mean([_succeeded(row) for row in rows])) if rows else math.nan


def median_time_ratio(rows) -> float:
    ratios = [row["time_ratio"] for row in rows
              if row.get("error") is None and _is_number(row.get("time_ratio"))]
    return float(np.median(ratios)) if ratios else math.nan


def write_figure(rows, swept, path) -> None:
    """Success rate (top) and median time ratio (bottom) against each swept parameter
    (or over all runs, if none was swept)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = swept or [None]
    fig, axes = plt.subplots(2, len(keys), figsize=(4 * len(keys), 6), squeeze=False)
    for column, key in enumerate(keys):
        parts = groups(rows, key) if key else [("all", rows)]
        labels = [_text(value) for value, _ in parts]
        for axis, measure, name in ((axes[0][column], success_rate, "success rate"),
                                    (axes[1][column], median_time_ratio, "median time ratio")):
            heights = [measure(group) for _, group in parts]
            axis.bar(labels, [0 if math.isnan(h) else h for h in heights])
            axis.set_ylabel(name)
            axis.set_xlabel(key or "")
            if all(math.isnan(h) for h in heights):
                axis.text(0.5, 0.5, "no time_ratio in the rows", ha="center",
                          transform=axis.transAxes)
        axes[0][column].set_ylim(0, 1.05)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _line(key, value, rows) -> str:
    errors = sum(row.get("error") is not None for row in rows)
    ratio = median_time_ratio(rows)
    return (f"| {key} | {value} | {len(rows)} | {errors} | {success_rate(rows):.3f} | "
            f"{'—' if math.isnan(ratio) else f'{ratio:.2f}'} |")


def _succeeded(row) -> bool:
    if row.get("error") is not None:
        return False
    return bool(row["success"] if row.get("success") is not None else row.get("reached_goal"))


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(
        value)


def _order(value):
    return (0, value, "") if _is_number(value) else (1, 0, _text(value))


def _text(value) -> str:
    return "—" if value is None else str(value)
