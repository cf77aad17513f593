"""The LCM message types: the committed Python is what lcm-gen makes of the .lcm files."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from drake_nav.hardware.lcmtypes import husky_command_t, husky_pose_t

LCMTYPES = Path(__file__).resolve().parent.parent / "drake_nav" / "hardware" / "lcmtypes"


def test_generated_code_is_up_to_date(tmp_path):
    lcm_gen = shutil.which("lcm-gen", path=str(Path(sys.executable).parent)) or shutil.which(
        "lcm-gen")
    assert lcm_gen, "lcm-gen (from the lcm package) is not installed"
    sources = sorted(LCMTYPES.glob("*.lcm"))
    assert [s.name for s in sources] == ["husky_command_t.lcm", "husky_pose_t.lcm",
                                         "husky_status_t.lcm", "husky_stop_t.lcm"]
    subprocess.run([lcm_gen, "--python", "--ppath", str(tmp_path), *map(str, sources)],
                   check=True, capture_output=True)
    generated = sorted(p.name for p in (tmp_path / "lcmtypes").glob("*.py"))
    committed = sorted(p.name for p in LCMTYPES.glob("*.py"))
    assert generated == committed
    for name in generated:
        assert (tmp_path / "lcmtypes" / name).read_text() == (LCMTYPES / name).read_text(), (
            f"{name} is stale: run `lcm-gen --python --ppath drake_nav/hardware "
            f"drake_nav/hardware/lcmtypes/*.lcm`")


def test_messages_round_trip_through_bytes():
    pose = husky_pose_t()
    pose.utime, pose.x, pose.y, pose.theta = 1_700_000_000_123_456, 1.5, -2.0, 3.0
    pose.covariance = [float(i) for i in range(9)]
    pose.valid = True
    decoded = husky_pose_t.decode(pose.encode())
    assert (decoded.utime, decoded.x, decoded.y, decoded.theta, decoded.valid) == (
        pose.utime, 1.5, -2.0, 3.0, True)
    assert list(decoded.covariance) == pose.covariance
    command = husky_command_t()
    command.utime, command.v, command.omega = 42, 0.5, -1.25
    decoded = husky_command_t.decode(command.encode())
    assert (decoded.utime, decoded.v, decoded.omega) == (42, 0.5, -1.25)
    with pytest.raises(ValueError):  # a message of the other type
        husky_pose_t.decode(command.encode())


def test_lcm_is_pinned_to_the_generator():
    import importlib.metadata
    import re

    pyproject = (LCMTYPES.parent.parent.parent / "pyproject.toml").read_text()
    pinned = re.search(r'"lcm==([0-9.]+)"', pyproject).group(1)
    header = (LCMTYPES / "__init__.py").read_text()
    assert f"lcm-gen {pinned}" in header and importlib.metadata.version("lcm") == pinned
