"""Benchmarks: ``drake-nav bench SUBJECT [--json FILE]`` (docs/cli.md-11).

Each subject is a module of this package with ``add_arguments(parser)`` and
``run(args) -> dict`` (the JSON written by ``--json``); :data:`SUBJECTS` maps the
subject's name to its module. Benchmarks compare peers side by side in one run and
report ratios as well as times, since the machine may be shared. The campaign
benchmarks (``barn``, ``montecarlo``, ``scenarios``, ``table1``) run their simulations
on dask.distributed and may stream them to a Parquet dataset (:mod:`.campaign`,
docs/campaigns.md); ``drake-nav report`` summarises one (:mod:`.report`).
"""

import importlib

#: subject name -> module name in this package.
SUBJECTS: dict[str, str] = {name: name for name in (
    "barn", "erg", "montecarlo", "nmpc", "planner", "replan", "scenarios", "site_maps",
    "speed", "table1", "viz")}


def load(subject: str):
    """The module of a benchmark subject."""
    return importlib.import_module(f"drake_nav.bench.{SUBJECTS[subject]}")
