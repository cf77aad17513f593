"""The robot station: what the navigation stack talks to (SPEC §1, §8).

Ports, identical for the simulated and the hardware station:

* input ``command``: u = [v, ω] requested (m/s, rad/s), before saturation;
* output ``pose``: the robot's pose [x, y, θ] in the world frame (m, rad); in
  simulation this is the true state, used for scoring and logging;
* output ``velocity``: the applied, saturated [v, ω];
* output ``wheel_speeds``: [φ̇_r, φ̇_l] (rad/s).
"""

from pydrake.systems.framework import Diagram, DiagramBuilder

from drake_nav.scenario import Scenario
from drake_nav.systems import LaggedUnicyclePlant, UnicyclePlant

#: Simulated plants: ``kinematic`` is eq. (7) with saturation (the governor's own model);
#: ``realistic`` adds the base's velocity lag and acceleration limits.
PLANTS = {"kinematic": UnicyclePlant, "realistic": LaggedUnicyclePlant}


def MakeRobotStation(
    scenario: Scenario, *, hardware: bool = False, plant: str = "kinematic"
) -> Diagram:
    """The simulated robot (``hardware=False``, with the ``plant`` model of PLANTS) or
    the robot over LCM (``hardware=True``)."""
    if hardware:
        raise NotImplementedError("the hardware station (Husky LCM bridge) is not built yet")
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem(
        "plant", PLANTS[plant](scenario.robot_model, initial_pose=scenario.start)
    )
    builder.ExportInput(plant.get_input_port(), "command")
    for name in ("pose", "velocity", "wheel_speeds"):
        builder.ExportOutput(plant.GetOutputPort(name), name)
    station = builder.Build()
    station.set_name("station")
    return station
