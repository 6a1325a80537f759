"""The ROS 2 backend over zenoh with no ROS install: rmw_zenoh's keys, liveliness tokens and CDR
(wire.py, pure), a participant that publishes and subscribes as a ROS 2 node (participant.py),
the robot as a bridge device (device.py), the joint-state mirror for RViz and bags
(mirror.py), and the file that names our joints on a robot that calls them otherwise
(joint_names.py). Imports ``common`` and the bridge's device contract and stall rule; the one
room of the bridge that opens zenoh itself (a ROS 2 participant is a zenoh session)."""
