"""The drake_nav <-> Husky relay node (ROS 2, rclpy); runs on the robot.

Wiring only: every conversion is a function of ``drake_nav.hardware.ros_conversion``
(tested in drake_nav without ROS). LCM channels: HUSKY_COMMAND -> ``cmd_vel``
(TwistStamped); odometry or the localisation pose -> HUSKY_POSE; the Clearpath status
topics -> HUSKY_STATUS (on change and every ``status_period`` s). See docs/hardware.md.
"""

import threading
import time

import lcm
import rclpy
from builtin_interfaces.msg import Time
from clearpath_platform_msgs.msg import Power, Status, StopStatus
from geometry_msgs.msg import PoseWithCovarianceStamped, Twist, TwistStamped, Vector3
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from std_msgs.msg import Bool, Header

from drake_nav.hardware import ros_conversion
from drake_nav.hardware.lcmtypes import husky_command_t

COMMAND_CHANNEL, POSE_CHANNEL, STATUS_CHANNEL = "HUSKY_COMMAND", "HUSKY_POSE", "HUSKY_STATUS"


class RosTypes:
    """The ROS message classes ros_conversion builds."""

    TwistStamped, Twist, Vector3, Header, Time = TwistStamped, Twist, Vector3, Header, Time


class Relay(Node):
    def __init__(self):
        super().__init__("drake_nav_husky_relay")
        p = {name: self.declare_parameter(name, default).value for name, default in (
            ("lcm_url", ""), ("cmd_vel_topic", "cmd_vel"), ("cmd_vel_frame", "base_link"),
            ("cmd_vel_stamped", True),
            ("odom_topic", "platform/odom/filtered"), ("pose_source", "localisation"),
            ("localisation_topic", "amcl_pose"),
            ("emergency_stop_topic", "platform/emergency_stop"),
            ("stop_status_topic", "platform/mcu/status/stop"),
            ("power_topic", "platform/mcu/status/power"),
            ("status_topic", "platform/mcu/status"), ("status_period", 0.2))}
        self.frame = p["cmd_vel_frame"]
        self.bus = lcm.LCM(p["lcm_url"])
        self.lock = threading.Lock()
        self.odometry = None
        self.latest = {}  # the latest message of each status topic
        self.pose_seq = self.status_seq = 0
        self.last_status = None
        # Jazzy's diff_drive_controller takes TwistStamped; Humble's a200 config Twist.
        self.stamped = bool(p["cmd_vel_stamped"])
        self.cmd_vel = self.create_publisher(TwistStamped if self.stamped else Twist,
                                             p["cmd_vel_topic"], 1)
        self.create_subscription(Odometry, p["odom_topic"], self.on_odometry,
                                 qos_profile_sensor_data)
        if p["pose_source"] == "localisation":
            self.create_subscription(PoseWithCovarianceStamped, p["localisation_topic"],
                                     self.on_localisation, 10)
        for key, kind in (("emergency_stop", Bool), ("stop_status", StopStatus),
                          ("power", Power), ("status", Status)):
            self.create_subscription(kind, p[f"{key}_topic"],
                                     lambda message, key=key: self.on_status(key, message), 10)
        self.use_odometry_pose = p["pose_source"] == "odom"
        self.create_timer(float(p["status_period"]), lambda: self.publish_status(force=True))
        self.bus.subscribe(COMMAND_CHANNEL, self.on_command)

    def now_utime(self) -> int:
        return self.get_clock().now().nanoseconds // 1000

    def on_command(self, channel, data):
        try:
            command = husky_command_t.decode(data)
        except Exception:  # noqa: BLE001 - not a command: drop it (never end the LCM thread)
            return
        twist = ros_conversion.command_to_twist(command, self.now_utime(), RosTypes, self.frame)
        if twist is not None:
            self.send(twist)

    def send(self, twist):
        self.cmd_vel.publish(twist if self.stamped else twist.twist)

    def publish_pose(self, message):
        self.bus.publish(POSE_CHANNEL, message.encode())
        self.pose_seq += 1

    def on_odometry(self, odometry):
        with self.lock:
            self.odometry = odometry
            if self.use_odometry_pose:
                self.publish_pose(ros_conversion.odometry_to_pose(odometry, self.pose_seq))

    def on_localisation(self, message):
        with self.lock:
            twist = ros_conversion.fresh_twist(self.odometry, self.now_utime())
            self.publish_pose(ros_conversion.localisation_to_pose(message, self.pose_seq, twist))

    def on_status(self, key, message):
        with self.lock:
            self.latest[key] = message
        self.publish_status(force=False)

    def publish_status(self, force: bool):
        with self.lock:
            status = ros_conversion.status_message(self.now_utime(), self.status_seq,
                                                   **self.latest)
            changed = (status.estop, status.lockout) != self.last_status
            if not (force or changed):
                return
            self.last_status = (status.estop, status.lockout)
            self.status_seq += 1
            self.bus.publish(STATUS_CHANNEL, status.encode())


def main():
    rclpy.init()
    node = Relay()

    def handle_lcm():
        while rclpy.ok():
            node.bus.handle_timeout(100)

    threading.Thread(target=handle_lcm, daemon=True).start()
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        stop = husky_command_t()  # zero velocity, stamped now
        stop.utime = node.now_utime()
        node.send(ros_conversion.command_to_twist(stop, stop.utime, RosTypes, node.frame))
        time.sleep(0.05)
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
