"""Scenario and robot-model files (docs/design.md, docs/scenarios.md): dataclasses loaded with
``pydrake.common.yaml.yaml_load_typed``, then checked.

All coordinates are in the world frame W, in metres and radians. A scenario names a
robot model (``models/robots/NAME.yaml``) and may override its ``radius``, ``v_max``
and ``omega_max``. Loading never returns a scenario that cannot be used: every
problem is a :class:`~drake_nav.errors.ScenarioError` naming the file, the field
(e.g. ``obstacles[2].cylinder.radius``) and the reason.

Decisions where docs/scenarios.md is silent:

* ``obstacles`` may be omitted (an empty site); ``name`` may be too (it defaults to
  the file's stem).
* ``map`` (docs/maps.md, :class:`MapSource`, docs/maps.md): an occupancy grid or an IFC
  model whose polygons are added to ``obstacles`` at load (modelled, ``map[i]``);
  ``bounds`` may then be omitted (the map's extent). The expanded scenario keeps its
  ``map`` entry as a record; nothing expands it twice.
* ``goal_tolerance`` (m, default 0.1) is the radius within which a goal counts as
  reached, and ``time_limit`` (s, default 120) ends a simulation that has not
  finished; both are optional.
* The start and every goal must leave room for the robot: a point inside an
  obstacle, or one where the robot's disk would overlap an obstacle or cross the
  bounds, is rejected (a run could not start there without a collision, or end there
  without one).
* Every goal must be reachable from the start on the map, as the planner sees it:
  start and goals lie in one connected component of the free space of the modelled
  obstacles inflated by the robot's radius (touching or overlapping obstacles merge,
  so obstacles that touch around a goal enclose it). Unmodelled obstacles are left
  out: they are surprises, and one that blocks the way is the governor's to stop at.
* Numbers: YAML 1.2 floats (``1e3`` is a number, as for Drake's own parser); every
  number finite and at most :data:`MAX_MAGNITUDE` in magnitude (1e8 m is beyond any
  site on Earth, UTM coordinates included); ``time_limit`` at most
  :data:`MAX_TIME_LIMIT` (a simulated day) and ``sensor.rate_hz`` at most
  :data:`MAX_RATE_HZ`, so that no file can make a run last forever. A polygon lists
  each vertex once (the ring closes by itself). ``name`` names output files (plots):
  no ``/``, ``\\`` or control characters, at most 100 characters.
* Robot-model files: every value positive, ``radius`` at least the footprint's
  circumscribed radius (5 mm tolerance), ``command_timeout`` at least
  :data:`MIN_COMMAND_TIMEOUT`. Their errors name the robot-model file.
"""


import dataclasses as dc
import functools
import math
import os
import re
import types
import typing
from pathlib import Path

import numpy as np
import shapely
import yaml
from pydrake.common.yaml import yaml_load_typed

from drake_nav import MODELS_DIR
from drake_nav.errors import InputError, ScenarioError
from drake_nav.geometry import ObstacleSet
from drake_nav.perception.lidar import LidarConfig

ROBOTS_DIR = MODELS_DIR / "robots"
#: The largest magnitude of any number in a scenario or robot-model file.
MAX_MAGNITUDE = 1e8
#: The longest ``time_limit`` (s): a simulated day.
MAX_TIME_LIMIT = 86_400.0
#: The fastest pose sensor (Hz) a simulation steps through.
MAX_RATE_HZ = 1000.0
#: The shortest robot ``command_timeout`` (s): two 40 Hz control periods, so that the
#: hardware bridge's watchdog can release between two poses.
MIN_COMMAND_TIMEOUT = 0.05
#: Scenario files larger than this (bytes) are refused unread.
MAX_FILE_SIZE = 16 * 2**20


@dc.dataclass
class RobotModel:
    """A differential-drive robot (``models/robots/*.yaml``).

    Inputs are limited symmetrically: |v| ≤ v_max (m/s), |ω| ≤ omega_max (rad/s).
    ``radius`` is the circumscribed radius of the footprint (m), the disk used for
    every collision check; ``footprint`` is length × width (m). The realistic plant
    (:class:`~drake_nav.systems.LaggedUnicyclePlant`) also uses the acceleration limits
    ``accel_max`` (m/s²), ``alpha_max`` (rad/s²) and the time constant ``velocity_lag``
    (s) of the base's first-order velocity response. ``governor`` optionally
    overrides fields of :class:`~drake_nav.governor.GovernorParameters` for this robot
    (see :func:`~drake_nav.governor.parameters.governor_parameters`); ``stabilizer``
    overrides the polar law's gains k1, k2, k3
    (:meth:`~drake_nav.systems.StabilizerGains.for_sensor`). ``lidar`` is the planar
    laser the robot carries (:class:`~drake_nav.perception.LidarConfig`), if any.
    """

    name: str = ""
    footprint: list[float] = dc.field(default_factory=lambda: [0.0, 0.0])
    radius: float = 0.0
    v_max: float = 0.0
    omega_max: float = 0.0
    wheel_radius: float = 0.0
    track: float = 0.0
    command_timeout: float = 0.25
    accel_max: float = 3.0
    alpha_max: float = 6.0
    velocity_lag: float = 0.1
    governor: dict[str, float] | None = None
    stabilizer: dict[str, float] | None = None
    lidar: LidarConfig | None = None

    @property
    def input_limits(self) -> np.ndarray:
        """[v_max, omega_max], the symmetric bounds of u = [v, ω]."""
        return np.array([self.v_max, self.omega_max])


@dc.dataclass
class RobotChoice:
    """The scenario's ``robot`` entry: a model name and optional overrides."""

    model: str = ""
    radius: float | None = None
    v_max: float | None = None
    omega_max: float | None = None


@dc.dataclass
class Bounds:
    """Axis-aligned workspace, ``min`` = [x, y], ``max`` = [x, y] (m)."""

    min: list[float] = dc.field(default_factory=list)
    max: list[float] = dc.field(default_factory=list)


@dc.dataclass
class Cylinder:
    """A vertical cylinder: ``center`` [x, y] (m) and ``radius`` (m)."""

    center: list[float] = dc.field(default_factory=list)
    radius: float = 0.0


@dc.dataclass
class Obstacle:
    """One obstacle: exactly one of ``polygon`` (vertices [x, y], m) or ``cylinder``.

    ``modelled: false`` hides it from the planner; the governor and the referee
    still see it.
    """

    polygon: list[list[float]] | None = None
    cylinder: Cylinder | None = None
    modelled: bool = True
    name: str = ""

    def shape(self) -> shapely.Geometry:
        """The exact shape as shapely geometry (a cylinder as a fine 256-gon)."""
        if self.polygon is not None:
            return shapely.Polygon(self.polygon)
        return shapely.Point(self.cylinder.center).buffer(self.cylinder.radius, 64)


@dc.dataclass
class SensorConfig:
    """Pose sensor (docs/design.md): sample rate (Hz), Bernoulli arrival probability and
    Gaussian noise standard deviations (m, rad)."""

    rate_hz: float = 60.0
    arrival_probability: float = 1.0
    noise_xy_m: float = 0.0
    noise_theta_rad: float = 0.0


@dc.dataclass
class MapSource:
    """The scenario's ``map`` entry (docs/maps.md): exactly one of ``occupancy_grid`` (a ROS
    map_server YAML) or ``ifc`` (a BIM model, cut ``cut_height`` m above the floor of
    ``storey``, a name or an index), paths relative to the scenario file. Loading
    adds its polygons to ``obstacles`` (modelled, named ``map[i]``) and, when the
    scenario has no ``bounds``, takes the map's extent (:mod:`drake_nav.maps`)."""

    occupancy_grid: str | None = None
    ifc: str | None = None
    storey: str | int | None = None
    cut_height: float | None = None


@dc.dataclass
class Scenario:
    """A site, a robot and a mission (docs/scenarios.md).

    ``lidar`` (optional, a :class:`~drake_nav.perception.LidarConfig` mapping) replaces
    the robot model's laser as a whole (:attr:`robot_model`).
    """

    name: str = ""
    robot: RobotChoice = dc.field(default_factory=RobotChoice)
    bounds: Bounds = dc.field(default_factory=Bounds)
    start: list[float] = dc.field(default_factory=list)
    goals: list[list[float]] = dc.field(default_factory=list)
    obstacles: list[Obstacle] = dc.field(default_factory=list)
    sensor: SensorConfig | None = None
    goal_tolerance: float = 0.1
    time_limit: float = 120.0
    lidar: LidarConfig | None = None
    #: The frame of the start, goals and obstacles; on hardware the robot's poses
    #: must be in it (``husky_pose_t.frame``).
    frame: str = "site"
    map: MapSource | None = None

    @property
    def robot_model(self) -> RobotModel:
        """The robot model file with the scenario's overrides applied (``robot``'s
        keys, and ``lidar`` when given)."""
        base = load_robot_model(self.robot.model)
        overrides = {
            key: value
            for key in ("radius", "v_max", "omega_max")
            if (value := getattr(self.robot, key)) is not None
        }
        if self.lidar is not None:
            overrides["lidar"] = self.lidar
        return dc.replace(base, **overrides)

    @property
    def modelled_obstacles(self) -> list[Obstacle]:
        """The obstacles the planner knows about."""
        return [o for o in self.obstacles if o.modelled]

    def without_unmodelled(self) -> "Scenario":
        """A copy of this scenario with its unmodelled obstacles removed."""
        return dc.replace(self, obstacles=self.modelled_obstacles)


REQUIRED_FIELDS = {
    Scenario: ("robot", "start", "goals"),  # bounds: unless a map gives them
    RobotChoice: ("model",),
    Bounds: ("min", "max"),
    Cylinder: ("center", "radius"),
    RobotModel: ("name", "radius", "v_max", "omega_max", "wheel_radius", "track"),
}


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Loads a scenario by name (``models/NAME.yaml``) or by path, and checks it."""
    path = scenario_path(name_or_path)
    scenario = _load_typed(path, Scenario)
    if not scenario.name:
        scenario.name = path.stem
    _expand_map(scenario, path.parent, str(path))
    validate_scenario(scenario, source=str(path))
    return scenario


def scenario_from_yaml(text: str, source: str = "<string>") -> Scenario:
    """Loads and checks a scenario from YAML text (``source`` names it in errors)."""
    if not isinstance(text, str):
        raise ScenarioError(f"expected YAML text (a str), got {type(text).__name__}",
                            source=source)
    scenario = _load_typed(None, Scenario, text=text, source=source)
    _expand_map(scenario, Path.cwd(), source)
    validate_scenario(scenario, source=source)
    return scenario


def _expand_map(scenario: Scenario, base: Path, source: str) -> None:
    """Adds the ``map``'s polygons to the obstacles (paths relative to ``base``), and
    its extent as the bounds if there are none; requires the bounds without a map."""
    no_bounds = not scenario.bounds.min and not scenario.bounds.max
    if scenario.map is None:
        if no_bounds:
            raise ScenarioError("required field is missing", source=source, field="bounds")
        return
    from drake_nav.maps import expand_map

    polygons, extent = expand_map(scenario.map, base, source)
    scenario.obstacles = scenario.obstacles + [
        Obstacle(polygon=vertices, name=f"map[{i}]") for i, vertices in enumerate(polygons)]
    if no_bounds:
        scenario.bounds = Bounds(min=list(extent[:2]), max=list(extent[2:]))


def scenario_path(name_or_path: str | Path) -> Path:
    """``models/NAME.yaml`` for a bare name, else the path itself."""
    if not isinstance(name_or_path, (str, os.PathLike)):
        raise ScenarioError(f"expected a scenario name or a path, got {_kind(name_or_path)}",
                            field="scenario")
    text = os.fspath(name_or_path)
    if re.fullmatch(r"[A-Za-z0-9_\-]+", text):
        candidate = MODELS_DIR / f"{text}.yaml"
        if candidate.is_file() or not Path(text).exists():
            return candidate
    return Path(text)


def available_scenarios() -> list[str]:
    """Names of the scenarios shipped in ``models/``."""
    return sorted(p.stem for p in MODELS_DIR.glob("*.yaml"))


def load_robot_model(name: str) -> RobotModel:
    """Loads ``models/robots/NAME.yaml``; errors name that file."""
    path = ROBOTS_DIR / f"{name}.yaml"
    known = sorted(p.stem for p in ROBOTS_DIR.glob("*.yaml"))
    if name not in known:
        raise ScenarioError(
            f"unknown robot model {name!r}: there is no {path} (known: {', '.join(known)})",
            field="robot.model",
        )
    return _load_robot_file(path)


@functools.cache
def _load_robot_file(path: Path) -> RobotModel:
    source = str(path)
    model = _load_typed(path, RobotModel)
    for key in ("radius", "v_max", "omega_max", "wheel_radius", "track", "command_timeout",
                "accel_max", "alpha_max", "velocity_lag"):
        _check_positive(getattr(model, key), source, key)
    footprint = _check_point(model.footprint, source, "footprint")
    if not np.all(footprint > 0):
        raise ScenarioError(f"must be positive, got {model.footprint}", source=source,
                            field="footprint")
    circumscribed = math.hypot(*footprint) / 2
    if model.radius < circumscribed - 5e-3:
        raise ScenarioError(
            f"{model.radius} m does not circumscribe the {footprint[0]} x {footprint[1]} m "
            f"footprint (at least {circumscribed:.3f} m)", source=source, field="radius")
    if model.command_timeout < MIN_COMMAND_TIMEOUT:
        raise ScenarioError(f"must be at least {MIN_COMMAND_TIMEOUT} s, got "
                            f"{model.command_timeout}", source=source, field="command_timeout")
    if model.governor is not None:
        from drake_nav.governor.parameters import governor_parameters
        try:
            governor_parameters(model)
        except InputError as error:
            raise ScenarioError(error.reason, source=source,
                                field=f"governor.{error.field}") from None
    if model.lidar is not None:
        _check_lidar(model.lidar, source)
    if model.stabilizer is not None:
        from drake_nav.control import StabilizerGains
        try:
            StabilizerGains.for_sensor(0.0, model)
        except InputError as error:
            raise ScenarioError(error.reason, source=str(path),
                                field=f"stabilizer.{error.field}") from None
    return model


# ---------------------------------------------------------------------------
# Loading: structure first (unknown keys, wrong types, NaN), then yaml_load_typed.


class _Yaml12Loader(yaml.SafeLoader):
    """PyYAML's safe loader reading floats as YAML 1.2 (and Drake) do: ``1e3`` too."""


_Yaml12Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)[eE][-+]?[0-9]+$"),
    list("-+.0123456789"),
)


def _read_text(path: Path, source: str) -> str:
    if path.is_dir():
        raise ScenarioError("is a directory, not a file", source=source)
    if not path.exists():
        raise ScenarioError("file not found", source=source)
    if not path.is_file():
        raise ScenarioError("not a regular file", source=source)
    try:
        if path.stat().st_size > MAX_FILE_SIZE:
            raise ScenarioError(f"larger than {MAX_FILE_SIZE >> 20} MiB: not a scenario file",
                                source=source)
        data = path.read_bytes()
    except OSError as error:
        raise ScenarioError(f"cannot be read ({error.strerror})", source=source) from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise ScenarioError(f"not UTF-8 text (byte 0x{data[error.start]:02x} at offset "
                            f"{error.start})", source=source) from None


def _load_typed(path: Path | None, schema, *, text: str | None = None, source: str = ""):
    source = source or str(path)
    if path is not None:
        text = _read_text(path, source)
    try:
        raw = yaml.load(text, Loader=_Yaml12Loader)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(error, "problem", None) or "invalid syntax"
        raise ScenarioError(f"not valid YAML{where}: {problem}", source=source) from None
    except RecursionError:
        raise ScenarioError("not valid YAML: nested too deeply", source=source) from None
    _check_structure(raw, schema, "", source)
    try:
        return yaml_load_typed(schema=schema, data=text)
    except Exception as error:  # structure was checked; this is a safety net
        raise ScenarioError(str(error).splitlines()[0], source=source) from None


def _check_structure(node, schema, field: str, source: str) -> None:
    """Checks ``node`` (parsed YAML, or a dataclass instance built in Python) against a
    dataclass schema (or a pydrake config struct, with ``__fields__``) or type, naming
    the field."""
    origin, args = _origin_args(schema)
    if origin in (typing.Union, types.UnionType):
        if node is None and type(None) in args:
            return
        options = [a for a in args if a is not type(None)]
        for schema in options[:-1]:  # e.g. str | int: the first that fits
            try:
                return _check_structure(node, schema, field, source)
            except ScenarioError:
                pass
        _check_structure(node, options[-1], field, source)
        return
    if dc.is_dataclass(schema) or hasattr(schema, "__fields__"):
        if isinstance(node, schema):
            node = {name: getattr(node, name) for name in _names(schema)}
        if not isinstance(node, dict):
            if not field and node is None:
                raise ScenarioError("the file is empty", source=source)
            raise ScenarioError(
                f"expected a mapping with keys {_field_names(schema)}, got {_kind(node)}",
                source=source, field=field or "(top level)")
        hints = _type_hints(schema)
        for key, value in node.items():
            if key not in hints:
                raise ScenarioError(
                    f"unknown field {key!r} (expected one of {_field_names(schema)})",
                    source=source,
                    field=_join(field, str(key)),
                )
            _check_structure(value, hints[key], _join(field, key), source)
        for key in REQUIRED_FIELDS.get(schema, ()):
            if key not in node:
                raise ScenarioError("required field is missing", source=source,
                                    field=_join(field, key))
        return
    if origin is dict:
        if not isinstance(node, dict):
            raise ScenarioError(f"expected a mapping, got {_kind(node)}", source=source,
                                field=field)
        for key, value in node.items():
            _check_structure(value, args[1], _join(field, str(key)), source)
        return
    if origin is list:
        if not isinstance(node, (list, tuple, np.ndarray)):
            raise ScenarioError(f"expected a list, got {_kind(node)}", source=source, field=field)
        if args[0] is float and all(map(_is_good_number, node)):
            return  # the common case, fast: e.g. the hundreds of points of a BARN world
        for i, item in enumerate(node):
            _check_structure(item, args[0], f"{field}[{i}]", source)
        return
    if schema is float:
        if _is_good_number(node):
            return
        if isinstance(node, (bool, np.bool_)) or not isinstance(
                node, (int, float, np.integer, np.floating)):
            raise ScenarioError(f"expected a number, got {_kind(node)}", source=source, field=field)
        if not math.isfinite(node):
            raise ScenarioError(f"must be finite, got {node}", source=source, field=field)
        if abs(node) > MAX_MAGNITUDE:
            raise ScenarioError(f"must be at most {MAX_MAGNITUDE:g} in magnitude, got {node:g}",
                                source=source, field=field)
        return
    if schema is int and (isinstance(node, bool) or not isinstance(node, (int, np.integer))):
        raise ScenarioError(f"expected an integer, got {_kind(node)}", source=source,
                            field=field)
    if schema is bool and not isinstance(node, bool):
        raise ScenarioError(f"expected true or false, got {_kind(node)}", source=source,
                            field=field)
    if schema is str and not isinstance(node, str):
        raise ScenarioError(f"expected a string, got {_kind(node)}", source=source, field=field)


def _is_good_number(node) -> bool:
    """A finite int or float of magnitude at most MAX_MAGNITUDE (not a bool)."""
    return type(node) in _NUMBER_TYPES and -MAX_MAGNITUDE <= node <= MAX_MAGNITUDE


_NUMBER_TYPES = (int, float, np.float64, np.int64)


@functools.cache
def _type_hints(schema) -> dict:
    if not dc.is_dataclass(schema):  # a pydrake config struct
        return {f.name: f.type for f in schema.__fields__}
    return typing.get_type_hints(schema)


@functools.cache
def _origin_args(schema) -> tuple:
    return typing.get_origin(schema), typing.get_args(schema)


def _names(schema) -> tuple:
    """The field names of a dataclass or a pydrake config struct."""
    if dc.is_dataclass(schema):
        return tuple(f.name for f in dc.fields(schema))
    return tuple(f.name for f in schema.__fields__)


def _field_names(schema) -> str:
    return ", ".join(_names(schema))


def _kind(node) -> str:
    return "nothing" if node is None else f"{type(node).__name__} {node!r}"[:60]


def _join(field: str, key: str) -> str:
    return f"{field}.{key}" if field else key


# ---------------------------------------------------------------------------
# Semantic checks.


def validate_scenario(scenario: Scenario, source: str = "<scenario>") -> None:
    """Raises ScenarioError unless the scenario can be simulated as written. Checks a
    scenario built in Python as thoroughly as one read from a file."""
    if not isinstance(scenario, Scenario):
        raise ScenarioError(f"expected a Scenario (see load_scenario), got {_kind(scenario)}",
                            source=source)
    _check_structure(scenario, Scenario, "", source)
    if not re.fullmatch(r"[^/\\\x00-\x1f]{0,100}", scenario.name) or scenario.name in (".", ".."):
        raise ScenarioError(f"{scenario.name[:40]!r} cannot name output files (no '/', '\\' or "
                            f"control characters, at most 100 characters)", source=source,
                            field="name")
    try:
        robot = scenario.robot_model
    except ScenarioError as error:
        if error.source:  # the robot-model file itself
            raise
        raise ScenarioError(error.reason, source=source, field=error.field) from None
    for key in ("radius", "v_max", "omega_max"):
        if getattr(scenario.robot, key) is not None:
            _check_positive(getattr(scenario.robot, key), source, f"robot.{key}")
    lo = _check_point(scenario.bounds.min, source, "bounds.min")
    hi = _check_point(scenario.bounds.max, source, "bounds.max")
    if not np.all(lo < hi):
        raise ScenarioError(f"bounds.min {lo.tolist()} must be below bounds.max {hi.tolist()}",
                            source=source, field="bounds")
    if not re.fullmatch(r"[A-Za-z0-9_/.\-]{1,64}", scenario.frame):
        raise ScenarioError(f"{scenario.frame[:40]!r} is not a frame name (1 to 64 letters, "
                            f"digits, '_', '-', '.' or '/')", source=source, field="frame")
    _check_positive(scenario.goal_tolerance, source, "goal_tolerance")
    _check_positive(scenario.time_limit, source, "time_limit", at_most=MAX_TIME_LIMIT)
    for i, obstacle in enumerate(scenario.obstacles):
        _check_obstacle(obstacle, source, f"obstacles[{i}]")
    if len(scenario.start) != 3:
        raise ScenarioError(f"expected [x, y, theta], got {len(scenario.start)} numbers",
                            source=source, field="start")
    _check_placement(scenario, scenario.start[:2], source, "start", robot.radius, lo, hi)
    if not scenario.goals:
        raise ScenarioError("at least one goal is required", source=source, field="goals")
    for i, goal in enumerate(scenario.goals):
        _check_point(goal, source, f"goals[{i}]")
        _check_placement(scenario, goal, source, f"goals[{i}]", robot.radius, lo, hi)
    _check_reachable(scenario, robot.radius, lo, hi, source)
    if scenario.lidar is not None:
        _check_lidar(scenario.lidar, source)
    if scenario.sensor is not None:
        _check_sensor(scenario.sensor, source)
    _check_governable(scenario, source)


def _check_governable(scenario: Scenario, source: str) -> None:
    """The governor can hold the robot at rest at the start and at every goal
    (:mod:`drake_nav.governor.admissible`): else the robot never leaves, or never
    arrives."""
    from drake_nav.governor.admissible import RestCheck

    check = RestCheck(scenario)
    places = [("start", scenario.start[:2], scenario.start[2])]
    places += [(f"goals[{i}]", goal, 0.0) for i, goal in enumerate(scenario.goals)]
    for field, point, theta in places:
        if problem := check.problem(point, theta):
            raise ScenarioError(f"{list(map(float, point))} cannot be {field.split('[')[0]}: "
                                f"{problem}", source=source, field=field)


def _check_sensor(sensor: SensorConfig, source: str) -> None:
    _check_positive(sensor.rate_hz, source, "sensor.rate_hz", at_most=MAX_RATE_HZ)
    if not 0.0 < sensor.arrival_probability <= 1.0:
        raise ScenarioError(f"must be in (0, 1], got {sensor.arrival_probability}",
                            source=source, field="sensor.arrival_probability")
    for key in ("noise_xy_m", "noise_theta_rad"):
        if getattr(sensor, key) < 0:
            raise ScenarioError(f"must not be negative, got {getattr(sensor, key)}",
                                source=source, field=f"sensor.{key}")


def _check_lidar(config: LidarConfig, source: str) -> None:
    try:
        config.check()
    except InputError as error:
        raise ScenarioError(error.reason, source=source, field=f"lidar.{error.field}") from None


def _check_obstacle(obstacle: Obstacle, source: str, field: str) -> None:
    if (obstacle.polygon is None) == (obstacle.cylinder is None):
        raise ScenarioError("needs exactly one of 'polygon' or 'cylinder'", source=source,
                            field=field)
    if obstacle.cylinder is not None:
        _check_point(obstacle.cylinder.center, source, f"{field}.cylinder.center")
        _check_positive(obstacle.cylinder.radius, source, f"{field}.cylinder.radius")
        return
    vertices = obstacle.polygon
    if len(vertices) < 3:
        raise ScenarioError(f"a polygon needs at least 3 vertices, got {len(vertices)}",
                            source=source, field=f"{field}.polygon")
    seen = {}
    for j, vertex in enumerate(vertices):
        _check_point(vertex, source, f"{field}.polygon[{j}]")
        if (key := tuple(map(float, vertex))) in seen:
            raise ScenarioError(
                f"repeats vertex {seen[key]} {list(key)} (list each vertex once; the ring "
                f"closes by itself)", source=source, field=f"{field}.polygon[{j}]")
        seen[key] = j
    if shapely.MultiPoint(vertices).convex_hull.area <= 1e-12:
        raise ScenarioError("the polygon has no area (its vertices are collinear)",
                            source=source, field=f"{field}.polygon")
    if not shapely.LinearRing(vertices).is_simple:
        raise ScenarioError("the polygon intersects itself", source=source,
                            field=f"{field}.polygon")


def _check_placement(scenario, point, source, field, radius, lo, hi) -> None:
    p = np.asarray(point, dtype=float)
    if np.any(p < lo) or np.any(p > hi):
        raise ScenarioError(f"{p.tolist()} is outside the bounds {lo.tolist()}..{hi.tolist()}",
                            source=source, field=field)
    distances = ObstacleSet(scenario.obstacles).signed_distance(p)[0]
    for i, distance in enumerate(distances):
        label = scenario.obstacles[i].name or f"obstacles[{i}]"
        if distance <= 0:
            raise ScenarioError(f"{p.tolist()} is inside obstacle {label}", source=source,
                                field=field)
        if distance < radius:
            raise ScenarioError(
                f"the robot (radius {radius} m) at {p.tolist()} overlaps obstacle {label} "
                f"by {radius - distance:.3f} m", source=source, field=field)
    room = min(np.min(p - lo), np.min(hi - p))
    if room < radius:
        raise ScenarioError(f"the robot (radius {radius} m) at {p.tolist()} crosses the bounds "
                            f"by {radius - room:.3f} m", source=source, field=field)


def free_space(scenario: Scenario, radius: float | None = None) -> shapely.Geometry:
    """Where the robot's centre may be on the map the planner knows: the bounds shrunk
    by the robot's ``radius`` (default: its model's) minus the modelled obstacles
    inflated by it (round buffers, vertices on the circle: very slightly inside the
    exact Minkowski sum). Obstacles that touch or overlap once inflated merge."""
    r = scenario.robot_model.radius if radius is None else radius
    lo, hi = np.asarray(scenario.bounds.min, float), np.asarray(scenario.bounds.max, float)
    obstacles = scenario.modelled_obstacles
    inflated = [shapely.Polygon(o.polygon).buffer(r, quad_segs=8)
                for o in obstacles if o.polygon is not None]
    cylinders = [o.cylinder for o in obstacles if o.cylinder is not None]
    if cylinders:  # one vectorised buffer: sites like BARN have hundreds
        centers = shapely.points(np.array([c.center for c in cylinders], dtype=float))
        radii = np.array([c.radius for c in cylinders]) + r
        inflated.extend(shapely.buffer(centers, radii, quad_segs=8))
    return shapely.box(*(lo + r), *(hi - r)).difference(shapely.union_all(inflated))


def _check_reachable(scenario, radius, lo, hi, source) -> None:
    """Every goal in the start's connected component of :func:`free_space`."""
    if not scenario.modelled_obstacles:
        return
    parts = shapely.get_parts(free_space(scenario, radius))
    if len(parts) < 2:
        return

    def component(point) -> int:  # the part containing the point (distance 0)
        return int(np.argmin(shapely.distance(parts, shapely.Point(point))))

    home = component(scenario.start[:2])
    for i, goal in enumerate(scenario.goals):
        if component(goal) != home:
            raise ScenarioError(
                f"{list(goal)} cannot be reached from the start {list(scenario.start[:2])}: "
                f"obstacles that touch, or leave gaps narrower than the robot "
                f"({2 * radius:g} m), separate them", source=source, field=f"goals[{i}]")


def _check_point(value, source: str, field: str) -> np.ndarray:
    if len(value) != 2:
        raise ScenarioError(f"expected [x, y], got {len(value)} numbers", source=source,
                            field=field)
    return np.asarray(value, dtype=float)


def _check_positive(value, source: str, field: str, at_most: float = MAX_MAGNITUDE) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and 0 < value <= at_most):
        limit = f" (at most {at_most:g})" if at_most != MAX_MAGNITUDE else ""
        raise ScenarioError(f"must be a positive number{limit}, got {value}", source=source,
                            field=field)
