"""The paper's figures as PNG files: the trajectory in the plane (Figs. 3, 6, 9) and
the position against time (Figs. 4, 7)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

MODELLED_COLOR, UNMODELLED_COLOR = "tab:blue", "tab:orange"


def draw_scene(ax, scenario, paths=()) -> None:
    """Obstacles (unmodelled ones in orange), bounds, goals and planned waypoints."""
    lo, hi = scenario.bounds.min, scenario.bounds.max
    ax.add_patch(plt.Rectangle(lo, hi[0] - lo[0], hi[1] - lo[1], fill=False, color="k", lw=1))
    for obstacle in scenario.obstacles:
        color = MODELLED_COLOR if obstacle.modelled else UNMODELLED_COLOR
        shape = obstacle.shape()
        ax.fill(*shape.exterior.xy, color=color, alpha=0.6, lw=0)
    for k, path in enumerate(paths):
        ax.plot(*path.waypoints.T, "o", color="tab:blue", ms=4,
                label="planned waypoints" if k == 0 else None)
    goals = np.asarray(scenario.goals)
    ax.plot(*goals.T, "*", color="tab:green", ms=12, label="goals")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def plot_trajectory(result, path: Path) -> None:
    """The robot's trajectory in the plane, with the robot's disk at start and end."""
    fig, ax = plt.subplots(figsize=(7, 7))
    draw_scene(ax, result.scenario, result.paths)
    ax.plot(*result.poses[:, :2].T, color="tab:red", lw=1.5, label="robot trajectory")
    if getattr(result, "estimates", None) is not None:
        ax.plot(*result.estimates[:, :2].T, ":", color="tab:purple", lw=1,
                label="estimated trajectory")
    radius = result.scenario.robot_model.radius
    for pose in (result.poses[0], result.poses[-1]):
        ax.add_patch(plt.Circle(pose[:2], radius, fill=False, color="tab:red", ls="--"))
    ax.legend(loc="best", fontsize="small")
    ax.set_title(f"{result.scenario.name} — {result.summary['method']}")
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


def plot_position(result, path: Path) -> None:
    """x and y against time, with the tracked reference."""
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for i, (ax, label) in enumerate(zip(axes, ("x", "y"))):
        ax.plot(result.times, result.poses[:, i], color="tab:red", label=f"{label} (robot)")
        ax.plot(result.times, result.references[:, i], "--", color="tab:blue",
                label=f"{label} (reference)")
        ax.set_ylabel(f"{label} (m)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("time (s)")
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


def write_plots(result, directory: Path) -> list[Path]:
    """Writes every figure of the run into ``directory``; returns their paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, plot in (("trajectory", plot_trajectory), ("position", plot_position)):
        target = directory / f"{result.scenario.name}_{result.summary['method']}_{name}.png"
        plot(result, target)
        written.append(target)
    return written
