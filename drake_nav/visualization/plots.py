"""The paper's figures of a run, as matplotlib figures or PNG files.

* :func:`trajectory_figure`: the trajectory in the plane with the obstacles, their
  inflated outlines and the planned waypoints (paper Figs. 3, 6, 9);
* :func:`position_figure`: x and y against time (Figs. 4, 7);
* :func:`margins_figure`: the dynamic safety margins against time (Figs. 5, 8), for a
  run whose result carries them (a governed method).

Figures are made without pyplot (no global state, any backend): a notebook shows the
returned figure, :func:`write_plots` saves them all.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon, Rectangle

from drake_nav.visualization import style
from drake_nav.visualization.outlines import inflated_outlines
from drake_nav.visualization.perception import plot_detections, plot_scan

#: Names of the columns of ``SimulationResult.margins`` (the governor's margins log).
MARGIN_LABELS = ("Δp (position)", "Δu (input)", "Δobs (obstacles)", "Δ (dynamic safety margin)")
VIEW_MARGIN = 1.5  # m of site shown around what the run used


def draw_scene(ax, scenario, paths=()) -> None:
    """Onto ``ax``: the bounds, the obstacles (unmodelled ones orange) and their outlines
    inflated by the robot's radius, the goals and the planned waypoints."""
    lo, hi = scenario.bounds.min, scenario.bounds.max
    ax.add_patch(Rectangle(lo, hi[0] - lo[0], hi[1] - lo[1], fill=False, color="k", lw=1))
    radius = scenario.robot_model.radius
    for modelled, color in ((True, style.MODELLED), (False, style.UNMODELLED)):
        group = [o for o in scenario.obstacles if o.modelled == modelled]
        for outline in inflated_outlines(group, radius):
            for ring in (outline.exterior, *outline.interiors):
                ax.plot(*ring.xy, "--", color=color, lw=0.8, alpha=0.8)
        for obstacle in group:
            ax.add_patch(Polygon(np.asarray(obstacle.shape().exterior.coords), closed=True,
                                 color=color, lw=0))
    for path in paths:
        ax.plot(*path.waypoints.T, "-", color=style.WAYPOINTS, lw=0.8, alpha=0.5)
        ax.plot(*path.waypoints.T, "o", color=style.WAYPOINTS, ms=5)
    ax.plot(*np.asarray(scenario.goals).T, "*", color=style.LOCAL_GOAL, ms=14, mec="k", mew=0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _scene_legend(scenario) -> list:
    handles = [Patch(color=style.MODELLED, label="obstacle (modelled)")]
    if any(not o.modelled for o in scenario.obstacles):
        handles.append(Patch(color=style.UNMODELLED, label="obstacle (unmodelled)"))
    return handles + [
        Line2D([], [], ls="--", color=style.MODELLED, label="inflated by the robot radius"),
        Line2D([], [], marker="o", color=style.WAYPOINTS, label="planned waypoints"),
        Line2D([], [], marker="*", ls="", color=style.LOCAL_GOAL, mec="k", ms=12, label="goals"),
    ]


def _footprint(ax, pose, robot, **kwargs) -> None:
    """The robot's rectangle at ``pose`` [x, y, θ]."""
    length, width = robot.footprint
    c, s = np.cos(pose[2]), np.sin(pose[2])
    corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * [length / 2, width / 2]
    ax.add_patch(Polygon(pose[:2] + corners @ np.array([[c, s], [-s, c]]), closed=True,
                         fill=False, **kwargs))


def _title(result) -> str:
    return f"{result.scenario.name} — {result.summary['method']}"


def trajectory_figure(result) -> Figure:
    """The robot's trajectory in the plane over the site (paper Figs. 3, 6, 9), with the
    reference it tracked and, when the result has them, the estimates it drove on, the
    mapper's detections and the last LiDAR scan."""
    scenario, robot = result.scenario, result.scenario.robot_model
    fig = Figure(figsize=(7, 7), layout="constrained")
    ax = fig.add_subplot()
    draw_scene(ax, scenario, result.paths)
    ax.plot(*result.references[:, :2].T, ":", color=style.REFERENCE, lw=1.2)
    ax.plot(*result.poses[:, :2].T, color=style.TRAJECTORY, lw=1.8)
    _footprint(ax, result.poses[0], robot, color=style.TRAJECTORY, ls="--", lw=1)
    _footprint(ax, result.poses[-1], robot, color=style.TRAJECTORY, lw=1)
    handles = _scene_legend(scenario) + [
        Line2D([], [], color=style.TRAJECTORY, lw=1.8, label="robot trajectory"),
        Line2D([], [], ls=":", color=style.REFERENCE, label="reference tracked (q_v)"),
    ]
    if getattr(result, "detections", None):
        plot_detections(ax, result.detections)
        handles.append(Patch(color=style.DETECTION, alpha=0.5, label="detected obstacles"))
    if getattr(result, "scan", None) is not None:
        plot_scan(ax, *result.scan, ms=1.5)
        handles.append(Line2D([], [], marker=".", ls="", color=style.SCAN,
                              label="last LiDAR scan"))
    estimates = getattr(result, "estimates", None)
    if estimates is not None:
        ax.plot(*estimates[:, :2].T, "--", color=style.ESTIMATE, lw=0.8)
        handles.append(Line2D([], [], ls="--", color=style.ESTIMATE, lw=0.8,
                              label="estimated trajectory (q̂)"))
    ax.legend(handles=handles, loc="best", fontsize="small", framealpha=0.9)
    shapes = [o.shape().bounds for o in scenario.obstacles]
    xy = np.concatenate([result.poses[:, :2], np.asarray(scenario.goals),
                         np.reshape(shapes, (-1, 2))])
    lo = np.maximum(xy.min(axis=0) - VIEW_MARGIN, np.asarray(scenario.bounds.min) - 0.3)
    hi = np.minimum(xy.max(axis=0) + VIEW_MARGIN, np.asarray(scenario.bounds.max) + 0.3)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.grid(True, alpha=0.2)
    ax.set_title(f"Trajectory: {_title(result)}")
    return fig


def position_figure(result) -> Figure:
    """x and y of the robot and of the reference it tracked, against time (Figs. 4, 7)."""
    fig = Figure(figsize=(8, 5), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    for i, (ax, label) in enumerate(zip(axes, ("x", "y"))):
        ax.plot(result.times, result.poses[:, i], color=style.TRAJECTORY, label=f"{label} (robot)")
        ax.plot(result.times, result.references[:, i], "--", color=style.REFERENCE,
                label=f"{label}_v (reference)")
        ax.set_ylabel(f"{label} (m)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(f"Position: {_title(result)}")
    return fig


def margins_figure(result) -> Figure | None:
    """The dynamic safety margins against time (Figs. 5, 8), or None when the result
    has none (an ungoverned method).

    Reads ``result.margins``: a (T, k) array whose columns are :data:`MARGIN_LABELS`
    in order (Δp, Δu, Δobs, each in the units of its constraint: m, m/s or rad/s, m),
    then the DSM Δ = max(0, min(κ_p Δp, κ_u Δu, κ_o Δobs)) from ``result.dsm`` when the
    result has it, sampled at ``result.margin_times`` if the result has it, else at
    ``result.times``.
    """
    margins = getattr(result, "margins", None)
    if margins is None or len(margins) == 0:
        return None
    margins = np.asarray(margins, dtype=float).reshape(len(margins), -1)
    dsm = getattr(result, "dsm", None)
    if dsm is not None:
        margins = np.column_stack([margins, dsm])
    times = getattr(result, "margin_times", None)
    times = result.times if times is None else np.asarray(times)
    if len(times) != len(margins):
        raise ValueError(f"{len(margins)} margin samples for {len(times)} sample times")
    fig = Figure(figsize=(8, 4), layout="constrained")
    ax = fig.add_subplot()
    colors = (style.MODELLED, style.REFERENCE, style.UNMODELLED, (0.0, 0.0, 0.0))
    for k in range(margins.shape[1]):
        is_dsm = k == len(MARGIN_LABELS) - 1
        ax.plot(times, margins[:, k], color=colors[k % len(colors)], lw=2.0 if is_dsm else 1.2,
                ls="-" if is_dsm else "--", label=MARGIN_LABELS[k] if k < 4 else f"margin {k}")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("margin (m, m/s or rad/s)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    ax.set_title(f"Dynamic safety margins: {_title(result)}")
    return fig


FIGURES = {"trajectory": trajectory_figure, "position": position_figure,
           "margins": margins_figure}


def write_plots(result, directory: Path) -> list[Path]:
    """Writes every figure the run has into ``directory`` as
    ``SCENARIO_METHOD_FIGURE.png``; returns their paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, make in FIGURES.items():
        fig = make(result)
        if fig is None:
            continue
        target = directory / f"{result.scenario.name}_{result.summary['method']}_{name}.png"
        fig.savefig(target, dpi=120)
        written.append(target)
    return written
