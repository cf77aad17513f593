"""Paper Table 1: the four methods on the construction site, with and without the
unmodelled obstacle, beside the paper's numbers."""

from drake_nav.bench import campaign
from drake_nav.scenario import load_scenario

METHODS = ("pd", "veshp+pd", "erg", "veshp+erg")
#: Table 1 reproduces the paper: its parameters (models/profiles/paper.yaml).
PROFILE = "paper"

#: Paper Table 1: method -> (path m, time s, collision) without / with ("*") the
#: unmodelled obstacle.
PAPER = {
    "pd": ((15.529, 18, True), (15.529, 18, True)),
    "veshp+pd": ((21.937, 30, False), (21.934, 31, True)),
    "erg": ((25.162, 48, False), (25.876, 75, False)),
    "veshp+erg": ((21.549, 43, False), (22.455, 70, False)),
}


def add_arguments(parser) -> None:
    parser.add_argument("--scenario", default="construction_site",
                        help="the site (default: construction_site, paper Fig. 9)")
    campaign.add_arguments(parser)


def run(args) -> dict:
    scenario = load_scenario(args.scenario)
    runs = [campaign.Run({"scenario": scenario.name, "method": m, "unmodelled": u},
                         {"scenario": scenario, "method": m, "unmodelled": u})
            for u in (False, True) for m in METHODS]
    rows = campaign.run_campaign(run_case, runs, args, "table1")
    failed = [row for row in rows if row["error"] is not None]
    if failed:  # the table and its pattern need every case
        raise RuntimeError(f"{len(failed)} of the runs failed, e.g. {failed[0]['method']}: "
                           f"{failed[0]['error']}")
    result = {"scenario": scenario.name, "rows": rows, "pattern": paper_pattern(rows)}
    print(format_table(rows))
    return result


def run_case(scenario, method: str, unmodelled: bool) -> dict:
    """One method on the site, with or without the unmodelled obstacle: a row of the
    JSON (every field of the run's summary; path and time rounded as the paper's)."""
    from drake_nav.simulation import simulate

    # The paper's assumption (the governor knows the unmodelled obstacle from t = 0)
    # and its parameters.
    summary = simulate(scenario, method, include_unmodelled=unmodelled,
                       perception="oracle", profile=PROFILE).summary
    return {
        **summary,
        "method": method,
        "unmodelled": unmodelled,
        "path_length_m": round(summary["path_length_m"], 3),
        "time_s": round(summary["time_s"], 2),
        "collision": summary["collision"],
        "reached_goal": summary["reached_goal"],
        "constraint_violations": summary["constraint_violations"],
        "min_clearance_m": summary["min_clearance_m"],
    }


def paper_pattern(rows) -> dict:
    """The paper's qualitative findings, checked on the measured rows."""
    row = {(r["method"], r["unmodelled"]): r for r in rows}
    checks = {
        "pd_collides": row["pd", False]["collision"] and row["pd", True]["collision"],
        "veshp_pd_safe_only_without_unmodelled": (
            not row["veshp+pd", False]["collision"] and row["veshp+pd", True]["collision"]),
        "erg_never_collides": not any(
            row[m, u]["collision"] for m in ("erg", "veshp+erg") for u in (False, True)),
        # Only a completed mission's path counts: a governor that stops early has
        # trivially driven less.
        "veshp_erg_shorter_than_erg": all(
            row["veshp+erg", u].get("reached_goal", True)
            and row["erg", u].get("reached_goal", True)
            and row["veshp+erg", u]["path_length_m"] < row["erg", u]["path_length_m"]
            for u in (False, True)),
    }
    return {**checks, "holds": all(checks.values())}


def format_table(rows) -> str:
    """Measured rows beside the paper's, as Table 1 lays them out."""
    row = {(r["method"], r["unmodelled"]): r for r in rows}
    header = (f"{'method':<10} {'path m':>8} {'(paper)':>8} {'time s':>7} {'(paper)':>7} "
              f"{'coll.':>5} {'(p.)':>4} | {'path* m':>8} {'(paper)':>8} {'time* s':>7} "
              f"{'(paper)':>7} {'coll.*':>6} {'(p.)':>4}")
    lines = [header, "-" * len(header)]
    for method in METHODS:
        cells = []
        for k, unmodelled in enumerate((False, True)):
            r, (path, time, collided) = row[method, unmodelled], PAPER[method][k]
            cells.append(
                f"{r['path_length_m']:>8.3f} {path:>8.3f} {r['time_s']:>7.1f} {time:>7d} "
                f"{'Y' if r['collision'] else 'N':>5} {'Y' if collided else 'N':>4}")
        lines.append(f"{method:<10} {cells[0]} | {cells[1]}")
    return "\n".join(lines)
