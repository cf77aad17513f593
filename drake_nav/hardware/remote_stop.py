"""The remote stop: a ``husky_stop_t`` on ``HUSKY_STOP`` from the laptop, and the
terminal keys of ``drake-nav hardware`` that send it.

Keys (when standard input is a terminal): ``s`` or space stops the robot (the
mission pauses: zero command, the governor holds q_v), ``r`` releases the stop, ``q``
ends the mission (as Ctrl-C). A stop also publishes a zero command at once, so the
robot stops before the loop's next control period.
"""

from __future__ import annotations

import _thread
import contextlib
import os
import select
import sys
import threading

from drake_nav.hardware.bridge import COMMAND_CHANNEL, STOP_CHANNEL
from drake_nav.hardware.lcmtypes import husky_stop_t
from drake_nav.hardware.realtime import zero_command

KEYS = {"s": "stop", " ": "stop", "r": "release", "q": "quit"}


def publish_remote_stop(lcm, stop: bool, utime: int, source: str = "terminal",
                        channel: str = STOP_CHANNEL) -> None:
    """Publishes a remote stop (``stop`` true) or its release, stamped ``utime`` (µs);
    a stop is followed by a zero command on ``COMMAND_CHANNEL``."""
    message = husky_stop_t()
    message.utime, message.stop, message.source = int(utime), bool(stop), source
    lcm.Publish(channel, message.encode())
    if stop:
        lcm.Publish(COMMAND_CHANNEL, zero_command(utime).encode())


def handle_key(key: str, lcm, stamp, out=None) -> str | None:
    """Acts on one key (see :data:`KEYS`); ``stamp()`` is the utime (µs) to send.
    Returns the action, or None for another key."""
    action = KEYS.get(key.lower())
    if action in ("stop", "release"):
        publish_remote_stop(lcm, action == "stop", stamp())
        print(f"drake-nav: remote {action}" + (" (r releases it)" if action == "stop" else ""),
              file=out or sys.stderr, flush=True)
    elif action == "quit":
        _thread.interrupt_main()
    return action


@contextlib.contextmanager
def terminal_keys(lcm, stamp, stream=None):
    """While in the block, a thread reads single keys from ``stream`` (default: stdin)
    and :func:`handle_key` s them, if it is a terminal (cbreak mode, restored after);
    otherwise does nothing."""
    stream = sys.stdin if stream is None else stream
    if not (hasattr(stream, "isatty") and stream.isatty()):
        yield False
        return
    import termios
    import tty

    fd = stream.fileno()
    saved = termios.tcgetattr(fd)
    done = threading.Event()

    def read():
        while not done.is_set():
            if select.select([fd], [], [], 0.05)[0]:
                handle_key(os.read(fd, 1).decode(errors="replace"), lcm, stamp)

    tty.setcbreak(fd)
    thread = threading.Thread(target=read, name="remote-stop-keys", daemon=True)
    thread.start()
    print("drake-nav: keys: s/space stop, r release, q quit", file=sys.stderr, flush=True)
    try:
        yield True
    finally:
        done.set()
        thread.join()
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)
