"""Pauses the mission while the base is e-stopped or locked out, or a remote stop holds."""

from __future__ import annotations

import math

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from drake_nav.hardware.lcmtypes import husky_status_t, husky_stop_t


class MissionStatus(LeafSystem):
    """Inputs ``status_message`` (abstract ``husky_status_t``, the base's latest) and
    ``stop_message`` (abstract ``husky_stop_t``, the latest remote stop), straight from
    their LCM subscribers (before the first message: running).

    Outputs, direct feedthrough (a stop acts at the next command latch, ≤ one control
    period):

    * ``paused`` [1] while estop, lockout or a remote stop (stop = true) holds, else [0];
      bytes on either channel that do not decode also pause (fail safe) until the
      next good message;
    * ``base_status`` [estop, lockout, remote_stop, battery_voltage (V, NaN unknown)].
    """

    def __init__(self):
        super().__init__()
        self.DeclareAbstractInputPort("status_message", AbstractValue.Make(husky_status_t()))
        self.DeclareAbstractInputPort("stop_message", AbstractValue.Make(husky_stop_t()))
        self.DeclareVectorOutputPort("paused", 1, lambda context, out: out.SetAtIndex(
            0, float(any(self.base_status(context)[:3]))))
        self.DeclareVectorOutputPort("base_status", 4, lambda context, out: out.SetFromVector(
            self.base_status(context)))

    def base_status(self, context) -> list[float]:
        """[estop, lockout, remote_stop, battery_voltage] in ``context``."""
        status = self.get_input_port(0).Eval(context)
        stop = self.get_input_port(1).Eval(context)
        if not isinstance(status, husky_status_t):  # undecodable: fail safe
            estop, lockout, battery = True, True, math.nan
        else:
            estop, lockout, battery = status.estop, status.lockout, status.battery_voltage
        remote = stop.stop if isinstance(stop, husky_stop_t) else True
        return [float(estop), float(lockout), float(remote), float(battery)]
