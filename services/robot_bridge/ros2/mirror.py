"""Our rig's ``state`` and ``command`` mirrored as ``sensor_msgs/JointState`` on ROS 2 topics
(``/teleop/<rig>/joint_states`` and ``/teleop/<rig>/joint_commands``, the robot's joint names
from the joint map), so RViz, ``ros2 topic echo`` and ``ros2 bag record`` work on a running
pipeline whatever the robot backend."""

from __future__ import annotations

from common.messages import HandCommand, RobotState
from common.runtime import ServiceRuntime
from services.robot_bridge.ros2 import wire
from services.robot_bridge.ros2.joint_names import JointMap
from services.robot_bridge.ros2.participant import Ros2Participant


def mirror_topics(rig: str) -> tuple[str, str]:
    """(state topic, command topic) for a rig."""
    return f"/teleop/{rig}/joint_states", f"/teleop/{rig}/joint_commands"


class Ros2Mirror:
    def __init__(self, rt: ServiceRuntime, node: Ros2Participant, joint_map: JointMap) -> None:
        self.map = joint_map
        state_topic, command_topic = mirror_topics(rt.keys.rig)
        self.state_pub = node.publisher(state_topic, wire.JOINT_STATE)
        self.command_pub = node.publisher(command_topic, wire.JOINT_STATE)
        rt.info["ros2_mirror"] = f"{state_topic},{command_topic}"
        rt.subscribe(rt.keys.state, RobotState, self.on_state)
        rt.subscribe(rt.keys.command, HandCommand, self.on_command)

    def _names(self, ours: list[str]) -> list[str]:
        return [self.map.ours_to_theirs.get(n, n) for n in ours]

    def on_state(self, msg: RobotState) -> None:
        names = self._names(msg.joint_names)
        ros = wire.joint_state(
            names, msg.positions_rad, msg.velocities_rad_s, msg.efforts_nm, stamp_ns=msg.stamp_ns
        )
        self.state_pub.put(ros, msg.stamp_ns)

    def on_command(self, msg: HandCommand) -> None:
        ros = wire.joint_state(
            self._names(msg.joint_names), msg.positions_rad, stamp_ns=msg.source_stamp_ns
        )
        self.command_pub.put(ros, msg.source_stamp_ns)
