# drake_nav_husky relay parameters (ros2 launch drake_nav_husky relay.launch.py).
# Topics are relative to the namespace given at launch (the robot's, e.g. a200_0000).
drake_nav_husky_relay:
  ros__parameters:
    lcm_url: "udpm://239.255.76.67:7667?ttl=1"   # the same as drake-nav hardware --lcm-url
    cmd_vel_topic: cmd_vel                        # geometry_msgs/TwistStamped, to the base
    cmd_vel_frame: base_link
    cmd_vel_stamped: true                         # Jazzy: TwistStamped; false: Twist (Humble's a200 config)
    odom_topic: platform/odom/filtered            # nav_msgs/Odometry: measured twist (and pose if pose_source is odom)
    pose_source: localisation                     # localisation | odom
    localisation_topic: amcl_pose                 # geometry_msgs/PoseWithCovarianceStamped (AMCL or motion capture)
    emergency_stop_topic: platform/emergency_stop # std_msgs/Bool
    stop_status_topic: platform/mcu/status/stop   # clearpath_platform_msgs/StopStatus
    power_topic: platform/mcu/status/power        # clearpath_platform_msgs/Power
    status_topic: platform/mcu/status             # clearpath_platform_msgs/Status
    status_period: 0.2                            # s: husky_status_t at least this often (and on change)
