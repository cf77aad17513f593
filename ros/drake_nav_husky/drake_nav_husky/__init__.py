"""drake_nav <-> Clearpath Husky A200 (ROS 2) relay."""
