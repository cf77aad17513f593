"""Drake LeafSystems of the navigation stack, one per file."""

from drake_nav.systems.explicit_reference_governor import ExplicitReferenceGovernor
from drake_nav.systems.goal_sequencer import GoalSequencer
from drake_nav.systems.lagged_unicycle_plant import LaggedUnicyclePlant
from drake_nav.systems.lidar_sensor import LidarSensor
from drake_nav.systems.nmpc_controller import NmpcController
from drake_nav.systems.obstacle_handover import ObstacleHandover
from drake_nav.systems.obstacle_mapper import ObstacleMapper
from drake_nav.systems.planner_system import PlannerSystem
from drake_nav.systems.polar_stabilizer import PolarStabilizer, StabilizerGains
from drake_nav.systems.unicycle_plant import UnicyclePlant, UnicyclePlant_
from drake_nav.systems.waypoint_selector import WaypointSelector

__all__ = [
    "ExplicitReferenceGovernor",
    "GoalSequencer",
    "LaggedUnicyclePlant",
    "LidarSensor",
    "NmpcController",
    "ObstacleHandover",
    "ObstacleMapper",
    "PlannerSystem",
    "PolarStabilizer",
    "StabilizerGains",
    "UnicyclePlant",
    "UnicyclePlant_",
    "WaypointSelector",
]
