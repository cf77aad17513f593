<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>drake_nav_husky</name>
  <version>0.1.0</version>
  <description>LCM to ROS 2 relay between drake_nav and a Clearpath Husky A200 (cmd_vel,
    odometry, a site-frame localisation, e-stop/lockout/battery status).</description>
  <maintainer email="drake-nav@example.com">drake_nav</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>clearpath_platform_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <!-- Not a rosdep key: `pip install lcm==1.5.3` and drake_nav (for
       drake_nav.hardware.ros_conversion and its LCM types) on the robot. -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
