"""ROS 1 robots over zenoh-bridge-ros1 (no ROS installed)."""
