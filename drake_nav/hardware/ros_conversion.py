"""LCM <-> ROS 2 conversions for the Husky relay (``ros/drake_nav_husky``), free of ROS.

The relay node only wires topics to these functions; they read ROS messages by
attribute (an ``rclpy`` message or a ``rosbags`` one alike) and build ROS messages
from the classes they are given (``types``: an object with the attributes
``TwistStamped``, ``Twist``, ``Vector3``, ``Header`` and ``Time``), so the same code
is tested here without a ROS install. Importing this module needs neither ROS nor
pydrake (only the generated LCM types).

Frames: a pose is in its header's ``frame_id`` (AMCL's ``map``, a motion-capture
system's ``site``...), copied into ``husky_pose_t.frame``; the twist is in the base
frame (``base_link``: forward speed ``linear.x``, yaw rate ``angular.z``). Times:
ROS stamps (``sec``, ``nanosec`` since the Unix epoch) <-> LCM ``utime`` (µs).
"""

from __future__ import annotations

import math

from drake_nav.hardware.lcmtypes import husky_command_t, husky_pose_t, husky_status_t

#: Rows/columns of x, y and yaw in a ROS 6×6 pose covariance (x, y, z, roll, pitch, yaw).
XY_YAW = (0, 1, 5)
#: Commands older than this (s) are not relayed (drake_nav's watchdog, docs/hardware.md); the
#: base's own ``cmd_vel_timeout`` then stops the robot.
COMMAND_MAX_AGE = 0.25
#: The Husky A200's index of the battery in ``Power.measured_voltages``.
A200_BATTERY_VOLTAGE = 0


def stamp_to_utime(stamp) -> int:
    """A ROS ``builtin_interfaces/Time`` -> µs since the Unix epoch."""
    return int(stamp.sec) * 1_000_000 + int(stamp.nanosec) // 1000


def utime_to_stamp(utime: int, types):
    """µs since the Unix epoch -> a ``types.Time`` (sec, nanosec)."""
    sec, micro = divmod(int(utime), 1_000_000)
    return types.Time(sec=sec, nanosec=micro * 1000)


def yaw_of(q) -> float:
    """Yaw (rad, about z, counter-clockwise) of a ``geometry_msgs/Quaternion``."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def planar_covariance(covariance) -> list[float]:
    """The [x, y, yaw] 3×3 block (row-major) of a ROS 6×6 pose covariance."""
    return [float(covariance[6 * i + j]) for i in XY_YAW for j in XY_YAW]


def _pose(header, pose_with_covariance, seq: int, twist) -> husky_pose_t:
    pose = pose_with_covariance.pose
    message = husky_pose_t()
    message.utime = stamp_to_utime(header.stamp)
    message.x, message.y = float(pose.position.x), float(pose.position.y)
    message.theta = yaw_of(pose.orientation)
    message.covariance = planar_covariance(pose_with_covariance.covariance)
    message.valid = True
    message.frame = str(header.frame_id)
    message.seq = int(seq)
    if twist is not None:
        message.twist_valid = True
        message.v, message.omega = map(float, twist)
    return message


def odometry_twist(odometry) -> tuple[float, float]:
    """The measured (v, ω) (m/s, rad/s, base frame) of a ``nav_msgs/Odometry``."""
    twist = odometry.twist.twist
    return float(twist.linear.x), float(twist.angular.z)


def odometry_to_pose(odometry, seq: int) -> husky_pose_t:
    """A ``nav_msgs/Odometry`` (e.g. ``platform/odom/filtered``) -> ``husky_pose_t`` in
    the odometry's frame (``header.frame_id``, usually ``odom``), with its twist."""
    return _pose(odometry.header, odometry.pose, seq, odometry_twist(odometry))


def localisation_to_pose(message, seq: int, twist=None) -> husky_pose_t:
    """A ``geometry_msgs/PoseWithCovarianceStamped`` (AMCL's ``amcl_pose``, a
    motion-capture pose) -> ``husky_pose_t`` in its frame; ``twist`` (v, ω) from
    odometry, if a recent one is at hand, else none (``twist_valid`` false)."""
    return _pose(message.header, message.pose, seq, twist)


def fresh_twist(odometry, now_utime: int, max_age: float = COMMAND_MAX_AGE):
    """The odometry's (v, ω) if it was measured at most ``max_age`` s before
    ``now_utime`` (µs), else None; None for no odometry."""
    if odometry is None:
        return None
    age = (now_utime - stamp_to_utime(odometry.header.stamp)) * 1e-6
    return odometry_twist(odometry) if 0.0 <= age <= max_age else None


def command_to_twist(command: husky_command_t, now_utime: int, types, frame_id: str = "base_link",
                     max_age: float = COMMAND_MAX_AGE):
    """A ``husky_command_t`` -> a ``types.TwistStamped`` for the base's ``cmd_vel``
    (linear.x = v, angular.z = ω, stamped with the command's time), or None if the
    command is more than ``max_age`` s old or from the future (clocks apart): not
    relayed, the base's timeout stops the robot. A NaN or infinite command becomes a
    zero twist stamped ``now_utime`` (stop at once)."""
    finite = math.isfinite(command.v) and math.isfinite(command.omega)
    if finite and abs(now_utime - command.utime) * 1e-6 > max_age:
        return None
    v, omega = (command.v, command.omega) if finite else (0.0, 0.0)
    header = types.Header(stamp=utime_to_stamp(command.utime if finite else now_utime, types),
                          frame_id=frame_id)
    twist = types.Twist(linear=types.Vector3(x=float(v), y=0.0, z=0.0),
                        angular=types.Vector3(x=0.0, y=0.0, z=float(omega)))
    return types.TwistStamped(header=header, twist=twist)


def status_message(utime: int, seq: int, *, emergency_stop=None, stop_status=None, power=None,
                   status=None) -> husky_status_t:
    """The base's status as a ``husky_status_t``, from the latest of each Clearpath
    topic (None: not received yet):

    * ``emergency_stop`` (``std_msgs/Bool``, ``platform/emergency_stop``): data true
      while e-stopped;
    * ``stop_status`` (``clearpath_platform_msgs/StopStatus``,
      ``platform/mcu/status/stop``): an unpowered stop loop is an e-stop,
      ``needs_reset`` a lockout;
    * ``power`` (``clearpath_platform_msgs/Power``, ``platform/mcu/status/power``):
      the battery voltage, ``measured_voltages[A200_BATTERY_VOLTAGE]`` (V);
    * ``status`` (``clearpath_platform_msgs/Status``, ``platform/mcu/status``): its
      ``hardware_id`` becomes the message.
    """
    message = husky_status_t()
    message.utime, message.seq = int(utime), int(seq)
    message.estop = bool(emergency_stop is not None and emergency_stop.data) or bool(
        stop_status is not None and not stop_status.stop_power_status)
    message.lockout = bool(stop_status is not None and stop_status.needs_reset)
    voltages = list(power.measured_voltages) if power is not None else []
    message.battery_voltage = (float(voltages[A200_BATTERY_VOLTAGE])
                               if len(voltages) > A200_BATTERY_VOLTAGE else math.nan)
    message.message = str(status.hardware_id) if status is not None else ""
    return message
