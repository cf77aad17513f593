"""The paper's figures: what they show, and which are written."""

import dataclasses as dc

import matplotlib.image
import numpy as np
import pytest

from drake_nav.scenario import load_scenario
from drake_nav.simulation import simulate
from drake_nav.visualization import style
from drake_nav.visualization.plots import (
    MARGIN_LABELS, margins_figure, position_figure, trajectory_figure, write_plots)


@pytest.fixture(scope="module")
def result():
    return simulate(load_scenario("construction_site"), "pd")


@pytest.fixture(scope="module")
def governed(result):
    t = result.times
    parts = np.column_stack([1.0 + np.cos(t), 0.5 + 0.5 * np.sin(t), 2.0 - t / 10])
    dsm = np.maximum(0.0, np.min(parts * [1.5, 1.0, 1.0], axis=1))
    return dc.replace(result, margins=parts, dsm=dsm)


def legend_labels(ax) -> list[str]:
    return [text.get_text() for text in ax.get_legend().get_texts()]


def test_trajectory_shows_the_site_plan_and_robot(result):
    (ax,) = trajectory_figure(result).axes
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x (m)", "y (m)")
    labels = legend_labels(ax)
    for expected in ("obstacle (modelled)", "obstacle (unmodelled)", "planned waypoints",
                     "robot trajectory", "inflated by the robot radius", "goals"):
        assert expected in labels
    red = [line for line in ax.get_lines() if line.get_color() == style.TRAJECTORY]
    assert len(red) == 1 and np.array_equal(red[0].get_xydata(), result.poses[:, :2])
    waypoints = [line for line in ax.get_lines()
                 if line.get_marker() == "o" and line.get_color() == style.WAYPOINTS]
    assert np.array_equal(waypoints[0].get_xydata(), result.paths[0].waypoints)
    polygons = [p for p in ax.patches if p.get_facecolor()[:3] == pytest.approx(style.UNMODELLED)]
    assert len(polygons) == 1  # the concrete bucket


def test_position_against_time(result):
    axes = position_figure(result).axes
    assert [ax.get_ylabel() for ax in axes] == ["x (m)", "y (m)"]
    assert axes[-1].get_xlabel() == "time (s)"
    robot_x = axes[0].get_lines()[0]
    assert np.array_equal(robot_x.get_xdata(), result.times)
    assert np.array_equal(robot_x.get_ydata(), result.poses[:, 0])


def test_margins_only_for_a_result_that_has_them(result, governed):
    assert margins_figure(result) is None
    (ax,) = margins_figure(governed).axes
    assert legend_labels(ax) == list(MARGIN_LABELS)
    assert ax.get_xlabel() == "time (s)" and "m/s" in ax.get_ylabel()
    expected = np.column_stack([governed.margins, governed.dsm])
    for k, line in enumerate(ax.get_lines()[:4]):
        assert np.array_equal(line.get_ydata(), expected[:, k])


def test_margins_on_their_own_clock(governed):
    own = dc.replace(governed, margins=governed.margins[::4], dsm=governed.dsm[::4])
    with pytest.raises(ValueError, match="margin samples"):
        margins_figure(own)
    own.margin_times = governed.times[::4]
    assert np.array_equal(margins_figure(own).axes[0].get_lines()[0].get_xdata(),
                          governed.times[::4])


def test_write_plots_writes_the_figures_the_run_has(result, governed, tmp_path):
    names = [p.name for p in write_plots(result, tmp_path / "pd")]
    assert names == ["construction_site_pd_trajectory.png", "construction_site_pd_position.png"]
    governed = dc.replace(governed, summary={**governed.summary, "method": "veshp+erg"})
    written = write_plots(governed, tmp_path / "erg")
    assert [p.name.rsplit("_", 1)[1] for p in written] == [
        "trajectory.png", "position.png", "margins.png"]
    for path in written:
        pixels = matplotlib.image.imread(path)
        assert pixels.shape[0] > 300 and pixels.std() > 0.05  # a picture, not a blank page


def test_trajectory_shows_the_estimate_when_the_result_has_one(result):
    without = dc.replace(result, estimates=None)
    assert "estimated trajectory (q̂)" not in legend_labels(trajectory_figure(without).axes[0])
    with_estimate = dc.replace(result)
    with_estimate.estimates = result.poses + [0.05, 0.0, 0.0]
    (ax,) = trajectory_figure(with_estimate).axes
    assert "estimated trajectory (q̂)" in legend_labels(ax)
    dark = [line for line in ax.get_lines() if line.get_color() == style.ESTIMATE]
    assert np.array_equal(dark[0].get_xydata(), with_estimate.estimates[:, :2])
