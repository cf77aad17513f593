"""Meshcat around a simulation: the drawer in the diagram, the recorded replay, the CLI."""

import base64
import json
import re
import time

import msgpack
import numpy as np
import pytest
from pydrake.geometry import Meshcat, MeshcatParams

from diagrams import MakeNavigationDiagram
from drake_nav.cli import main
from drake_nav.scenario import load_scenario
from drake_nav.simulation import simulate


def replay_commands(html: str) -> list[dict]:
    """The Meshcat commands a static HTML page replays (embedded as base64 msgpack)."""
    blobs = re.findall(r'fetch\("data:[^;]*;base64,([^"]*)"\)', html)
    return [msgpack.unpackb(base64.b64decode(blob)) for blob in blobs]


def test_diagram_feeds_the_drawer_every_input():
    meshcat = Meshcat(MeshcatParams(host="localhost"))
    diagram = MakeNavigationDiagram(load_scenario("lab_single_cube"), "pd", meshcat=meshcat)
    drawer = diagram.GetSubsystemByName("meshcat_drawer")
    context = diagram.CreateDefaultContext()
    drawer_context = drawer.GetMyContextFromRoot(context)
    for name in ("pose", "path", "reference", "local_goal"):
        assert drawer.GetInputPort(name).HasValue(drawer_context), name
    assert not MakeNavigationDiagram(load_scenario("lab_single_cube"), "pd").HasSubsystemNamed(
        "meshcat_drawer")


def test_simulation_records_the_robot_for_replay():
    meshcat = Meshcat(MeshcatParams(host="localhost"))
    result = simulate(load_scenario("lab_single_cube"), "pd", meshcat=meshcat, time_limit=3.0)
    (animation,) = [c for c in replay_commands(meshcat.StaticHtml())
                    if c["type"] == "set_animation"]
    assert animation["options"]["play"]
    clips = {a["path"]: a["clip"] for a in animation["animations"]}
    robot = clips["/drake/navigation/robot"]
    (position,) = [t for t in robot["tracks"] if t["name"] == ".position"]
    times = np.array([k["time"] for k in position["keys"]]) / robot["fps"]
    recorded = np.array([k["value"] for k in position["keys"]])
    assert len(times) >= 50 and times[-1] == pytest.approx(3.0, abs=0.05)
    for i in range(2):  # the replay puts the robot where the simulation had it
        logged = np.interp(times, result.times, result.poses[:, i])
        assert recorded[:, i] == pytest.approx(logged, abs=0.03)
    # The trail appears piece by piece, in order.
    shown = [clips[p]["tracks"][0]["keys"][-1]["time"] for p in sorted(clips)
             if "/trajectory/" in p]
    assert len(shown) >= 5 and shown == sorted(shown)


def test_cli_meshcat_runs_in_real_time_and_prints_the_url(tmp_path, capsys):
    started = time.perf_counter()
    assert main(["simulate", "lab_single_cube", "--meshcat", "--time-limit", "0.6",
                 "--json", str(tmp_path / "run.json")]) == 0
    assert time.perf_counter() - started >= 0.6
    assert json.loads((tmp_path / "run.json").read_text())["wall_time_s"] >= 0.55
    assert re.search(r"Meshcat is at http://localhost:\d+", capsys.readouterr().err)


def test_cli_html_that_cannot_be_written_is_bad_input(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["simulate", "lab_single_cube", "--time-limit", "0.2",
                 "--html", str(blocker / "replay.html")]) == 2
    assert "--html: cannot write" in capsys.readouterr().err
