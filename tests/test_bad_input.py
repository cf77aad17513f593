"""Bad input through every entry point (issue 9, item 1): one table of cases.

Each row is a kind of bad input given to one entry point — the CLI (``drake-nav
simulate | hardware | bench``, in a subprocess for at least one row per command), the
Python API (``load_scenario``, ``scenario_from_yaml``, ``simulate``,
``MakeNavigationDiagram``, ``load_barn_worlds``), scenario, robot-model and BARN files,
and what the robot reports over LCM. Every one must give a typed error
(``drake_nav.errors.InputError``) whose message names where (file, field or point)
and why; the CLI must exit 2 with exactly one line on stderr and no traceback.
"""

from __future__ import annotations

import dataclasses as dc
import json
import math
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from diagrams import MakeNavigationDiagram
from drake_nav import options
from drake_nav.barn import load_barn_worlds
from drake_nav.cli import main
from drake_nav.errors import InputError
from drake_nav.hardware import runner
from drake_nav.hardware.lcmtypes import husky_pose_t
from drake_nav.scenario import ROBOTS_DIR, load_scenario, scenario_from_yaml
from drake_nav.simulation import simulate

GOOD = """\
name: site
robot: {model: husky_a200}
bounds: {min: [-10.0, -10.0], max: [10.0, 10.0]}
start: [0.0, 0.0, 0.0]
goals: [[-4.0, 0.0], [4.0, 4.0]]
obstacles:
  - polygon: [[-2.45, -0.45], [-1.55, -0.45], [-1.55, 0.45], [-2.45, 0.45]]
  - cylinder: {center: [3.0, -3.0], radius: 0.3}
    modelled: false
"""
CUBE = "[[-2.45, -0.45], [-1.55, -0.45], [-1.55, 0.45], [-2.45, 0.45]]"
# Four walls around the goal [4, 4] that touch at their ends: a closed room.
ROOM = """
  - polygon: [[2.5, 2.5], [5.5, 2.5], [5.5, 2.7], [2.5, 2.7]]
  - polygon: [[2.5, 5.3], [5.5, 5.3], [5.5, 5.5], [2.5, 5.5]]
  - polygon: [[2.5, 2.7], [2.7, 2.7], [2.7, 5.3], [2.5, 5.3]]
  - polygon: [[5.3, 2.7], [5.5, 2.7], [5.5, {top}], [5.3, {top}]]
"""
HUSKY = (ROBOTS_DIR / "husky_a200.yaml").read_text()
BARN_WORLD = {"index": 3, "cylinder_radius": 0.075, "cylinders": [[-1.0, 6.0], [-3.5, 8.0]],
              "start": [-2.25, 3.0, 1.57], "goal": [-2.25, 13.0],
              "reference_path_length": 10.5}


def edit(old: str, new: str, text: str = GOOD) -> str:
    assert old in text, old
    return text.replace(old, new)


def room(top: float = 5.3) -> str:
    """GOOD with the room around its second goal; ``top`` < 5.3 opens its right wall."""
    return GOOD + ROOM.format(top=top)


def barn(world=None, **top) -> dict:
    return {"success_radius_m": 1.0, "timeout_s": 100.0, "worlds": [world or BARN_WORLD],
            **top}


def barn_world(**changes) -> dict:
    return barn({**BARN_WORLD, **changes})


def pose(x: float, y: float) -> husky_pose_t:
    message = husky_pose_t()
    message.x, message.y, message.covariance, message.valid = x, y, [0.0] * 9, True
    return message


@dc.dataclass
class Case:
    """``entry`` given ``make(tmp_path)``; the message must contain ``where`` (the
    file, field or point, after ``{tmp}`` is replaced by tmp_path) and ``reason``."""

    kind: str
    entry: str
    make: Callable[[Path], object]
    where: str
    reason: str


def file(name: str, content: str | bytes | dict):
    """make(): writes ``content`` (text, bytes or JSON) to tmp_path / name; its path."""
    def make(tmp: Path) -> Path:
        path = tmp / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, dict):
            path.write_text(json.dumps(content))
        elif isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)
        return path
    return make


def argv(*args: str, files: dict | None = None):
    """make(): the command line, ``{tmp}`` replaced; writes ``files`` first."""
    def make(tmp: Path) -> list[str]:
        for name, content in (files or {}).items():
            file(name, content)(tmp)
        return [a.replace("{tmp}", str(tmp)) for a in args]
    return make


def given(value):
    return lambda tmp: value


def robot_file(content: str):
    """make(): a scenario using robot ``bad_bot`` whose model file is ``content`` (the
    robot-model folder is then tmp_path / "robots")."""
    def make(tmp: Path) -> str:
        file("robots/bad_bot.yaml", content)(tmp)
        return edit("{model: husky_a200}", "{model: bad_bot}")
    return make


SCENARIO = load_scenario("lab_single_cube")
ROBOT_FILE = "{tmp}/robots/bad_bot.yaml"

CASES = [
    # --- missing, unreadable or wrong kind of file
    Case("missing file", "cli subprocess", argv("simulate", "{tmp}/nowhere.yaml"),
         "{tmp}/nowhere.yaml", "file not found"),
    Case("missing file", "load_scenario", given("no_such_site"), "no_such_site.yaml",
         "file not found"),
    Case("missing file", "load_barn_worlds", given(Path("/nonexistent/barn.json")),
         "/nonexistent/barn.json", "file not found"),
    Case("missing file", "cli", argv("hardware", "{tmp}/nowhere.yaml"),
         "{tmp}/nowhere.yaml", "file not found"),
    Case("directory as scenario", "cli", argv("simulate", "{tmp}"), "{tmp}", "is a directory"),
    Case("directory as BARN file", "load_barn_worlds", given(Path("/tmp")), "/tmp",
         "is a directory"),
    Case("not YAML", "load_scenario", file("bad.yaml", "name: [unclosed\n"), "{tmp}/bad.yaml",
         "not valid YAML at line"),
    Case("not YAML", "scenario_from_yaml", given("robot: {model: husky_a200\n"), "site.yaml",
         "not valid YAML"),
    Case("YAML nested too deeply", "scenario_from_yaml", given("[" * 5000), "site.yaml",
         "nested too deeply"),
    Case("not a mapping", "scenario_from_yaml", given("- 1\n- 2\n"), "site.yaml",
         "expected a mapping"),
    Case("empty file", "load_scenario", file("empty.yaml", ""), "{tmp}/empty.yaml", "empty"),
    Case("not UTF-8", "load_scenario", file("latin.yaml", b"name: caf\xe9\n"),
         "{tmp}/latin.yaml", "not UTF-8 text (byte 0xe9 at offset 9)"),
    Case("not UTF-8", "load_barn_worlds", file("latin.json", b'{"worlds": "\xff"}'),
         "{tmp}/latin.json", "not a JSON file"),
    Case("not JSON", "load_barn_worlds", file("barn.json", "worlds: []"), "{tmp}/barn.json",
         "not a JSON file"),
    Case("not text", "scenario_from_yaml", given(b"name: x"), "site.yaml", "expected YAML text"),
    Case("not a name or path", "load_scenario", given(42), "scenario",
         "expected a scenario name or a path"),
    # --- unknown keys and wrong types
    Case("unknown key", "scenario_from_yaml", given(GOOD + "colour: red\n"), "site.yaml: colour",
         "unknown field 'colour'"),
    Case("unknown key", "load_scenario",
         file("s.yaml", edit("radius: 0.3}", "radius: 0.3, height: 2}")),
         "{tmp}/s.yaml: obstacles[1].cylinder.height", "unknown field"),
    Case("unknown key", "robot model file", robot_file(HUSKY + "colour: yellow\n"),
         f"{ROBOT_FILE}: colour", "unknown field"),
    Case("name with a path", "scenario_from_yaml", given(edit("name: site", "name: ../../x")),
         "site.yaml: name", "cannot name output files"),
    Case("wrong type", "scenario_from_yaml", given(edit("modelled: false", "modelled: maybe")),
         "site.yaml: obstacles[1].modelled", "true or false"),
    Case("wrong type", "scenario_from_yaml",
         given(edit("start: [0.0, 0.0, 0.0]", "start: [zero, 0.0, 0.0]")), "start[0]",
         "expected a number"),
    Case("wrong type", "MakeNavigationDiagram",
         given({"scenario": dc.replace(SCENARIO, start=["0", 0.0, 0.0])}),
         "lab_single_cube: start[0]", "expected a number"),
    Case("not a Scenario", "simulate", given({"scenario": "lab_single_cube"}), "<scenario>",
         "expected a Scenario"),
    Case("wrong type", "load_barn_worlds", file("b.json", barn_world(index="3")),
         "worlds[0].index", "expected an integer"),
    Case("wrong type", "load_barn_worlds",
         file("b.json", barn_world(cylinders=[[True, 1.0]])), "worlds[0].cylinders",
         "finite [x, y] pairs"),
    Case("wrong type", "load_barn_worlds", file("b.json", barn_world(start="north")),
         "worlds[0].start", "expected 3 finite numbers"),
    Case("wrong type", "load_barn_worlds", file("b.json", barn(timeout_s="100")), "timeout_s",
         "positive number"),
    Case("missing field", "robot model file",
         robot_file(HUSKY.replace("track: 0.555", "")), f"{ROBOT_FILE}: track",
         "required field is missing"),
    # --- NaN, infinity and huge numbers
    Case("NaN", "scenario_from_yaml",
         given(edit("start: [0.0, 0.0, 0.0]", "start: [0.0, .nan, 0.0]")), "start[1]",
         "must be finite"),
    Case("infinity", "load_scenario", file("s.yaml", edit("radius: 0.3}", "radius: .inf}")),
         "obstacles[1].cylinder.radius", "must be finite"),
    Case("overflow to infinity", "scenario_from_yaml",
         given(edit("[-4.0, 0.0]", "[-4.0, 1e400]")), "goals[0][1]", "must be finite"),
    Case("huge number", "scenario_from_yaml",
         given(edit("max: [10.0, 10.0]", "max: [1.0e12, 10.0]")), "bounds.max[0]",
         "at most 1e+08 in magnitude"),
    Case("huge number", "load_barn_worlds",
         file("b.json", barn_world(cylinders=[[1e300, 6.0]])), "obstacles[0].cylinder.center[0]",
         "at most 1e+08"),
    Case("NaN", "load_barn_worlds",
         file("b.json", json.dumps(barn()).replace("1.57", "NaN")), "worlds[0].start",
         "expected 3 finite numbers"),
    Case("NaN", "robot model file", robot_file(HUSKY.replace("v_max: 1.0", "v_max: .nan")),
         f"{ROBOT_FILE}: v_max", "must be finite"),
    Case("NaN", "cli subprocess", argv("simulate", "lab_single_cube", "--time-limit", "nan"),
         "--time-limit", "must be positive"),
    Case("NaN", "simulate", given({"scenario": SCENARIO, "time_limit": math.nan}), "time_limit",
         "must be positive"),
    Case("NaN", "MakeNavigationDiagram", given({"scenario": SCENARIO, "log_period": math.nan}),
         "log_period", "finite"),
    Case("NaN", "MakeNavigationDiagram",
         given({"scenario": dc.replace(SCENARIO, goals=[[math.nan, 0.0]])}), "goals[0][0]",
         "must be finite"),
    Case("infinity", "cli", argv("bench", "nmpc", "--time-limit", "inf"), "--time-limit",
         "must be positive"),
    Case("huge number", "cli", argv("simulate", "lab_single_cube", "--time-limit", "1e308"),
         "--time-limit", "at most 86400 s"),
    Case("huge number", "scenario_from_yaml", given(GOOD + "time_limit: 1.0e7\n"), "time_limit",
         "at most 86400"),
    Case("huge number", "scenario_from_yaml",
         given(GOOD + "sensor: {rate_hz: 1.0e6}\n"), "sensor.rate_hz", "at most 1000"),
    Case("zero-length time", "cli", argv("simulate", "lab_single_cube", "--time-limit", "0"),
         "--time-limit", "must be positive"),
    Case("zero-length time", "scenario_from_yaml", given(GOOD + "time_limit: 0\n"),
         "site.yaml: time_limit", "must be a positive number"),
    Case("zero-length time", "simulate", given({"scenario": SCENARIO, "time_limit": 0.0}),
         "time_limit", "must be positive"),
    # --- polygons
    Case("polygon with 2 vertices", "scenario_from_yaml",
         given(edit(CUBE, "[[-2.45, -0.45], [-1.55, -0.45]]")), "obstacles[0].polygon",
         "at least 3 vertices"),
    Case("self-intersecting polygon", "scenario_from_yaml",
         given(edit(CUBE, "[[-2.45, -0.45], [-1.55, 0.45], [-1.55, -0.45], [-2.45, 0.45]]")),
         "obstacles[0].polygon", "intersects itself"),
    Case("self-intersecting polygon", "cli",
         argv("simulate", "{tmp}/bowtie.yaml", files={"bowtie.yaml": edit(
             CUBE, "[[-2.45, -0.45], [-1.55, 0.45], [-1.55, -0.45], [-2.45, 0.45]]")}),
         "{tmp}/bowtie.yaml: obstacles[0].polygon", "intersects itself"),
    Case("collinear polygon", "scenario_from_yaml",
         given(edit(CUBE, "[[-2.45, -0.45], [-1.55, -0.45], [-0.65, -0.45]]")),
         "obstacles[0].polygon", "no area"),
    Case("duplicate vertex", "scenario_from_yaml",
         given(edit(CUBE, "[[-2.45, -0.45], [-1.55, -0.45], [-1.55, -0.45], [-1.55, 0.45]]")),
         "obstacles[0].polygon[2]", "repeats vertex 1"),
    Case("closing vertex repeated", "scenario_from_yaml",
         given(edit(CUBE, "[[-2.45, -0.45], [-1.55, -0.45], [-1.55, 0.45], [-2.45, -0.45]]")),
         "obstacles[0].polygon[3]", "repeats vertex 0"),
    Case("obstacle with no shape", "scenario_from_yaml", given(edit(f"- polygon: {CUBE}", "- {}")),
         "obstacles[0]", "exactly one of"),
    # --- negative or zero sizes
    Case("negative radius", "scenario_from_yaml", given(edit("radius: 0.3}", "radius: -0.3}")),
         "obstacles[1].cylinder.radius", "positive"),
    Case("negative radius", "scenario_from_yaml",
         given(edit("{model: husky_a200}", "{model: husky_a200, radius: -0.5}")), "robot.radius",
         "positive"),
    Case("negative radius", "robot model file",
         robot_file(HUSKY.replace("radius: 0.60", "radius: -0.60")), f"{ROBOT_FILE}: radius",
         "positive"),
    Case("negative radius", "load_barn_worlds", file("b.json", barn_world(cylinder_radius=-1)),
         "worlds[0].cylinder_radius", "positive"),
    Case("radius inside the footprint", "robot model file",
         robot_file(HUSKY.replace("radius: 0.60", "radius: 0.40")), f"{ROBOT_FILE}: radius",
         "does not circumscribe"),
    Case("command timeout too short", "robot model file",
         robot_file(HUSKY.replace("command_timeout: 0.25", "command_timeout: 0.01")),
         f"{ROBOT_FILE}: command_timeout", "at least 0.05 s"),
    Case("robot model not YAML", "robot model file", robot_file("radius: [0.6\n"), ROBOT_FILE,
         "not valid YAML"),
    Case("bad robot model file", "cli", argv("simulate", "{tmp}/s.yaml", files={
        "s.yaml": edit("{model: husky_a200}", "{model: bad_bot}"),
        "robots/bad_bot.yaml": HUSKY.replace("v_max: 1.0", "v_max: 0")}),
        f"{ROBOT_FILE}: v_max", "positive"),
    # --- unknown robot: names the robot-model file it looked for
    Case("unknown robot", "scenario_from_yaml",
         given(edit("{model: husky_a200}", "{model: segway}")), "site.yaml: robot.model",
         f"there is no {ROBOTS_DIR / 'segway.yaml'}"),
    Case("unknown robot", "cli subprocess", argv("simulate", "{tmp}/s.yaml", files={
        "s.yaml": edit("{model: husky_a200}", "{model: segway}")}), "{tmp}/s.yaml: robot.model",
        "segway.yaml (known: husky_a200, husky_a200_ros2, jackal)"),
    # --- start and goals
    Case("start outside the bounds", "scenario_from_yaml",
         given(edit("start: [0.0, 0.0, 0.0]", "start: [20.0, 0.0, 0.0]")), "start",
         "[20.0, 0.0] is outside the bounds"),
    Case("goal outside the bounds", "load_scenario",
         file("s.yaml", edit("[4.0, 4.0]", "[4.0, 11.0]")), "{tmp}/s.yaml: goals[1]",
         "outside the bounds"),
    Case("robot across the bounds", "scenario_from_yaml",
         given(edit("[4.0, 4.0]", "[4.0, 9.7]")), "goals[1]", "crosses the bounds by 0.300 m"),
    Case("start inside an obstacle", "scenario_from_yaml",
         given(edit("start: [0.0, 0.0, 0.0]", "start: [-2.0, 0.0, 0.0]")), "start",
         "[-2.0, 0.0] is inside obstacle obstacles[0]"),
    Case("goal inside an obstacle", "scenario_from_yaml", given(edit("[4.0, 4.0]", "[3.0, -3.0]")),
         "goals[1]", "inside obstacle obstacles[1]"),
    Case("robot overlapping an obstacle", "scenario_from_yaml",
         given(edit("[-4.0, 0.0]", "[-1.2, 0.0]")), "goals[0]", "overlaps obstacle obstacles[0]"),
    Case("start inside an obstacle", "MakeNavigationDiagram",
         given({"scenario": dc.replace(SCENARIO, start=[-2.0, 0.0, 0.0])}),
         "lab_single_cube: start", "inside obstacle"),
    Case("no goal", "scenario_from_yaml", given(edit("goals: [[-4.0, 0.0], [4.0, 4.0]]",
                                                     "goals: []")), "goals", "at least one goal"),
    # --- reachability: a goal enclosed by obstacles that touch, or behind a narrow gap
    Case("goal enclosed by touching obstacles", "scenario_from_yaml", given(room()), "goals[1]",
         "[4.0, 4.0] cannot be reached from the start [0.0, 0.0]"),
    Case("goal behind a gap narrower than the robot", "scenario_from_yaml",
         given(room(top=4.5)), "goals[1]", "narrower than the robot (1.2 m)"),
    Case("goal enclosed by touching obstacles", "cli",
         argv("simulate", "{tmp}/room.yaml", files={"room.yaml": room()}),
         "{tmp}/room.yaml: goals[1]", "cannot be reached"),
    # --- options of the CLI and of the Python API
    Case("JSON into an unwritable path", "cli subprocess",
         argv("simulate", "lab_single_cube", "--json", "{tmp}/file.txt/out.json",
              files={"file.txt": "not a directory"}),
         "--json", "{tmp}/file.txt is not a directory"),
    Case("JSON into a directory", "cli", argv("bench", "erg", "--quick", "--json", "{tmp}"),
         "--json", "is a directory"),
    Case("replay into a directory", "cli", argv("simulate", "lab_single_cube", "--html", "{tmp}"),
         "--html", "is a directory"),
    Case("plots into a file", "cli",
         argv("simulate", "lab_single_cube", "--plots", "{tmp}/f", files={"f": ""}), "--plots",
         "is a file, not a directory"),
    Case("negative seed", "cli", argv("simulate", "lab_single_cube", "--seed", "-1"), "--seed",
         "must not be negative"),
    Case("negative seed", "simulate", given({"scenario": SCENARIO, "seed": -1}), "seed",
         "must not be negative"),
    Case("unknown method", "cli", argv("simulate", "lab_single_cube", "--method", "teleport"),
         "--method", "invalid choice"),
    Case("unknown method", "MakeNavigationDiagram",
         given({"scenario": SCENARIO, "method": "teleport"}), "method", "unknown method"),
    Case("unknown plant", "simulate", given({"scenario": SCENARIO, "plant": "rubber"}), "plant",
         "unknown plant 'rubber'"),
    Case("negative real-time rate", "simulate", given({"scenario": SCENARIO,
                                                       "realtime_rate": -1.0}),
         "realtime_rate", ">= 0"),
    Case("LCM faults without LCM", "simulate", given({"scenario": SCENARIO, "lcm_faults": [1]}),
         "lcm_faults", "via_lcm=True"),
    Case("zero count", "cli subprocess", argv("bench", "erg", "--scenes", "0"), "--scenes",
         "must be at least 1"),
    Case("zero count", "cli", argv("bench", "viz", "--repeats", "0"), "--repeats",
         "must be at least 1"),
    Case("not a number", "cli", argv("bench", "erg", "--steps", "many"), "--steps",
         "expected an integer, got 'many'"),
    Case("empty BARN file", "load_barn_worlds", file("b.json", {"success_radius_m": 1.0,
                                                               "timeout_s": 100.0,
                                                               "worlds": []}),
         "worlds", "the list is empty"),
    Case("repeated BARN world", "load_barn_worlds",
         file("b.json", {**barn(), "worlds": [BARN_WORLD, BARN_WORLD]}), "worlds[1].index",
         "index 3 repeats worlds[0]"),
    # --- hardware: the LCM URL and what the robot reports
    Case("unknown LCM provider", "cli", argv("hardware", "lab_single_cube", "--lcm-url",
                                             "carrier-pigeon://home"),
         "--lcm-url", "unknown LCM provider 'carrier-pigeon'"),
    Case("LCM URL that cannot be opened", "cli",
         argv("hardware", "lab_single_cube", "--lcm-url", "file://{tmp}/no/log.lcm?mode=r"),
         "--lcm-url", "cannot open"),
    Case("no pose from the robot", "cli subprocess",
         argv("hardware", "lab_single_cube", "--lcm-url", "memq://",
              "--first-pose-timeout", "0.2"),
         "LCM channel HUSKY_POSE", "no valid pose within 0.2 s"),
    Case("robot outside the bounds", "start_from_robot", given(pose(12.0, 0.0)),
         "LCM channel HUSKY_POSE (the robot's pose): start", "outside the bounds"),
    Case("robot inside an obstacle", "start_from_robot", given(pose(-2.0, 0.0)),
         "LCM channel HUSKY_POSE (the robot's pose): start", "inside obstacle"),
    Case("NaN pose from the robot", "start_from_robot", given(pose(math.nan, 0.0)),
         "LCM channel HUSKY_POSE (the robot's pose): start[0]", "must be finite"),
    Case("robot clock off", "check_clock", given(pose(0.0, 0.0)), "LCM channel HUSKY_POSE: utime",
         "behind this computer's"),
]


def _call(entry: str, argument) -> str:
    """Gives ``argument`` to the Python entry point; returns the InputError it raised."""
    calls = {
        "load_scenario": load_scenario,
        "scenario_from_yaml": lambda text: scenario_from_yaml(text, source="site.yaml"),
        "robot model file": lambda text: scenario_from_yaml(text, source="site.yaml"),
        "load_barn_worlds": load_barn_worlds,
        "simulate": lambda kwargs: simulate(**kwargs),
        "MakeNavigationDiagram": lambda kwargs: MakeNavigationDiagram(**kwargs),
        "start_from_robot": lambda message: runner.start_from_robot(SCENARIO, message),
        "check_clock": lambda message: runner.check_clock(message, now=5.0, tolerance=0.25),
    }
    with pytest.raises(InputError) as caught:
        calls[entry](argument)
    return str(caught.value)


def _run_cli(entry: str, args: list[str], capsys) -> str:
    """Runs the CLI; checks exit code 2 and a one-line stderr; returns that line."""
    if entry == "cli subprocess":
        process = subprocess.run([sys.executable, "-m", "drake_nav.cli", *args],
                                 capture_output=True, text=True, timeout=120)
        code, stderr = process.returncode, process.stderr
    else:
        code = main(args)
        stderr = capsys.readouterr().err
    assert code == 2, stderr
    assert "Traceback" not in stderr
    assert stderr.count("\n") == 1 and stderr.startswith("drake-nav: error: "), stderr
    return stderr


@pytest.mark.parametrize("case", CASES, ids=[f"{c.entry}: {c.kind}" for c in CASES])
def test_bad_input_gives_a_typed_error_naming_where_and_why(case, tmp_path, capsys,
                                                            monkeypatch):
    argument = case.make(tmp_path)
    if (tmp_path / "robots").is_dir():  # the case's robot models
        monkeypatch.setattr("drake_nav.scenario.ROBOTS_DIR", tmp_path / "robots")
    if case.entry.startswith("cli"):
        message = _run_cli(case.entry, argument, capsys)
    else:
        message = _call(case.entry, argument)
    assert case.where.replace("{tmp}", str(tmp_path)) in message
    assert case.reason.replace("{tmp}", str(tmp_path)) in message


def test_every_kind_of_the_issue_is_in_the_table():
    kinds = {c.kind for c in CASES}
    entries = {c.entry for c in CASES}
    for kind in ("missing file", "not YAML", "unknown key", "NaN", "polygon with 2 vertices",
                 "self-intersecting polygon", "negative radius", "unknown robot",
                 "start outside the bounds", "goal outside the bounds",
                 "start inside an obstacle", "goal inside an obstacle",
                 "goal enclosed by touching obstacles"):
        assert kind in kinds, kind
    commands = {c.make(Path("/tmp"))[0] for c in CASES if c.entry == "cli subprocess"}
    assert commands == {"simulate", "hardware", "bench"}
    assert {"load_scenario", "scenario_from_yaml", "simulate", "MakeNavigationDiagram",
            "load_barn_worlds", "robot model file", "start_from_robot"} <= entries


@pytest.mark.parametrize("text", [
    GOOD.replace("obstacles:", "obstacles: []\nunused:").split("unused:")[0],  # no obstacles
    room(top=3.5),  # the room, with a 1.8 m door
    GOOD.replace("max: [10.0, 10.0]", "max: [1e1, 1.0e+1]"),  # YAML 1.2 exponents
    "\ufeff" + GOOD,  # a byte-order mark
])
def test_unusual_but_good_input_loads(text):
    scenario = scenario_from_yaml(text)
    assert scenario.goals[-1] == [4.0, 4.0]


def test_a_failed_json_write_leaves_the_old_file_whole(tmp_path, monkeypatch):
    out = tmp_path / "result.json"
    out.write_text('{"old": true}\n')

    def fail(*args):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(options.os, "replace", fail)
    with pytest.raises(InputError, match="No space left on device"):
        options.write_text_atomically(out, '{"new": true}\n')
    assert out.read_text() == '{"old": true}\n'
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"]  # no temporary left
    monkeypatch.undo()
    options.write_text_atomically(out, '{"new": true}\n')
    assert json.loads(out.read_text()) == {"new": True}


def test_json_has_no_nan_or_infinity():
    text = options.json_text({"a": math.nan, "b": [1.0, -math.inf], "c": {"d": 2}})
    assert json.loads(text) == {"a": None, "b": [1.0, None], "c": {"d": 2}}


@pytest.mark.parametrize("plant", ["kinematic", "realistic"])
def test_a_broken_command_stops_the_simulated_base(plant):
    """A NaN or infinite command (a broken controller) is applied as 0, as the
    Husky's driver does, rather than making the state NaN (which stalls the
    integrator)."""
    from pydrake.systems.analysis import Simulator

    from diagrams.station import PLANTS

    base = PLANTS[plant](SCENARIO.robot_model, initial_pose=(1.0, 2.0, 0.5))
    context = base.CreateDefaultContext()
    base.get_input_port().FixValue(context, [math.nan, math.inf])
    Simulator(base, context).AdvanceTo(1.0)
    assert base.GetOutputPort("pose").Eval(context).tolist() == [1.0, 2.0, 0.5]
