"""How a scenario is simulated: :class:`SimulationConfig`, a dataclass loaded with
``yaml_load_typed`` (docs/design.md, "State, timing and configuration").

The scenario says *what* is simulated (site, robot, mission); the configuration says
*how*: the random seed, the simulated base, the perception, the loggers' period, the
LCM URL and Drake's integrator (pydrake's ``SimulatorConfig``, applied with
``ApplySimulatorConfig``). The defaults are the dataclass's; ``models/simulation/``
holds named files (``default.yaml`` writes the defaults out).
"""

import dataclasses as dc
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed
from pydrake.systems.analysis import (ApplySimulatorConfig, GetIntegrationSchemes, Simulator,
                                      SimulatorConfig)

from drake_nav import MODELS_DIR
from drake_nav.errors import InputError
from drake_nav.options import check_choice, check_lcm_url, check_nonnegative, check_seed

CONFIG_DIR = MODELS_DIR / "simulation"


def default_simulator() -> SimulatorConfig:
    """Explicit second-order Runge-Kutta, steps of at most 10 ms. The plants are a
    kinematic unicycle and its first-order velocity lag (time constant 0.1 s,
    acceleration limits), driven by a command that only changes at the discrete
    events (the 40 Hz governor and ekf, the 60 Hz pose sensor) and logged at 100 Hz:
    those events cut every step to at most 10 ms anyway, within which the input is
    constant and the motion smooth. The error-controlled RK3 (Drake's default) took
    exactly the same steps with 3 evaluations each; RK2 takes 2 (a third fewer Python
    derivative calls) and the trajectory differs by < 1 µm on construction_site
    (docs/speed.md). RK2 has no error estimate: fixed steps."""
    return SimulatorConfig(integration_scheme="runge_kutta2", max_step_size=0.01,
                           use_error_control=False)


@dc.dataclass
class SimulationConfig:
    """How a run is simulated.

    ``random_seed`` seeds the pose sensor's noise and drops and the LiDAR's noise
    (the same seed gives the same run); ``plant`` the simulated base (``kinematic``,
    eq. 7, or ``realistic``: velocity lag and acceleration limits); ``perception``
    ``lidar`` or ``oracle`` (docs/perception.md), or None for the station's default
    (``lidar`` in simulation, ``oracle`` on hardware); ``log_period`` (s) of the
    referee's loggers; ``lcm_url`` the LCM the hardware diagram talks on (None: the
    in-process ``memq://`` for the fake Husky loopback, LCM's default URL on the
    robot); ``simulator`` Drake's integrator and real-time rate (``start_time`` must
    be 0: the scenario's clock starts there).
    """

    random_seed: int = 0
    plant: str = "kinematic"
    perception: str | None = None
    log_period: float = 0.01
    lcm_url: str | None = None
    simulator: SimulatorConfig = dc.field(default_factory=default_simulator)


def check_simulation_config(config: SimulationConfig, source: str = "SimulationConfig"
                            ) -> SimulationConfig:
    """``config`` if it can be used; else an InputError naming ``source`` and the field."""
    from diagrams.perception import PERCEPTIONS
    from diagrams.station import PLANTS
    from drake_nav.scenario import _check_structure

    if not isinstance(config, SimulationConfig):
        raise InputError(f"expected a SimulationConfig, got {type(config).__name__}",
                         source=source)
    simulator = config.simulator
    try:
        _check_structure(config, SimulationConfig, "", source)  # types, fields named
        check_seed(config.random_seed, "random_seed")
        check_choice(config.plant, PLANTS, "plant")
        if config.perception is not None:
            check_choice(config.perception, PERCEPTIONS, "perception")
        check_nonnegative(config.log_period, "log_period")
        if config.lcm_url is not None:
            check_lcm_url(config.lcm_url, "lcm_url")
        check_choice(simulator.integration_scheme, GetIntegrationSchemes(),
                     "simulator.integration_scheme")
        _positive(simulator.max_step_size, "simulator.max_step_size")
        _positive(simulator.accuracy, "simulator.accuracy")
        check_nonnegative(simulator.target_realtime_rate, "simulator.target_realtime_rate")
        if simulator.start_time != 0:
            raise InputError("must be 0 (the scenario's clock starts there)",
                             field="simulator.start_time")
    except InputError as error:
        raise InputError(error.reason, source=source, field=error.field) from None
    return config


def _positive(value, field: str) -> float:
    if check_nonnegative(value, field) == 0:
        raise InputError(f"must be positive, got {value!r}", field=field)
    return value


def load_simulation_config(name_or_path: str | Path) -> SimulationConfig:
    """The configuration in a YAML file: a name in ``models/simulation/`` (without
    ``.yaml``) or a path. Omitted fields keep the defaults (a ``simulator:`` block
    only overrides the keys it lists). A bad file is an InputError naming the file
    and the field."""
    from drake_nav.scenario import _load_typed

    path, source = Path(name_or_path), str(name_or_path)
    if path.suffix not in (".yaml", ".yml") and (CONFIG_DIR / f"{path}.yaml").is_file():
        path = CONFIG_DIR / f"{path}.yaml"
    try:  # the scenario files' loader: structure and types checked, fields named
        config = _load_typed(path, SimulationConfig, source=source)
    except InputError as error:  # a ScenarioError: this is not a scenario
        raise InputError(error.reason, source=source, field=error.field) from None
    return check_simulation_config(config, source)


def dump_simulation_config(config: SimulationConfig) -> str:
    """``config`` as YAML (``load_simulation_config`` reads it back)."""
    return yaml_dump_typed(check_simulation_config(config))


def resolve_simulation_config(config: SimulationConfig | None = None, *, seed=None,
                              plant=None, perception=None, log_period=None,
                              realtime_rate=None) -> SimulationConfig:
    """``config`` (default: the defaults) checked, with the entry points' keyword
    conveniences that are not None replacing its fields: ``seed`` its
    ``random_seed``, ``realtime_rate`` its ``simulator.target_realtime_rate``,
    ``plant``, ``perception`` and ``log_period`` their own. A bad convenience is an
    InputError naming it."""
    from diagrams.perception import check_perception
    from diagrams.station import PLANTS

    config = check_simulation_config(SimulationConfig() if config is None else config)
    fields = {}
    if seed is not None:
        fields["random_seed"] = check_seed(seed, "seed")
    if plant is not None:
        fields["plant"] = check_choice(plant, PLANTS, "plant")
    if perception is not None:
        fields["perception"] = check_perception(perception, "perception")
    if log_period is not None:
        fields["log_period"] = check_nonnegative(log_period, "log_period")
    if realtime_rate is not None:
        simulator = _copy(config.simulator)
        simulator.target_realtime_rate = check_nonnegative(realtime_rate, "realtime_rate")
        fields["simulator"] = simulator
    return dc.replace(config, **fields) if fields else config


def make_simulator(diagram, config: SimulationConfig) -> Simulator:
    """A Simulator of ``diagram`` with ``config.simulator`` applied (integrator, its
    maximum step and accuracy, real-time rate)."""
    simulator = Simulator(diagram)
    ApplySimulatorConfig(config.simulator, simulator)
    return simulator


def _copy(simulator: SimulatorConfig) -> SimulatorConfig:
    return SimulatorConfig(**{f.name: getattr(simulator, f.name)
                              for f in SimulatorConfig.__fields__})
