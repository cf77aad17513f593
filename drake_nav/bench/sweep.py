"""Sweep files (``bench montecarlo --sweep FILE.yaml``): parameter values to cross.

A sweep file maps parameters to lists of values; the campaign runs every combination
(the Cartesian product, in the file's key order) on each of ``--runs`` seeds::

    arrival_probability: [0.5, 0.2]   # the pose camera's arrival probability, (0, 1]
    noise_xy_m: [0.02]                # its position noise (m), >= 0
    noise_theta_rad: [0.02]           # its heading noise (rad), >= 0
    plant: [kinematic, realistic]     # simulate(plant=...)
    robot: [husky_a200, jackal]       # the robot model the site is generated for
    perception: [lidar, oracle]       # simulate(perception=...), where supported
    profile: [default]                # simulate(profile=...): the governor's profile

:data:`PARAMETERS` is the one table of where each key goes: ``sensor`` (a field of the
site's :class:`~drake_nav.scenario.SensorConfig`), ``site`` (a keyword of
:func:`~drake_nav.sitegen.random_construction_site`) or ``simulate`` (a keyword of
:func:`~drake_nav.simulation.simulate`). A ``simulate`` key that this build's
``simulate`` does not take is refused ("not supported by this build"), never ignored.
Every problem is an :class:`~drake_nav.errors.InputError` naming the file, the field
and the reason.
"""

from __future__ import annotations

import dataclasses as dc
import inspect
import itertools
import math
from pathlib import Path

import yaml

from drake_nav.errors import InputError


def _probability(value):
    if not 0 < value <= 1:
        return f"must be in (0, 1], got {value!r}"
    return None


def _nonnegative(value):
    if not (math.isfinite(value) and value >= 0):
        return f"must be a finite number >= 0, got {value!r}"
    return None


def _one_of(*choices):
    def check(value):
        if value not in choices:
            return f"unknown value {value!r} (choose from {', '.join(choices)})"
        return None
    return check


def _name(value):
    if not value.strip():
        return "must not be empty"
    return None


def _robot_model(value):
    from drake_nav.scenario import load_robot_model

    try:
        load_robot_model(value)
    except InputError as error:
        return error.reason
    return None


@dc.dataclass(frozen=True)
class Parameter:
    """Where a sweep key goes (``target``: sensor | site | simulate, and the field or
    keyword ``name`` there), the type of its values and their check (a reason or None)."""

    target: str
    name: str
    type: type
    check: object


#: sweep key -> where its values go. The one table: the file's schema comes from it.
PARAMETERS: dict[str, Parameter] = {
    "arrival_probability": Parameter("sensor", "arrival_probability", float, _probability),
    "noise_xy_m": Parameter("sensor", "noise_xy_m", float, _nonnegative),
    "noise_theta_rad": Parameter("sensor", "noise_theta_rad", float, _nonnegative),
    "plant": Parameter("simulate", "plant", str, _one_of("kinematic", "realistic")),
    "robot": Parameter("site", "robot", str, _robot_model),
    "perception": Parameter("simulate", "perception", str, _one_of("lidar", "oracle")),
    "profile": Parameter("simulate", "profile", str, _name),
}

#: The sweep file's schema, for ``yaml_load_typed``: each key an optional list.
Sweep = dc.make_dataclass(
    "Sweep", [(key, list[p.type] | None, dc.field(default=None))
              for key, p in PARAMETERS.items()])


def load_sweep(path) -> dict[str, list]:
    """The file's parameters and their values (key -> list, in the file's order)."""
    from drake_nav.scenario import _load_typed

    path = Path(path)
    source = str(path)
    sweep = _load_typed(path, Sweep, source=source)
    order = list(yaml.safe_load(path.read_text(encoding="utf-8-sig")))  # the file's order
    values = {key: getattr(sweep, key) for key in order if getattr(sweep, key) is not None}
    if not values:
        raise InputError(f"lists no parameter (expected some of {', '.join(PARAMETERS)})",
                         source=source)
    for key, items in values.items():
        check_values(key, items, source)
    return values


def check_values(key: str, items: list, source: str) -> None:
    parameter = PARAMETERS[key]
    if not items:
        raise InputError("empty list: give at least one value", source=source, field=key)
    if parameter.target == "simulate" and not _simulate_accepts(parameter.name):
        raise InputError(f"not supported by this build: simulate() takes no "
                         f"{parameter.name!r} keyword", source=source, field=key)
    for i, value in enumerate(items):
        reason = parameter.check(value)
        if reason is None and value in items[:i]:
            reason = f"{value!r} is listed twice"
        if reason is not None:
            raise InputError(reason, source=source, field=f"{key}[{i}]")


def combinations(values: dict[str, list]) -> list[dict]:
    """Every combination of the values: [{key: value}], the last key varying fastest."""
    keys = list(values)
    return [dict(zip(keys, combo)) for combo in itertools.product(*values.values())]


def split(params: dict) -> tuple[dict, dict, dict]:
    """A combination as (site keywords, sensor fields, simulate keywords)."""
    parts = {"site": {}, "sensor": {}, "simulate": {}}
    for key, value in params.items():
        parameter = PARAMETERS[key]
        parts[parameter.target][parameter.name] = value
    return parts["site"], parts["sensor"], parts["simulate"]


def _simulate_accepts(keyword: str) -> bool:
    from drake_nav import simulation

    parameters = inspect.signature(simulation.simulate).parameters
    return keyword in parameters or any(
        p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters.values())
