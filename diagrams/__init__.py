"""Builder functions that wire drake_nav's systems into Diagrams.

* :func:`MakeRobotStation` — the robot: the simulated plant, or the Husky on LCM
  (``hardware=True``), with the same ports either way.
* :func:`MakeNavigationDiagram` — the station plus the navigation stack of a method
  (``pd``, ``erg``, ``veshp+pd``, ``veshp+erg``) and the loggers the referee reads.
* :func:`MakeLcmLoopbackDiagram` — the navigation diagram on the hardware station,
  against the fake Husky over LCM in the same process.
"""

from diagrams.loopback import MakeLcmLoopbackDiagram
from diagrams.navigation import METHODS, MakeNavigationDiagram, parse_method
from diagrams.station import MakeRobotStation

__all__ = ["METHODS", "MakeLcmLoopbackDiagram", "MakeNavigationDiagram", "MakeRobotStation",
           "parse_method"]
