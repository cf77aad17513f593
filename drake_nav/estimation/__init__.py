"""State estimation (docs/design.md, paper Assumption 4): the simulated pose sensor and the
intermittent extended Kalman filter that closes the loop on its estimate.

* :class:`PoseSensor` — samples the true pose, adds noise, drops samples (seeded).
* :class:`IntermittentEkf` — predicts from the applied velocities every step, corrects
  when a new valid measurement arrives and passes the χ² gate.
* :mod:`drake_nav.estimation.ekf` — the filter's math as plain numpy functions.
"""

from drake_nav.estimation.ekf import Outcome, ProcessNoise
from drake_nav.estimation.intermittent_ekf import IntermittentEkf
from drake_nav.estimation.pose_sensor import PoseSensor, measurement_covariance, scenario_sensor

__all__ = ["IntermittentEkf", "Outcome", "PoseSensor", "ProcessNoise", "measurement_covariance",
           "scenario_sensor"]
