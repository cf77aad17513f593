"""A faulty LCM link between the robot and the navigation computer, for tests and
dry runs of the hardware diagram against the fake Husky.

A :class:`LinkFault` is one fault on one link during a window of the diagram's clock;
:class:`LcmFaultInjector` relays every message from one channel to another and
applies the faults whose window is open when the message arrives.
:func:`~diagrams.loopback.MakeLcmLoopbackDiagram` puts one injector on the pose link
(robot → bridge) and one on the command link (bridge → robot) when given faults.
"""

from __future__ import annotations

import bisect
import dataclasses as dc
import itertools
import math

from pydrake.systems.framework import LeafSystem

from drake_nav.options import check_choice, check_nonnegative, check_seconds

#: What a fault does to the messages that arrive in its window:
KINDS = {
    "blackout": "nothing is delivered",
    "burst": "messages are held, then delivered all at once when the window closes",
    "delay": "each message is delivered ``lag`` s late (stale beyond the 0.25 s timeout)",
    "replay": "the messages carried from ``lag`` s before the window opened are sent "
              "again, in order, one in place of each message (old time stamps)",
    "reorder": "consecutive pairs of messages are swapped",
    "nan": "the payload's numbers (x, y, θ or v, ω) are NaN",
    "garbage": "the bytes are cut short: they no longer decode",
}
#: The payload fields set to NaN by a ``nan`` fault, per message type.
PAYLOAD_FIELDS = {"husky_pose_t": ("x", "y", "theta"), "husky_command_t": ("v", "omega")}


@dc.dataclass(frozen=True)
class LinkFault:
    """``kind`` (one of :data:`KINDS`) on the ``link`` ("pose" or "command") for the
    messages that arrive in [``start``, ``start`` + ``duration``) s; ``lag`` (s) for
    ``delay`` and ``replay``."""

    kind: str
    start: float
    duration: float
    link: str = "pose"
    lag: float = 0.5

    def __post_init__(self):
        check_choice(self.kind, tuple(KINDS), "kind")
        check_choice(self.link, ("pose", "command"), "link")
        check_nonnegative(self.start, "start")
        check_seconds(self.duration, "duration")
        check_seconds(self.lag, "lag")

    @property
    def end(self) -> float:
        return self.start + self.duration

    def is_open(self, t: float) -> bool:
        return self.start <= t < self.end


class LcmFaultInjector(LeafSystem):
    """Relays ``lcm_type`` messages from ``in_channel`` to ``out_channel`` on ``lcm``
    every ``period`` s, applying ``faults`` (:class:`LinkFault`) to them.

    A message is timed by the relay tick that takes it in (the link's arrival time);
    the fault open at that time, if any, decides what becomes of it. Faults outside
    their window have no effect, except that what they held back (``burst``,
    ``delay``) is still delivered. No ports: it talks to LCM only (the diagram's
    ``LcmInterfaceSystem`` must pump ``lcm``).

    Its queues live in the object, as LCM's own do, not in the context: one
    simulation at a time per injector.
    """

    def __init__(self, lcm, lcm_type, in_channel: str, out_channel: str, faults=(),
                 period: float = 1 / 200):
        super().__init__()
        self._lcm, self._type, self._out = lcm, lcm_type, out_channel
        self.faults = tuple(faults)
        self._inbox: list[bytes] = []
        self._outbox: list[tuple[float, int, bytes]] = []  # (release time, order, bytes)
        # (arrival time, number, bytes) of the recent messages, and per replay fault the
        # number of the last one it sent again.
        self._history: list[tuple[float, int, bytes]] = []
        self._replayed: dict[LinkFault, int] = {}
        self._held: bytes | None = None  # reorder: the first of a pair
        self._numbers = itertools.count()  # orders the history and the outbox
        lcm.Subscribe(in_channel, self._inbox.append)
        self.DeclarePeriodicPublishEvent(period, 0.0, self._relay)

    def _relay(self, context):
        t = context.get_time()
        arrived, self._inbox[:] = list(self._inbox), []
        for data in arrived:
            self._history.append((t, next(self._numbers), data))
            self._admit(t, data, next((f for f in self.faults if f.is_open(t)), None))
        kept = max((f.lag + f.duration for f in self.faults), default=0.0) + 0.1
        del self._history[:bisect.bisect_left(self._history, (t - kept,))]
        self._outbox.sort()
        while self._outbox and self._outbox[0][0] <= t:
            self._lcm.Publish(self._out, self._outbox.pop(0)[2], t)

    def _admit(self, t: float, data: bytes, fault: LinkFault | None) -> None:
        kind = fault.kind if fault else None
        if kind == "reorder":
            if self._held is None:
                self._held = data
            else:  # the second of the pair first
                self._send(t, data)
                self._send(t, self._held)
                self._held = None
            return
        if self._held is not None:  # a reorder window closed on an odd message
            self._send(t, self._held)
            self._held = None
        if kind == "blackout":
            return
        if kind == "burst":
            self._send(fault.end, data)
        elif kind == "delay":
            self._send(t + fault.lag, data)
        elif kind == "replay":
            last = self._replayed.get(fault, -1)
            again = next((h for h in self._history
                          if h[0] >= fault.start - fault.lag and h[1] > last), None)
            if again is not None:
                self._replayed[fault] = again[1]
                self._send(t, again[2])
        elif kind == "nan":
            message = self._type.decode(data)
            for name in PAYLOAD_FIELDS[self._type.__name__]:
                setattr(message, name, math.nan)
            self._send(t, message.encode())
        elif kind == "garbage":
            self._send(t, data[: len(data) // 2])
        else:
            self._send(t, data)

    def _send(self, release: float, data: bytes) -> None:
        self._outbox.append((release, next(self._numbers), data))
