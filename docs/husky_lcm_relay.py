#!/usr/bin/env python3
"""LCM <-> ROS relay for a Clearpath Husky (ROS 1 Noetic, rospy); runs on the robot.

Not part of the drake_nav package (nothing imports it; rospy is not a dependency).
Copy it and the generated ``drake_nav/hardware/lcmtypes/`` folder to the robot; it
needs only ``rospy``, ``tf`` and the ``lcm`` Python package. Run it with the same LCM
URL as ``drake-nav hardware --lcm-url`` (e.g. ``udpm://239.255.76.67:7667?ttl=1``:
LCM's default ttl=0 never leaves the machine):

    rosrun <your_pkg> husky_lcm_relay.py _lcm_url:='udpm://239.255.76.67:7667?ttl=1'

HUSKY_COMMAND (husky_command_t) -> geometry_msgs/Twist on ~cmd_vel_topic (linear.x = v,
angular.z = omega); commands older than 0.25 s and undecodable bytes are dropped, and the
Husky's velocity controller stops the robot by itself when commands stop (its
cmd_vel_timeout, 0.25 s); a command with a NaN or infinite velocity stops the robot at once.
~pose_topic (nav_msgs/Odometry, e.g. robot_localization's /odometry/filtered) ->
HUSKY_POSE (husky_pose_t): x, y, yaw, the [x, y, yaw] block of the 6x6 covariance, the
header stamp as utime (Unix µs: keep both clocks synchronised, e.g. with chrony).
"""

import math
import struct
import threading

import lcm
import rospy
from geometry_msgs.msg import Twist
from lcmtypes import husky_command_t, husky_pose_t
from nav_msgs.msg import Odometry
from tf.transformations import euler_from_quaternion

COMMAND_TIMEOUT = 0.25  # s
XY_YAW = (0, 1, 5)  # rows/columns of x, y, yaw in a ROS 6x6 pose covariance


def main():
    rospy.init_node("husky_lcm_relay")
    bus = lcm.LCM(rospy.get_param("~lcm_url", ""))
    twist_out = rospy.Publisher(rospy.get_param("~cmd_vel_topic", "cmd_vel"), Twist,
                                queue_size=1)

    def on_command(channel, data):
        try:
            command = husky_command_t.decode(data)
        except (ValueError, struct.error):
            return  # not a command: ignore it (an exception would end the LCM thread)
        if not (math.isfinite(command.v) and math.isfinite(command.omega)):
            twist_out.publish(Twist())  # a broken command: stop now
            return
        if abs(rospy.Time.now().to_sec() - command.utime * 1e-6) > COMMAND_TIMEOUT:
            return  # stale (or clocks apart): let the controller's timeout stop the robot
        twist = Twist()
        twist.linear.x, twist.angular.z = command.v, command.omega
        twist_out.publish(twist)

    def on_odometry(odometry):
        pose, q = odometry.pose.pose.position, odometry.pose.pose.orientation
        message = husky_pose_t()
        message.utime = odometry.header.stamp.to_nsec() // 1000
        message.x, message.y = pose.x, pose.y
        message.theta = euler_from_quaternion([q.x, q.y, q.z, q.w])[2]
        message.covariance = [odometry.pose.covariance[6 * i + j] for i in XY_YAW for j in XY_YAW]
        message.valid = True
        bus.publish("HUSKY_POSE", message.encode())

    bus.subscribe("HUSKY_COMMAND", on_command)
    rospy.Subscriber(rospy.get_param("~pose_topic", "/odometry/filtered"), Odometry,
                     on_odometry, queue_size=10)

    def handle_lcm():
        while not rospy.is_shutdown():
            bus.handle_timeout(100)

    threading.Thread(target=handle_lcm, daemon=True).start()
    rospy.spin()


if __name__ == "__main__":
    main()
