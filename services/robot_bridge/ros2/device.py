"""A ROS 2 robot as a :class:`~services.robot_bridge.device.HandDevice`, over zenoh with no ROS
installed: hand targets go out as a one-point ``trajectory_msgs/JointTrajectory`` (for a
ros2_control joint trajectory controller) or a ``sensor_msgs/JointState``, the wrist target as
``geometry_msgs/PoseStamped`` (for MoveIt Servo or a Cartesian controller); the robot's
``/joint_states`` come back as our joint state, stalls by the simulation's rule (velocity,
effort against its limit, distance to the target). Joint names go through a
:class:`~services.robot_bridge.ros2.joint_names.JointMap`."""

from __future__ import annotations

import threading
import time
from collections import Counter
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from common.hand_model import HandModel
from services.robot_bridge.device import DeviceRefused, DeviceState, LinkLost
from services.robot_bridge.ros2 import wire
from services.robot_bridge.ros2.joint_names import JointMap
from services.robot_bridge.ros2.participant import Ros2Participant
from services.robot_bridge.stall import StallDetector, StallRule


@dataclass(frozen=True)
class Ros2Topics:
    """Topic names and message choices (defaults: a ros2_control joint trajectory controller
    and MoveIt Servo's pose input)."""

    hand: str = "/joint_trajectory_controller/joint_trajectory"
    hand_type: Literal["trajectory", "joint_state"] = "trajectory"
    wrist: str | None = "/servo_node/pose_target_cmds"
    wrist_frame: str = "base_link"
    state: str = "/joint_states"
    time_from_start_s: float = 0.1  # trajectory: reach each target in this time
    state_timeout_s: float = 1.0  # no /joint_states for this long: the robot is unreachable


class Ros2Device:
    def __init__(
        self,
        participant: Ros2Participant,
        hand: HandModel,
        joint_map: JointMap,
        topics: Ros2Topics,
        rule: StallRule | None = None,
    ) -> None:
        self.node, self.hand, self.map, self.topics = participant, hand, joint_map, topics
        self.joint_names = hand.joint_names
        self.fingers = tuple(hand.fingers)
        self.theirs = [joint_map.theirs(n) for n in hand.joint_names]
        self.errors: Counter[str] = participant.errors
        self.info: dict[str, Any] = {"ros2": participant.mode, "state_topic": topics.state,
                                     "hand_topic": topics.hand}  # fmt: skip
        limits = np.array([joint_map.effort_limits_nm[n] for n in hand.joint_names])
        fingers = {f: [hand.joint_names.index(j) for j in js] for f, js in hand.fingers.items()}
        self.stall = StallDetector(limits, fingers, rule)
        self.lock = threading.Lock()
        self.latest: Any = None
        self.latest_at_s: float | None = None
        self.last_read: tuple[float, np.ndarray] | None = None
        self.targets = hand.clip(hand.origin_rad.copy())
        self.hand_pub = self.wrist_pub = None

    def on_joint_states(self, msg: Any) -> None:
        with self.lock:
            self.latest, self.latest_at_s = msg, time.monotonic()

    def connect(self) -> None:
        if self.hand_pub is None:
            hand_type = (
                wire.JOINT_TRAJECTORY
                if self.topics.hand_type == "trajectory"
                else (wire.JOINT_STATE)
            )
            self.hand_pub = self.node.publisher(self.topics.hand, hand_type)
            if self.topics.wrist:
                self.wrist_pub = self.node.publisher(self.topics.wrist, wire.POSE_STAMPED)
            self.node.subscribe(self.topics.state, wire.JOINT_STATE, self.on_joint_states)
        msg = self._fresh()
        missing = sorted(set(self.theirs) - set(msg.name))
        if missing:
            raise DeviceRefused(
                f"the robot's {self.topics.state} lacks joints {missing} (it has "
                f"{list(msg.name)}); map our joints to its names with --joint-map FILE"
            )

    def _fresh(self) -> Any:
        with self.lock:
            msg, at = self.latest, self.latest_at_s
        if msg is None or at is None:
            raise LinkLost(f"no {self.topics.state} from the robot yet")
        age = time.monotonic() - at
        if age > self.topics.state_timeout_s:
            raise LinkLost(f"no {self.topics.state} for {age:.1f} s")
        return msg

    def _send_hand(self, q_rad: np.ndarray) -> None:
        now = time.time_ns()
        if self.topics.hand_type == "trajectory":
            msg = wire.joint_trajectory(
                self.theirs, q_rad.tolist(), self.topics.time_from_start_s, stamp_ns=now
            )
        else:
            msg = wire.joint_state(self.theirs, q_rad.tolist(), stamp_ns=now)
        self.hand_pub.put(msg, now)

    def command(self, targets_rad, arm_position_m=None, arm_orientation_xyzw=None) -> None:
        for name, value in targets_rad.items():
            self.targets[self.joint_names.index(name)] = value
        self.targets = self.hand.clip(self.targets)
        self._send_hand(self.targets)
        if self.wrist_pub is not None and arm_position_m is not None:
            now = time.time_ns()
            pose = wire.pose_stamped(arm_position_m, arm_orientation_xyzw,
                                     frame_id=self.topics.wrist_frame, stamp_ns=now)  # fmt: skip
            self.wrist_pub.put(pose, now)

    def hold(self) -> None:
        """Command the hand where it is now; the wrist gets no more targets (MoveIt Servo
        stops by its own command timeout)."""
        state = self.read_state()
        self.targets = state.positions_rad.copy()
        self._send_hand(self.targets)

    def read_state(self) -> DeviceState:
        msg = self._fresh()
        index = {n: i for i, n in enumerate(msg.name)}
        try:
            rows = [index[n] for n in self.theirs]
        except KeyError as exc:
            raise LinkLost(f"{self.topics.state} lacks joint {exc}") from None

        def column(values) -> np.ndarray:
            values = np.asarray(values, float)
            return values[rows] if len(values) == len(msg.name) else np.zeros(len(rows))

        pos, eff = column(msg.position), column(msg.effort)
        now = time.monotonic()
        if len(msg.velocity) == len(msg.name):
            vel = column(msg.velocity)
        elif self.last_read is not None and now > self.last_read[0]:
            vel = (pos - self.last_read[1]) / (now - self.last_read[0])
        else:
            vel = np.zeros(len(rows))
        dt = 0.0 if self.last_read is None else now - self.last_read[0]
        self.last_read = (now, pos)
        stalled = self.stall.update(pos, vel, eff, self.targets, dt)
        return DeviceState(pos, vel, eff, stalled)

    def close(self, power_off: bool) -> None:
        """A ROS robot's power is its own driver's: nothing is switched off."""
        try:
            if self.hand_pub is not None and self.latest is not None:
                self.hold()
        except LinkLost:
            pass
