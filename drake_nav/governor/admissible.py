"""Where the governor can bring the robot to rest (docs/design.md, "Admissible scenes").

The governor applies a reference q_v only where its dynamic safety margin Δ_T is
positive (``reference_governor``). At rest at a point p with q_v = p, the prediction
stays at p, so Δ_T there is the margins of the point itself: it lies inside the
bounds tightened by δ_p × half their range, and its clearance exceeds the safety
margin δ plus ``std_factor`` σ of the estimate and the model margin. A start with
Δ_T ≤ 0 never moves, a goal with Δ_T ≤ 0 is never reached: the scenario loader
rejects both with the failing margin, rather than letting a run find out.
"""

from __future__ import annotations

import numpy as np

from drake_nav.geometry import ObstacleSet
from drake_nav.governor.parameters import governor_parameters
from drake_nav.governor.safety_margin import SafetyMargin


class RestCheck:
    """The governor's check of rest points on one ``scenario``, set up once: the
    profile the run will use (default :data:`~drake_nav.governor.parameters.DEFAULT_PROFILE`),
    every obstacle (unmodelled ones included) known, and the estimate's σ that of the
    filter at rest just before a pose arrives (the sensor's mean interval: 1 / (rate ×
    arrival probability))."""

    def __init__(self, scenario):
        from drake_nav.control import StabilizerGains
        from drake_nav.estimation import scenario_sensor
        from drake_nav.estimation.ekf import sensor_resting_std
        from drake_nav.governor.parameters import with_profile

        if getattr(scenario, "profile", None) is None:  # as simulate will run it
            scenario = with_profile(scenario)
        robot = scenario.robot_model
        sensor = scenario_sensor(scenario)
        self.params = governor_parameters(robot)
        self.safety = SafetyMargin(robot, scenario.bounds.min, scenario.bounds.max,
                                   self.params,
                                   StabilizerGains.for_sensor(sensor.noise_xy_m, robot))
        self.obstacles = ObstacleSet(scenario.obstacles)
        self.std = sensor_resting_std(sensor)

    def margins(self, point, theta: float = 0.0):
        """The raw :class:`~drake_nav.governor.safety_margin.Margins` of the robot at
        rest at ``point`` [x, y] (world, m) with q_v there, and its Δ_T."""
        pose = (float(point[0]), float(point[1]), float(theta))
        margins = self.safety.margins(np.array(pose), pose, self.obstacles, self.std)
        return margins, margins.dsm(self.params)

    def problem(self, point, theta: float = 0.0) -> str:
        """Why the governor cannot hold the robot at rest at ``point`` (a sentence), or
        ``""`` if it can."""
        margins, dsm = self.margins(point, theta)
        if dsm > 0.0:
            return ""
        p = self.params
        if margins.position <= 0.0:
            return (f"the governor keeps the robot {self.safety.tightening:.2f} m "
                    f"(delta_p x half the bounds' range) inside the bounds, and more for "
                    f"the estimate's uncertainty: {-margins.position:.3f} m short")
        return (f"the governor keeps the robot's disk {p.obstacle_margin:g} m (its safety "
                f"margin) plus the estimate's uncertainty and the model margin "
                f"({p.model_margin:g} m) clear of every obstacle: "
                f"{-margins.obstacle:.3f} m short")

