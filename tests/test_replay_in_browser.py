"""The standalone replay (``drake-nav simulate --html``) opens and plays in a real browser.

Headless Chromium (Debian's ``chromium``; ``.ci/run`` installs it) renders the file from
disk, with no server, and the screenshots show the scene: the site's colours, the
robot, and the robot moving along its red trail as the replay plays.
"""

import contextlib
import os
import shutil
import signal
import subprocess

import matplotlib.image
import numpy as np
import pytest

from drake_nav.cli import main

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(
    CHROMIUM is None and not os.environ.get("CI"),
    reason="chromium is not installed (apt-get install chromium); CI installs it",
)
SIZE = 700  # px: a square window shows the whole (square) top view


def screenshot(page, png, user_data_dir, budget_ms: int) -> np.ndarray:
    """Renders ``page`` headless for ``budget_ms`` of virtual time; RGB in [0, 1]."""
    command = [
        CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
        "--no-first-run", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", f"--user-data-dir={user_data_dir}", f"--screenshot={png}",
        f"--window-size={SIZE},{SIZE}", f"--virtual-time-budget={budget_ms}",
        page.as_uri(),
    ]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               start_new_session=True)
    try:
        process.wait(timeout=120)
    finally:  # chromium's helper processes go with it
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, signal.SIGKILL)
    assert png.is_file(), "chromium wrote no screenshot"
    return matplotlib.image.imread(png)[..., :3]


def masks(pixels: np.ndarray) -> dict[str, np.ndarray]:
    """Pixels by what they show, from the drawer's palette as Chromium renders it."""
    r, g, b = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    return {
        "ink": pixels.max(axis=-1) < 0.9,  # anything but the white background
        "obstacle": (np.abs(r - 0.39) < 0.08) & (np.abs(g - 0.47) < 0.08)
        & (np.abs(b - 0.58) < 0.08),  # style.MODELLED, slate
        "robot": (r > 0.7) & (g > 0.6) & (b < 0.45),  # style.ROBOT, yellow
        "trail": (r > 0.6) & (g < 0.25) & (b < 0.3),  # style.TRAJECTORY, red
    }


def test_replay_renders_and_plays(tmp_path):
    replay = tmp_path / "replay.html"
    assert main(["simulate", "lab_single_cube", "--time-limit", "6", "--html", str(replay),
                 "--json", str(tmp_path / "run.json")]) == 0
    html = replay.read_text()
    assert "<script src=\"http" not in html  # self-contained: nothing to fetch
    early = masks(screenshot(replay, tmp_path / "early.png", tmp_path / "profile", 1000))
    late = masks(screenshot(replay, tmp_path / "late.png", tmp_path / "profile", 8000))
    for shot in (early, late):
        assert shot["ink"].mean() > 0.02, "a blank page"
        assert shot["obstacle"].sum() > 200, "the cube is missing"
        assert shot["robot"].sum() > 50, "the robot is missing"
    assert late["trail"].sum() > 3 * max(early["trail"].sum(), 1), "no trail grew"
    # The robot drives from (0, 0) towards the goal at (-4, 0): left, as seen from above.
    x_early = np.nonzero(early["robot"])[1].mean()
    x_late = np.nonzero(late["robot"])[1].mean()
    assert x_late < x_early - 50
