"""The ROS 2 relay's conversions (drake_nav.hardware.ros_conversion), on ROS messages
made, serialised (CDR) and parsed by rosbags: no ROS install needed. The relay node
itself (ros/drake_nav_husky) is only parsed, never imported."""

import ast
import math
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from drake_nav.hardware import ros_conversion as rc
from drake_nav.hardware.lcmtypes import husky_command_t, husky_pose_t, husky_status_t

ROOT = Path(__file__).resolve().parent.parent
NODE = ROOT / "ros" / "drake_nav_husky" / "drake_nav_husky" / "relay_node.py"

#: clearpath_platform_msgs (ROS 2), as published by Clearpath (clearpath_msgs).
CLEARPATH_MSGS = {
    "StopStatus": """std_msgs/Header header
bool stop_power_status
bool external_stop_present
bool needs_reset
""",
    "Power": """std_msgs/Header header
int8 NOT_APPLICABLE=-1
int8 shore_power_connected
int8 battery_connected
int8 power_12v_user_nominal
int8 charging_complete
uint8 A200_BATTERY_VOLTAGE=0
uint8 A200_LEFT_DRIVER_VOTLAGE=1
uint8 A200_RIGHT_DRIVER_VOLTAGE=2
uint8 A200_VOLTAGES_SIZE=3
float32[] measured_voltages
float32[] measured_currents
""",
    "Status": """std_msgs/Header header
string hardware_id
string firmware_version
uint8[] firmware_errors
builtin_interfaces/Duration mcu_uptime
builtin_interfaces/Duration connection_uptime
""",
}


@pytest.fixture(scope="module")
def store():
    store = get_typestore(Stores.ROS2_JAZZY)
    for name, text in CLEARPATH_MSGS.items():
        store.register(get_types_from_msg(text, f"clearpath_platform_msgs/msg/{name}"))
    return store


def roundtrip(store, message):
    """The message as a ROS 2 node receives it: CDR bytes, parsed back."""
    return store.deserialize_cdr(store.serialize_cdr(message, message.__msgtype__),
                                 message.__msgtype__)


def types_of(store):
    t = store.types
    return SimpleNamespace(TwistStamped=t["geometry_msgs/msg/TwistStamped"],
                           Twist=t["geometry_msgs/msg/Twist"],
                           Vector3=t["geometry_msgs/msg/Vector3"],
                           Header=t["std_msgs/msg/Header"],
                           Time=t["builtin_interfaces/msg/Time"])


def header(store, utime, frame):
    t = store.types
    sec, micro = divmod(utime, 1_000_000)
    return t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](
        sec=sec, nanosec=micro * 1000), frame_id=frame)


def pose_with_covariance(store, x, y, yaw):
    t = store.types
    import numpy as np
    covariance = np.zeros(36)
    covariance[0], covariance[7], covariance[35], covariance[5] = 0.01, 0.02, 0.03, 0.004
    return t["geometry_msgs/msg/PoseWithCovariance"](
        pose=t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
            orientation=t["geometry_msgs/msg/Quaternion"](
                x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))),
        covariance=covariance)


def twist(store, v, omega):
    t = store.types
    return t["geometry_msgs/msg/Twist"](linear=t["geometry_msgs/msg/Vector3"](x=v, y=0.0, z=0.0),
                                        angular=t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0,
                                                                              z=omega))


UTIME = 1_760_000_000_123_456


def test_odometry_to_pose(store):
    import numpy as np
    odometry = roundtrip(store, store.types["nav_msgs/msg/Odometry"](
        header=header(store, UTIME, "odom"), child_frame_id="base_link",
        pose=pose_with_covariance(store, 1.5, -2.0, 2.5),
        twist=store.types["geometry_msgs/msg/TwistWithCovariance"](
            twist=twist(store, 0.4, -0.3), covariance=np.zeros(36))))
    message = husky_pose_t.decode(rc.odometry_to_pose(odometry, seq=7).encode())
    assert message.utime == UTIME and message.frame == "odom" and message.seq == 7
    assert (message.x, message.y) == (1.5, -2.0)
    assert message.theta == pytest.approx(2.5, abs=1e-12) and message.valid
    assert message.covariance == pytest.approx([0.01, 0, 0.004, 0, 0.02, 0, 0, 0, 0.03])
    assert message.twist_valid and (message.v, message.omega) == (0.4, -0.3)


def test_localisation_to_pose_with_and_without_twist(store):
    amcl = roundtrip(store, store.types["geometry_msgs/msg/PoseWithCovarianceStamped"](
        header=header(store, UTIME, "site"), pose=pose_with_covariance(store, 3.0, 4.0, -3.0)))
    message = rc.localisation_to_pose(amcl, seq=0)
    assert message.frame == "site" and message.theta == pytest.approx(-3.0)
    assert not message.twist_valid
    message = rc.localisation_to_pose(amcl, seq=1, twist=(0.2, 0.1))
    assert message.twist_valid and (message.v, message.omega, message.seq) == (0.2, 0.1, 1)


def test_fresh_twist(store):
    odometry = SimpleNamespace(header=header(store, UTIME, "odom"), twist=SimpleNamespace(
        twist=twist(store, 0.5, 0.25)))
    assert rc.fresh_twist(odometry, UTIME + 100_000) == (0.5, 0.25)
    assert rc.fresh_twist(odometry, UTIME + 300_000) is None  # older than 0.25 s
    assert rc.fresh_twist(odometry, UTIME - 1) is None  # from the future
    assert rc.fresh_twist(None, UTIME) is None


def test_command_to_twist_stamped(store):
    command = husky_command_t()
    command.utime, command.v, command.omega = UTIME, 0.8, -0.6
    twist_msg = roundtrip(store, rc.command_to_twist(command, UTIME + 20_000, types_of(store)))
    assert twist_msg.__msgtype__ == "geometry_msgs/msg/TwistStamped"
    assert rc.stamp_to_utime(twist_msg.header.stamp) == UTIME
    assert twist_msg.header.frame_id == "base_link"
    assert (twist_msg.twist.linear.x, twist_msg.twist.angular.z) == (0.8, -0.6)
    assert twist_msg.twist.linear.y == twist_msg.twist.angular.x == 0.0
    # Stale or from the future: not relayed (the base's cmd_vel_timeout stops it).
    assert rc.command_to_twist(command, UTIME + 260_000, types_of(store)) is None
    assert rc.command_to_twist(command, UTIME - 260_000, types_of(store)) is None
    # Broken: a zero twist now.
    command.v = math.nan
    stop = rc.command_to_twist(command, UTIME + 10**7, types_of(store))
    assert (stop.twist.linear.x, stop.twist.angular.z) == (0.0, 0.0)
    assert rc.stamp_to_utime(stop.header.stamp) == UTIME + 10**7


def test_status_from_clearpath_topics(store):
    t = store.types
    stop = roundtrip(store, t["clearpath_platform_msgs/msg/StopStatus"](
        header=header(store, UTIME, ""), stop_power_status=True, external_stop_present=True,
        needs_reset=False))
    import numpy as np
    power = roundtrip(store, t["clearpath_platform_msgs/msg/Power"](
        header=header(store, UTIME, ""), shore_power_connected=0, battery_connected=1,
        power_12v_user_nominal=1, charging_complete=-1,
        measured_voltages=np.array([25.5, 25.1, 25.2], dtype=np.float32),
        measured_currents=np.zeros(3, dtype=np.float32)))
    duration = t["builtin_interfaces/msg/Duration"](sec=5, nanosec=0)
    status = roundtrip(store, t["clearpath_platform_msgs/msg/Status"](
        header=header(store, UTIME, ""), hardware_id="A200-0000", firmware_version="1.0",
        firmware_errors=np.zeros(0, dtype=np.uint8), mcu_uptime=duration,
        connection_uptime=duration))
    released = roundtrip(store, t["std_msgs/msg/Bool"](data=False))
    pressed = roundtrip(store, t["std_msgs/msg/Bool"](data=True))

    ok = husky_status_t.decode(rc.status_message(UTIME, 3, emergency_stop=released,
                                                 stop_status=stop, power=power,
                                                 status=status).encode())
    assert (ok.estop, ok.lockout, ok.seq, ok.message) == (False, False, 3, "A200-0000")
    assert ok.battery_voltage == pytest.approx(25.5)
    assert rc.status_message(UTIME, 0, emergency_stop=pressed).estop
    unpowered = t["clearpath_platform_msgs/msg/StopStatus"](
        header=stop.header, stop_power_status=False, external_stop_present=True,
        needs_reset=False)
    assert rc.status_message(UTIME, 0, stop_status=unpowered).estop
    locked = t["clearpath_platform_msgs/msg/StopStatus"](
        header=stop.header, stop_power_status=True, external_stop_present=True,
        needs_reset=True)
    assert rc.status_message(UTIME, 0, stop_status=locked).lockout
    nothing = rc.status_message(UTIME, 0)
    assert not nothing.estop and not nothing.lockout and math.isnan(nothing.battery_voltage)


def test_conversions_import_without_pydrake():
    code = ("import sys; sys.modules['pydrake'] = None\n"
            "import drake_nav.hardware.ros_conversion, drake_nav.hardware.lcmtypes\n")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_relay_node_only_wires_tested_functions():
    tree = ast.parse(NODE.read_text())
    drake_nav_imports = {(node.module, alias.name) for node in ast.walk(tree)
                         if isinstance(node, ast.ImportFrom) and node.module
                         and node.module.startswith("drake_nav") for alias in node.names}
    assert drake_nav_imports == {("drake_nav.hardware", "ros_conversion"),
                                 ("drake_nav.hardware.lcmtypes", "husky_command_t")}
    used = {node.attr for node in ast.walk(tree) if isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name) and node.value.id == "ros_conversion"}
    assert used == {"command_to_twist", "odometry_to_pose", "localisation_to_pose",
                    "fresh_twist", "status_message"}
    assert all(callable(getattr(rc, name)) for name in used)
    # No arithmetic on message fields in the node: conversions live in drake_nav.
    assert not [node for node in ast.walk(tree) if isinstance(node, ast.BinOp)
                and not isinstance(node.op, ast.FloorDiv)]


def test_ros_package_files():
    package = NODE.parent.parent
    for name in ("package.xml", "setup.py", "setup.cfg", "resource/drake_nav_husky",
                 "launch/relay.launch.py", "config/relay.yaml"):
        assert (package / name).is_file(), name
    assert "<build_type>ament_python</build_type>" in (package / "package.xml").read_text()
    ast.parse((package / "launch" / "relay.launch.py").read_text())
