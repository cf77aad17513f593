"""``drake-nav``: the command line (docs/cli.md).

Exit codes: 0 the command ran (a simulation that collides still exits 0: its JSON
says so; ``--require-success`` makes a failed mission exit 1), 2 bad input (a
one-line message, no traceback), 1 anything else.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import traceback
from pathlib import Path

from drake_nav import options
from drake_nav.errors import InputError


class _Parser(argparse.ArgumentParser):
    """Reports a bad command line as a one-line InputError (exit 2)."""

    def error(self, message):
        raise InputError(message, source="command line")


def main(argv: list[str] | None = None) -> int:
    parser = _Parser(prog="drake-nav", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _add_simulate(commands)
    _add_hardware(commands)
    _add_plan(commands)
    _add_import_map(commands)
    _add_bench(commands)
    _add_report(commands)
    try:
        args = parser.parse_args(argv)
        return args.run(args)
    except InputError as error:
        print(f"drake-nav: error: {error}".splitlines()[0], file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 1
    except Exception as error:  # noqa: BLE001 - the CLI's last line of defence
        if os.environ.get("DRAKE_NAV_DEBUG"):
            traceback.print_exc()
        message = f"drake-nav: internal error: {type(error).__name__}: {error}"
        print(message.splitlines()[0], file=sys.stderr)
        return 1


def _add_simulate(commands) -> None:
    from diagrams import METHODS

    p = commands.add_parser("simulate", help="simulate a scenario and score the run")
    p.add_argument("scenario", help="a scenario name in models/ or a path to a YAML file")
    p.add_argument("--method", default="veshp+erg", choices=METHODS)
    p.add_argument("--no-unmodelled", action="store_true",
                   help="remove the unmodelled obstacles from the world")
    p.add_argument("--config", default=None,
                   help="how to simulate: a YAML file of SimulationConfig (seed, plant, "
                        "perception, log period, LCM URL, integrator), or a name in "
                        "models/simulation/ (default: default.yaml's values)")
    p.add_argument("--plant", default=None, choices=("kinematic", "realistic"),
                   help="the simulated base: eq. (7) (default), or with velocity lag and "
                        "acceleration limits; replaces the config's")
    p.add_argument("--seed", type=options.argument(options.check_seed, int), default=None,
                   help="seed of the simulated pose sensor's noise and drops (default 0); "
                        "replaces the config's")
    p.add_argument("--time-limit", type=options.argument(options.check_seconds), default=None,
                   help="simulated seconds before giving up (default: the scenario's)")
    p.add_argument("--via-lcm", action="store_true",
                   help="run the hardware diagram against the fake Husky over LCM memq://")
    p.add_argument("--perception", default=None, choices=("lidar", "oracle"),
                   help="lidar (default; oracle with --via-lcm): sense the unmodelled "
                        "obstacles and replan; oracle: the governor knows them from t = 0")
    p.add_argument("--latency", default=0.0,
                   type=options.argument(lambda s: options.check_nonnegative(s, "--latency")),
                   help="with --via-lcm: the fake Husky's pose latency (s), with jitter")
    p.add_argument("--profile", default=None,
                   help="the governor's and stabilizer's parameter set in models/profiles/ "
                        "(default fast; paper: the paper's, as in Table 1)")
    p.add_argument("--meshcat", action="store_true",
                   help="show the run live in Meshcat, in real time (prints the URL)")
    p.add_argument("--html", type=_output_file("--html"), default=None,
                   help="write a replay of the run here (one HTML file, no server needed)")
    p.add_argument("--plots", type=options.argument(options.check_output_dir, Path),
                   default=None, help="write the paper's figures here")
    p.add_argument("--json", type=_output_file("--json"), default=None,
                   help="write the result here (default: print it)")
    p.add_argument("--require-success", action="store_true",
                   help="exit 1 unless every goal is reached with no violated constraint")
    p.set_defaults(run=_simulate)


def _simulate(args) -> int:
    from drake_nav.scenario import load_scenario
    from drake_nav.simulation import simulate
    from drake_nav.simulation_config import load_simulation_config
    from drake_nav.visualization import meshcat_view

    from drake_nav.governor.parameters import load_profile

    if args.profile is not None:
        load_profile(args.profile, "--profile")
    config = None if args.config is None else load_simulation_config(args.config)
    scenario = load_scenario(args.scenario)
    meshcat = None
    if args.meshcat or args.html is not None:
        meshcat = meshcat_view.open_view(interactive=args.meshcat)
    result = simulate(
        scenario, args.method, config=config,
        include_unmodelled=not args.no_unmodelled, time_limit=args.time_limit,
        plant=args.plant, seed=args.seed, via_lcm=args.via_lcm, latency=args.latency,
        meshcat=meshcat, realtime_rate=1.0 if args.meshcat else None,
        perception=args.perception, profile=args.profile,
    )
    summary = result.summary
    if summary.get("blocked"):
        print(f"drake-nav: blocked: {summary['blocked']}".splitlines()[0], file=sys.stderr)
    if args.html is not None:
        meshcat_view.write_replay(meshcat, args.html)
    if args.plots is not None:
        from drake_nav.visualization.plots import write_plots

        write_plots(result, args.plots)
    _write_json(summary, args.json)
    if args.meshcat:
        meshcat_view.close_view(meshcat)
    success = summary["reached_goal"] and summary["constraint_violations"] == 0
    return 1 if args.require_success and not success else 0


def _check_positive(value: float | None, option: str) -> None:
    """For options checked after parsing (prefer ``type=options.argument(...)``)."""
    if value is not None and not (math.isfinite(value) and value > 0):
        raise InputError(f"must be positive, got {value}", field=option)


def _output_file(option: str):
    return options.argument(lambda path: options.check_output_file(path, option), Path)


def _add_hardware(commands) -> None:
    from diagrams import METHODS

    p = commands.add_parser("hardware", help="run a mission on the robot over LCM, in real time")
    p.add_argument("scenario", help="a scenario name in models/ or a path to a YAML file")
    p.add_argument("--method", default="veshp+erg", choices=METHODS)
    p.add_argument("--lcm-url", default="",
                   help="LCM URL shared with the robot (default: LCM's default URL, or "
                        "$LCM_DEFAULT_URL)")
    p.add_argument("--time-limit", type=options.argument(options.check_seconds), default=None,
                   help="seconds before stopping (default: the scenario's)")
    p.add_argument("--first-pose-timeout", type=options.argument(options.check_seconds),
                   default=10.0, help="seconds to wait for the robot's first pose")
    p.add_argument("--fake-husky", action="store_true",
                   help="drive the fake Husky in this process instead of a robot (a dry run)")
    p.add_argument("--config", default=None,
                   help="a SimulationConfig YAML file or a name in models/simulation/ "
                        "(seed, the fake Husky's plant, perception, log period, integrator; "
                        "always real time here)")
    p.add_argument("--json", type=_output_file("--json"), default=None,
                   help="write the summary here (default: print it)")
    p.set_defaults(run=_hardware)


def _hardware(args) -> int:
    from drake_nav.hardware.runner import open_lcm, run_hardware
    from drake_nav.scenario import load_scenario
    from drake_nav.simulation_config import load_simulation_config

    scenario = load_scenario(args.scenario)
    config = None if args.config is None else load_simulation_config(args.config)
    options.check_lcm_url(args.lcm_url, "--lcm-url")
    summary = run_hardware(
        scenario, args.method, lcm=open_lcm(args.lcm_url), fake_husky=args.fake_husky,
        time_limit=args.time_limit, first_pose_timeout=args.first_pose_timeout,
        config=config,
    )
    _write_json(summary, args.json)
    return 1 if summary["stopped"] == "interrupted" else 0


def _add_plan(commands) -> None:
    p = commands.add_parser("plan", help="shortest admissible paths with VESHP")
    p.add_argument("scenario", help="a scenario name in models/ or a path to a YAML file")
    p.add_argument("--start", type=float, nargs=2, metavar=("X", "Y"))
    p.add_argument("--goal", type=float, nargs=2, metavar=("X", "Y"))
    p.add_argument("--queries", type=Path, default=None,
                   help='a JSON list of {"start": [x, y], "goal": [x, y]}')
    p.add_argument("--clearance", type=float, default=0.0,
                   help="margin (m) beyond the robot radius to keep from obstacles")
    p.add_argument("--json", type=Path, default=None,
                   help="write the answers here (default: print them)")
    p.set_defaults(run=_plan)


def _plan(args) -> int:
    """One answer per query, in order: {"length_m", "waypoints"} or {"error"}. A
    single --start/--goal query that fails exits 2; a queries file exits 0 and
    reports each failure in its entry."""
    from drake_nav.planning import PlanningError, VeshpPlanner
    from drake_nav.scenario import load_scenario

    single = args.start is not None or args.goal is not None
    if single == (args.queries is not None) or (single and None in (args.start, args.goal)):
        raise InputError("give either --start X Y --goal X Y, or --queries FILE",
                         source="command line")
    if not (args.clearance >= 0):
        raise InputError(f"must not be negative, got {args.clearance}", field="--clearance")
    queries = [(args.start, args.goal)] if single else _read_queries(args.queries)
    planner = VeshpPlanner.from_scenario(load_scenario(args.scenario), args.clearance)
    answers, first_error = [], None
    for start, goal in queries:
        try:
            path = planner.plan(start, goal)
            answers.append({"length_m": path.length, "waypoints": path.waypoints.tolist()})
        except PlanningError as error:
            answers.append({"error": str(error)})
            first_error = first_error or error
    _write_json(answers, args.json)
    if single and first_error is not None:
        raise first_error
    return 0


def _read_queries(path: Path) -> list:
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"cannot be read ({error})", source=str(path)) from None
    except json.JSONDecodeError as error:
        raise InputError(f"not valid JSON ({error})", source=str(path)) from None
    if not isinstance(data, list):
        raise InputError('expected a JSON list of {"start": [x, y], "goal": [x, y]}',
                         source=str(path))
    queries = []
    for i, query in enumerate(data):
        if not isinstance(query, dict) or set(query) != {"start", "goal"}:
            raise InputError('expected {"start": [x, y], "goal": [x, y]}', source=str(path),
                             field=f"[{i}]")
        for key in ("start", "goal"):
            value = query[key]
            if not (isinstance(value, list) and len(value) == 2 and all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
                raise InputError(f"expected [x, y], got {value!r}"[:80], source=str(path),
                                 field=f"[{i}].{key}")
        queries.append((query["start"], query["goal"]))
    return queries


def _add_import_map(commands) -> None:
    p = commands.add_parser("import-map", help="write a map file's obstacles as a scenario")
    p.add_argument("file", type=Path,
                   help="a ROS map_server YAML (occupancy grid) or an IFC model")
    p.add_argument("--storey", default=None,
                   help="IFC: the storey, by name or index (default: the lowest)")
    p.add_argument("--cut-height", type=float, default=None,
                   help="IFC: height (m) above the storey's floor of the cut (default 0.3)")
    p.add_argument("--robot", default="husky_a200", help="robot model (default husky_a200)")
    p.add_argument("--start", type=float, nargs=2, metavar=("X", "Y"), default=None)
    p.add_argument("--goal", type=float, nargs=2, metavar=("X", "Y"), default=None)
    p.add_argument("-o", "--output", type=_output_file("-o"), required=True,
                   help="the scenario file to write")
    p.set_defaults(run=_import_map)


def _import_map(args) -> int:
    """Default start and goal: two free points far apart (drake_nav.maps.export)."""
    from drake_nav.maps.export import import_map

    text, scenario = import_map(args.file, storey=args.storey, cut_height=args.cut_height,
                                robot=args.robot, start=args.start, goal=args.goal,
                                name=args.output.stem)
    options.write_text_atomically(args.output, text)
    print(f"wrote {args.output}: {len(scenario.obstacles)} polygons, bounds "
          f"{scenario.bounds.min}..{scenario.bounds.max}")
    return 0


def _add_bench(commands) -> None:
    from drake_nav import bench

    if not bench.SUBJECTS:
        return
    p = commands.add_parser("bench", help="run a benchmark and report it")
    subjects = p.add_subparsers(dest="subject", required=True, parser_class=_Parser)
    for name in bench.SUBJECTS:
        sub = subjects.add_parser(name, help=bench.load(name).__doc__.splitlines()[0])
        bench.load(name).add_arguments(sub)
        sub.add_argument("--json", type=_output_file("--json"), default=None,
                         help="write the result here")
        sub.set_defaults(run=lambda args: _write_json(bench.load(args.subject).run(args),
                                                     args.json) or 0)


def _add_report(commands) -> None:
    p = commands.add_parser("report", help="a campaign's results: a summary table and a figure")
    p.add_argument("results", type=Path, help="a campaign's Parquet dataset (--results PATH)")
    p.add_argument("--figure", type=_output_file("--figure"), default=None,
                   help="write the figure here (default: RESULTS with the suffix .png)")
    p.set_defaults(run=_report)


def _report(args) -> int:
    from drake_nav.bench.report import report

    figure = args.figure or args.results.with_suffix(".png")
    print(report(args.results, figure))
    print(f"wrote {figure}")
    return 0


def _write_json(data: dict | list, path: Path | None) -> None:
    text = options.json_text(data)
    if path is None:
        print(text)
        return
    options.write_text_atomically(path, text + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    sys.exit(main())
