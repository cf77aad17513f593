"""Parameters of the Explicit Reference Governor (paper §4.2, §5; docs/design.md).

Every length is in metres, every angle in radians. Distances to obstacles are
*clearances*: the signed distance from the robot's disk (its circumscribed radius)
to the exact obstacle, so the same numbers hold for any robot size.
"""


import dataclasses as dc
import functools
import math
import pathlib

from drake_nav.errors import InputError


@dc.dataclass(frozen=True)
class GovernorParameters:
    """The governor's parameters; the defaults are the paper's where it gives them.

    Navigation field (:mod:`drake_nav.governor.navigation_field`):

    * ``eta`` η: smoothing radius of the attraction (17).
    * ``influence`` ε: clearance below which an obstacle repels (radial field).
    * ``vortex`` ε*: clearance below which the rotational field acts, ε* < ε (the
      paper prints ε = 0.7, ε* = 0.9 against its own ε* ∈ (0, ε): the names are read
      as swapped, docs/design.md defect 1).
    * ``cancellation`` δ_m: clearance at which the radial magnitude reaches 1 and the
      rotational field is at full strength; the applied reference never goes closer.
      It must exceed ``obstacle_margin``: at rest, the reference then always has a
      positive obstacle margin, so the governor cannot freeze (defect 4).
    * ``heading_gain`` k_θ (rad/m of DSM) and ``max_heading_rate`` (rad/m): how fast
      θ_v turns to the field's direction, per unit of Δ_T; ``alignment_cone``: the
      position part of q_v only moves when θ_v is within this angle of the field's
      direction, fully within ``alignment_free``; ``departure_radius``: within it of
      the robot, the robot's heading must be aligned too; ``heading_settle_radius``:
      within it of the goal θ_v stops turning and settles (defect 5).
    * ``lookahead_length``, ``lookahead_step``: length and step of the field roll-outs
      that choose the side of an obstacle to go round (defect 3).

    Dynamic safety margin (:mod:`drake_nav.governor.safety_margin`):

    * ``horizon`` T and ``step`` Δt of the forward prediction (s).
    * ``delta_p`` δ_p, ``delta_u`` δ_u: position and input bounds are tightened by
      this fraction of half their range.
    * ``obstacle_margin`` δ: clearance kept from every obstacle by the prediction.
    * ``kappa_p``, ``kappa_u``, ``kappa_o``: scaling of the margins in Δ_T (33).
    * ``std_factor``: the obstacle and position margins grow by this many standard
      deviations of the estimate's position.
    * ``model_margin`` (m, ≥ 0): and by this robustness margin, for a base whose
      velocity lags the command (not in the paper; 0 by default; see
      :mod:`~drake_nav.governor.safety_margin` for the bound); δ + it must stay
      below δ_m, so that a resting reference keeps a positive margin.
    * ``cruise_margin`` (m, ≥ 0): added to :meth:`cruise_clearance`, the clearance
      the planner keeps where it can (0 by default, the paper's behaviour).
    * ``omega_model_margin`` (rad/s, ≥ 0): the ω limit of the prediction's polar law
      is also tightened by this, for a base whose turn rate lags the command and an
      estimate that jumps (0 by default; see :mod:`~drake_nav.governor.safety_margin`).
      The terminal law's ω (turning in place) does not depend on the position and is
      checked against (1 − δ_u) ω_max alone.
    * ``lead_speed_factor`` (≥ 1): q_v moves at most at the tightened speed limit
      v_limit, or at this factor times it while it leads the robot by less than the
      cruise lead v_limit / k1 (1 by default: never faster than v_limit).
    * ``velocity_lag`` (s, ≥ 0): the prediction's base follows the command through a
      first-order lag of this time constant (and the robot model's acceleration
      limits), from the governor's own estimate of the base's velocity; 0 (default):
      the kinematic model (7), the paper's.
    * ``margin_cap``: margins above it are reported as the cap (they cannot set
      Δ_T, which κ_u Δu ≤ κ_u (1 − δ_u) v_max bounds anyway).

    Status: the governor reports ``stuck`` away from the goal when p_v has stayed
    within ``stuck_distance`` (m) of one point for ``stuck_time`` (s), or within
    ``loop_radius`` (m) of one point for ``loop_time`` (s).
    """

    eta: float = 0.005
    influence: float = 0.9
    vortex: float = 0.7
    cancellation: float = 0.15
    heading_gain: float = 6.0
    max_heading_rate: float = 2.0
    alignment_cone: float = 0.8
    alignment_free: float = 0.4
    departure_radius: float = 0.1
    heading_settle_radius: float = 0.25
    lookahead_length: float = 12.0
    lookahead_step: float = 0.1
    horizon: float = 4.0
    step: float = 0.05
    delta_p: float = 0.1
    delta_u: float = 0.1
    obstacle_margin: float = 0.05
    kappa_p: float = 1.5
    kappa_u: float = 1.0
    kappa_o: float = 1.0
    std_factor: float = 3.0
    model_margin: float = 0.0
    margin_cap: float = 2.0
    cruise_margin: float = 0.0
    omega_model_margin: float = 0.0
    velocity_lag: float = 0.0
    lead_speed_factor: float = 1.0
    stuck_time: float = 10.0
    stuck_distance: float = 0.1
    loop_radius: float = 2.0
    loop_time: float = 30.0

    def cruise_speed(self, v_max: float) -> float:
        """The steady speed (m/s) of a reference moving along a straight line in the
        open: there the robot lags ρ = s/k1 behind q_v moving at s, commands v = s, and
        Δ_T = κ_u ((1 − δ_u) v_max − s) = s gives s = κ_u (1 − δ_u) v_max / (1 + κ_u)
        (0.45 m/s for the paper's Husky with κ_u = 1)."""
        v_limit = (1.0 - self.delta_u) * float(v_max)
        return self.kappa_u * v_limit / (1.0 + self.kappa_u)

    def cruise_clearance(self, v_max: float) -> float:
        """The clearance (m) beyond which the obstacle margin no longer slows the
        reference below :meth:`cruise_speed`: κ_o (d − δ − model_margin) ≥ s. The
        planner keeps the governor's path this far from modelled obstacles where it
        can, and the field goes round an obstacle until the way past it is this clear
        (0.53 m for the Husky), plus ``cruise_margin`` (m, default 0): room for
        the robot, which lags ρ = s / k1 behind q_v, to cut a corner of q_v's path at
        speed without its predicted clearance falling below δ."""
        return (self.obstacle_margin + self.model_margin + self.cruise_margin
                + self.cruise_speed(v_max) / self.kappa_o)

    def path_speed(self, clearance: float, radius: float, v_max: float, k1: float,
                   position_std: float) -> float:
        """The reference's speed (m/s) along a path that keeps ``clearance`` (m) from
        its obstacles, as the planner estimates it to compare paths
        (:class:`~drake_nav.planning.FallbackPlanner`): the :meth:`cruise_speed` s,
        capped where the path passes an obstacle by the obstacle margin,
        κ_o (clearance − δ − model_margin − std_factor σ − cut), where σ (m) is the
        estimate's position standard deviation and cut = ρ² / (8 (radius + clearance))
        how far the robot, ρ = s / k1 behind q_v (k1 the stabilizer's gain, 1/s), cuts
        inside q_v's arc round an obstacle's corner (radius + clearance, m: the
        chord's sagitta); 0 where the margins leave nothing."""
        speed = self.cruise_speed(v_max)
        cut = (speed / k1) ** 2 / (8.0 * (radius + clearance))
        margin = (clearance - self.obstacle_margin - self.model_margin
                  - self.std_factor * float(position_std) - cut)
        return max(0.0, min(speed, self.kappa_o * margin))

    def __post_init__(self):
        for field in dc.fields(self):
            value = getattr(self, field.name)
            if field.name in ("model_margin", "alignment_free", "cruise_margin",
                              "omega_model_margin", "velocity_lag") and value == 0.0:
                continue
            if not (math.isfinite(value) and value > 0):
                raise InputError(f"must be a positive number, got {value}", field=field.name)
        if not self.obstacle_margin < self.cancellation < self.vortex < self.influence:
            raise InputError(
                "need obstacle_margin < cancellation < vortex < influence (δ < δ_m < ε* < ε), "
                f"got {self.obstacle_margin}, {self.cancellation}, {self.vortex}, "
                f"{self.influence}", field="influence")
        if not self.obstacle_margin + self.model_margin < self.cancellation:
            raise InputError("need obstacle_margin + model_margin < cancellation",
                             field="model_margin")
        if not self.lead_speed_factor >= 1.0:
            raise InputError(f"must be at least 1, got {self.lead_speed_factor}",
                             field="lead_speed_factor")
        if not (self.delta_p < 1 and self.delta_u < 1):
            raise InputError("delta_p and delta_u must be below 1", field="delta_p")
        if not self.alignment_cone < math.pi:
            raise InputError("must be below π", field="alignment_cone")
        if self.step > self.horizon:
            raise InputError("the prediction step exceeds the horizon", field="step")


def governor_parameters(robot) -> GovernorParameters:
    """The parameters for a robot (:class:`~drake_nav.scenario.RobotModel`): the
    defaults with the robot model file's ``governor:`` mapping applied, e.g.
    ``governor: {kappa_u: 2.0, obstacle_margin: 0.01}``. Raises
    :class:`~drake_nav.errors.InputError` naming the field for an unknown name or a
    value the parameters reject."""
    overrides = dict(getattr(robot, "governor", None) or {})
    known = {field.name for field in dc.fields(GovernorParameters)}
    for key in overrides:
        if key not in known:
            raise InputError(f"unknown governor parameter (known: {', '.join(sorted(known))})",
                             field=key)
    return dc.replace(GovernorParameters(), **{k: float(v) for k, v in overrides.items()})


# --------------------------------------------------------------------------------------
# Named parameter profiles (models/profiles/NAME.yaml; docs/speed.md).

#: The profile used when none is named: tuned for speed, every step still checked by
#: the prediction. ``paper`` is the paper's parameters (Table 1).
DEFAULT_PROFILE = "fast"


@dc.dataclass
class RobotTuning:
    """A profile's entry for one robot model: ``governor`` overrides fields of
    :class:`GovernorParameters`, ``stabilizer`` the gains k1, k2, k3, on top of the
    robot model file's own ``governor:`` and ``stabilizer:`` mappings."""

    governor: dict[str, float] | None = None
    stabilizer: dict[str, float] | None = None


@dc.dataclass
class Profile:
    """A named parameter set (``models/profiles/NAME.yaml``): a ``description`` and,
    per robot model name, a :class:`RobotTuning`. A robot the profile does not name
    keeps its model file's parameters."""

    description: str = ""
    robots: dict[str, RobotTuning] = dc.field(default_factory=dict)


def profiles_dir():
    from drake_nav import MODELS_DIR

    return MODELS_DIR / "profiles"


def profile_names() -> list[str]:
    """The profiles in ``models/profiles/``."""
    return sorted(p.stem for p in profiles_dir().glob("*.yaml"))


def load_profile(name: str, field: str = "--profile") -> Profile:
    """The profile ``name``; an unknown name is an InputError naming ``field``, a bad
    file a ScenarioError naming the file and the field."""
    known = profile_names()
    if not isinstance(name, str) or name not in known:
        raise InputError(f"unknown profile {name!r} (choose from {', '.join(known)})",
                         field=field)
    return _load_profile_file(str(profiles_dir() / f"{name}.yaml"))


@functools.cache
def _load_profile_file(path: str) -> Profile:
    from drake_nav.scenario import _load_typed

    return _load_typed(pathlib.Path(path), Profile)


def apply_profile(robot, name: str, field: str = "--profile"):
    """The robot model (:class:`~drake_nav.scenario.RobotModel`) with the profile's
    governor and stabilizer overrides merged over its own (checked: an unknown or bad
    parameter is an InputError naming the profile's file and the field)."""
    tuning = load_profile(name, field).robots.get(robot.name)
    if tuning is None:
        return robot
    merged = dc.replace(
        robot,
        governor={**(robot.governor or {}), **(tuning.governor or {})} or None,
        stabilizer={**(robot.stabilizer or {}), **(tuning.stabilizer or {})} or None)
    from drake_nav.control import StabilizerGains

    source = str(profiles_dir() / f"{name}.yaml")
    for check in (governor_parameters, lambda r: StabilizerGains.for_sensor(0.0, r)):
        try:
            check(merged)
        except InputError as error:
            raise InputError(error.reason, source=source,
                             field=f"robots.{robot.name}.{error.field}") from None
    return merged


@functools.cache
def _profiled_class(base, name: str):
    """A subclass of the scenario class ``base`` whose ``robot_model`` has the profile
    applied; it has the same dataclass fields, so ``dataclasses.replace`` (as the
    diagram builders use) keeps the profile."""

    def robot_model(self):
        return apply_profile(base.robot_model.fget(self), name)

    def __reduce__(self):  # picklable for the parallel benchmarks
        return (with_profile, (base(**{f.name: getattr(self, f.name)
                                       for f in dc.fields(self)}), name))

    return type(f"{base.__name__}[{name}]", (base,),
                {"robot_model": property(robot_model), "profile": name,
                 "__reduce__": __reduce__, "__module__": __name__})


def with_profile(scenario, name: str | None = None, field: str = "--profile"):
    """``scenario`` whose robot model has the profile ``name`` (default
    :data:`DEFAULT_PROFILE`) applied; ``scenario.profile`` names it."""
    name = DEFAULT_PROFILE if name is None else name
    load_profile(name, field)
    base = type(scenario)
    while getattr(base, "profile", None) is not None:  # already profiled: re-profile
        base = base.__mro__[1]
    profiled = _profiled_class(base, name)
    return profiled(**{f.name: getattr(scenario, f.name) for f in dc.fields(scenario)})
