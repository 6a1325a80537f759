"""The Rethink Sawyer arm: its kinematics and Intera over zenoh-bridge-ros1."""
