"""Real-time health of the hardware loop: a guard that stops the robot when the loop
falls behind, and a once-a-second report.

The loop (``Simulator.AdvanceTo`` at real-time rate 1) publishes the commands; if a
step takes too long (a replanning query, the machine swapping), no command is
published and the last one stays in force until the base's own timeout. The
:class:`LoopGuard` closes that gap from a separate thread: fed a heartbeat by the
simulator's monitor at every step, it publishes a zero command every control period
while the loop's clock lags the wall clock by more than ``max_lag`` s. (Python
switches threads every few milliseconds even while the loop runs Python code; a C++
call that never releases the GIL would hold the guard too, and the base's timeout
is then the last line: 0.25 s on the ROS 1 driver, 0.5 s on the ROS 2 one.) The
commands a loop that catches up publishes late carry their old time stamps and are
dropped by the relay as stale.
"""

from __future__ import annotations

import math
import threading
import time

from drake_nav.hardware.bridge import COMMAND_CHANNEL, PUBLISH_PERIOD
from drake_nav.hardware.lcmtypes import husky_command_t

#: The loop may lag the wall clock this much (s) before the guard stops the robot:
#: well inside the 0.25 s watchdog, above a 40 Hz step's normal jitter.
MAX_LAG = 0.1


def zero_command(utime: int) -> husky_command_t:
    """A zero velocity command stamped ``utime`` (µs, the robot's clock)."""
    message = husky_command_t()
    message.utime = int(utime)
    return message


class LoopGuard:
    """Publishes a zero command on ``channel`` every ``period`` s (wall time) while the
    loop lags: the last :meth:`beat` was ``t`` s of the loop's clock at wall time w,
    and (now − start) − t > ``max_lag`` where start is the wall time at which the
    loop's clock read 0 (set by :meth:`start`). ``stamp(t_now)`` gives the command's
    utime (µs) for the loop's clock estimate ``t_now``. Use as a context manager.

    ``stops`` counts the zero commands it sent, ``lag_events`` the times it began to.
    """

    def __init__(self, lcm, stamp, *, max_lag: float = MAX_LAG, period: float = PUBLISH_PERIOD,
                 channel: str = COMMAND_CHANNEL, clock=time.perf_counter):
        self._lcm, self._stamp, self._channel, self._clock = lcm, stamp, channel, clock
        self.max_lag, self.period = float(max_lag), float(period)
        self.stops = self.lag_events = 0
        self._t = 0.0
        self._start = math.inf
        self._lagging = False
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._run, name="loop-guard", daemon=True)

    def start(self, t: float = 0.0) -> None:
        """The loop's clock reads ``t`` now."""
        self._t, self._start = t, self._clock() - t

    def beat(self, t: float) -> None:
        """The loop has reached ``t`` (s, its clock)."""
        self._t = t

    def now(self) -> float:
        """The loop's clock as it should read now (s): its last beat, or the wall
        clock's estimate if it lags."""
        return self._t + max(0.0, self.lag())

    def lag(self) -> float:
        """How far (s) the loop's clock is behind the wall clock."""
        return self._clock() - self._start - self._t

    def _run(self):
        while not self._done.wait(self.period):
            lag = self.lag()
            if lag > self.max_lag:
                if not self._lagging:
                    self.lag_events += 1
                self._lagging = True
                self._lcm.Publish(self._channel, zero_command(
                    self._stamp(self._t + lag)).encode())
                self.stops += 1
            else:
                self._lagging = False

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._done.set()
        self._thread.join()


class HealthReport:
    """Every ``interval`` s of wall time, :meth:`update` writes one line to ``out``:
    the loop's time, its real-time rate over the interval, the age of the newest valid
    pose (s) and whether the mission is paused; it keeps the worst of each
    (:meth:`summary`)."""

    def __init__(self, out, interval: float = 1.0, clock=time.perf_counter):
        self._out, self.interval, self._clock = out, float(interval), clock
        self._last = None  # (wall, t)
        self.min_rate, self.max_pose_age = math.inf, 0.0

    def update(self, t: float, pose_age: float, paused: bool) -> None:
        wall = self._clock()
        if self._last is None:
            self._last = (wall, t)
            return
        elapsed = wall - self._last[0]
        if elapsed < self.interval:
            return
        rate = (t - self._last[1]) / elapsed
        self._last = (wall, t)
        self.min_rate = min(self.min_rate, rate)
        if math.isfinite(pose_age):
            self.max_pose_age = max(self.max_pose_age, pose_age)
        age = f"{1e3 * pose_age:.0f} ms" if math.isfinite(pose_age) else "none yet"
        print(f"drake-nav: t = {t:.1f} s, real-time rate {rate:.2f}, newest pose {age}"
              + (", PAUSED" if paused else ""), file=self._out, flush=True)

    def summary(self) -> dict:
        return {"min_realtime_rate": None if math.isinf(self.min_rate) else self.min_rate,
                "max_pose_age_s": self.max_pose_age}
