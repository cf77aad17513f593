"""Meshcat around a simulation: start it, record a run, save the replay.

``drake-nav simulate --meshcat`` shows a run live (:func:`open_view`, :func:`close_view`);
``--html FILE`` saves it (:func:`write_replay`): Meshcat's recording of the run plus
``StaticHtml()``, one file that any browser opens without a server.
"""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path

from pydrake.geometry import Meshcat, MeshcatParams

from drake_nav.errors import InputError


def start_meshcat() -> Meshcat:
    """A Meshcat server bound to this machine only (``localhost``, the first free
    port from 7000); its URL is ``meshcat.web_url()``."""
    return Meshcat(MeshcatParams(host="localhost"))


@contextlib.contextmanager
def recording(meshcat: Meshcat | None, diagram, context):
    """Records what the diagram's ``meshcat_drawer`` shows while the block runs, then
    draws the final state and publishes the recording, so that ``meshcat`` replays the
    run (its Animation controls) and ``meshcat.StaticHtml()`` contains it. Does nothing
    when ``meshcat`` is None."""
    if meshcat is None:
        yield
        return
    meshcat.DeleteRecording()
    meshcat.StartRecording()
    try:
        yield
        drawer = diagram.GetSubsystemByName("meshcat_drawer")
        drawer.ForcedPublish(drawer.GetMyContextFromRoot(context))
    finally:
        meshcat.StopRecording()
        meshcat.PublishRecording()


def write_replay(meshcat: Meshcat, path: Path) -> None:
    """Saves what ``meshcat`` shows, with its recording, as one HTML file."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(meshcat.StaticHtml())
    except OSError as error:
        where = f": {error.filename}" if error.filename else ""
        raise InputError(f"cannot write {path} ({error.strerror or error}{where})",
                         field="--html") from None
    print(f"wrote replay {path}", file=sys.stderr)


def open_view(*, interactive: bool) -> Meshcat:
    """Starts Meshcat; with ``interactive``, prints its URL (on stderr, so stdout stays
    JSON) and, on a terminal, waits for Enter so that a browser can open it first."""
    meshcat = start_meshcat()
    if interactive:
        print(f"drake-nav: Meshcat is at {meshcat.web_url()}", file=sys.stderr)
        _wait_for_enter("open it in a browser, then press Enter to start")
    return meshcat


def close_view(meshcat: Meshcat) -> None:
    """On a terminal, keeps Meshcat serving (the replay is in its Animation controls)
    until Enter."""
    _wait_for_enter(f"the run can be replayed at {meshcat.web_url()}; press Enter to exit")


def _wait_for_enter(prompt: str) -> None:
    if sys.stdin is not None and sys.stdin.isatty():
        print(f"drake-nav: {prompt}", file=sys.stderr)
        sys.stdin.readline()
