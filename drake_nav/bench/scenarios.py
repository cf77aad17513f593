"""The shipped scenarios, each with the governed methods on both plants.

Cases: ``lab_single_cube`` and ``lab_two_cubes`` (the paper's experiments 1 and 2),
``construction_site`` with and without its unmodelled bucket, and ``two_rooms`` with a
60 Hz camera of 2 cm / 0.02 rad noise that delivers a sample with probability p = 0.5,
0.2 and 0.05; each with ``--methods`` (default erg and veshp+erg) on the kinematic and
the realistic plant (velocity lag, acceleration limits), sensor seed ``--seed``. Prints
the README's table (markdown) and returns a row per run.
"""

import dataclasses as dc

from drake_nav.bench import campaign

#: (scenario, with its unmodelled obstacles, camera arrival probability or None).
CASES = (
    ("lab_single_cube", True, None),
    ("lab_two_cubes", True, None),
    ("construction_site", True, None),
    ("construction_site", False, None),
    ("two_rooms", True, 0.5),
    ("two_rooms", True, 0.2),
    ("two_rooms", True, 0.05),
)
PLANTS = ("kinematic", "realistic")
#: The two_rooms camera: rate (Hz), position and heading noise (m, rad).
CAMERA = (60.0, 0.02, 0.02)


def add_arguments(parser) -> None:
    parser.add_argument("--methods", nargs="+", default=["erg", "veshp+erg"])
    parser.add_argument("--seed", type=int, default=11, help="the pose sensor's seed")
    campaign.add_arguments(parser)


def run(args) -> dict:
    from diagrams import parse_method

    for method in args.methods:
        parse_method(method, field="--methods")
    runs = [campaign.Run({"case": case_label(*case), "method": method, "plant": plant,
                          "seed": args.seed},
                         {"name": case[0], "unmodelled": case[1], "arrival": case[2],
                          "method": method, "plant": plant, "seed": args.seed})
            for plant in PLANTS for method in args.methods for case in CASES]
    rows = campaign.run_campaign(run_case, runs, args, "scenarios")
    print(format_table(rows))
    return {"seed": args.seed, "rows": rows}


def case_label(name: str, unmodelled: bool, arrival) -> str:
    if arrival is not None:
        return f"{name} p = {arrival}"
    return name if unmodelled else f"{name} --no-unmodelled"


def run_case(name, unmodelled, arrival, method, plant, seed) -> dict:
    """One simulation: a row of the JSON (every field of the run's summary, and the
    case's)."""
    from drake_nav.scenario import SensorConfig, load_scenario
    from drake_nav.simulation import simulate

    scenario = load_scenario(name)
    if arrival is not None:
        rate, noise_xy, noise_theta = CAMERA
        scenario = dc.replace(scenario, sensor=SensorConfig(rate, arrival, noise_xy,
                                                            noise_theta))
    result = simulate(scenario, method, include_unmodelled=unmodelled, plant=plant,
                      seed=seed)
    return {"case": case_label(name, unmodelled, arrival), "method": method, "plant": plant,
            "stuck": result.stuck, **result.summary}


def format_table(rows) -> str:
    """The rows as the README's markdown table."""
    lines = ["| scenario | method | plant | reached | path (m) | time (s) | collision | "
             "violations | min clearance (m) | max \\|ω\\| |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r.get("error") is not None:
            lines.append(f"| `{r['case']}` | `{r['method']}` | {r['plant']} | error: "
                         f"{r['error']} |||||||")
            continue
        lines.append(
            f"| `{r['case']}` | `{r['method']}` | {r['plant']} | "
            f"{'yes' if r['reached_goal'] else 'no'} | {r['path_length_m']:.2f} | "
            f"{r['time_s']:.1f} | {'Y' if r['collision'] else 'N'} | "
            f"{r['constraint_violations']} | {r['min_clearance_m']:.2f} | "
            f"{r['max_abs_omega']:.2f} |")
    return "\n".join(lines)
