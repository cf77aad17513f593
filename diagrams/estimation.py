"""The estimator in a diagram: the station's pose measurements -> q̂ (docs/design.md)."""

from pydrake.systems.framework import DiagramBuilder

from drake_nav.estimation import IntermittentEkf, scenario_sensor
from drake_nav.scenario import Scenario

#: The station's outputs the filter reads, by the name of its input.
ESTIMATOR_INPUTS = ("pose_measurement", "pose_measurement_covariance", "velocity")


def estimator_period(scenario: Scenario, control_period: float) -> float:
    """The filter's step (s): the sensor's period or the control period, whichever is
    shorter. Every sample is then used one step after it is taken (none is overwritten
    unseen), and the controllers, which read q̂, see a new estimate at least as often as
    they run. The applied velocities change only at the diagram's discrete events, so
    the exact-arc prediction is exact whenever those fall on the filter's steps
    (40 Hz control and a 60 Hz sensor: every other control step falls between two
    filter steps, an error of a few tenths of a millimetre)."""
    return min(1.0 / scenario_sensor(scenario).rate_hz, control_period)


def AddPoseEstimator(builder: DiagramBuilder, scenario: Scenario, station,
                     control_period: float) -> IntermittentEkf:
    """Adds the ``ekf`` (an :class:`IntermittentEkf` started at the scenario's start pose)
    fed by the station's ``pose_measurement``, ``pose_measurement_covariance`` and
    applied ``velocity``; returns it (its ``estimated_pose`` is what the stack reads)."""
    ekf = builder.AddNamedSystem(
        "ekf", IntermittentEkf(scenario.start, estimator_period(scenario, control_period)))
    for name in ESTIMATOR_INPUTS:
        builder.Connect(station.GetOutputPort(name), ekf.GetInputPort(name))
    return ekf
