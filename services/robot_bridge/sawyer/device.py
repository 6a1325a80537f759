"""A Rethink Sawyer as an :class:`~services.robot_bridge.device.ArmDevice`, speaking Intera's
ROS 1 topics through zenoh-bridge-ros1: joint position commands out
(``intera_core_msgs/JointCommand`` on the limb's ``joint_command``, position mode), the robot's
``/robot/joint_states``, the limb's ``endpoint_state`` and ``/robot/state`` in. It moves only
while the robot reports itself enabled and not stopped; it sets Intera's own command timeout
(``joint_command_timeout``), so the robot stops by itself, a second deadman behind the bridge's.
Wrist poses become joint targets through a :class:`~services.robot_bridge.sawyer.follower.
WristFollower` (workspace box, IK, velocity and joint limits)."""

from __future__ import annotations

import threading
import time
from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np

from services.robot_bridge.device import DeviceState, DeviceStopped, LinkLost
from services.robot_bridge.ros1 import wire
from services.robot_bridge.ros1.link import Ros1Link
from services.robot_bridge.sawyer.follower import WristFollower
from services.robot_bridge.sawyer.kinematics import JOINTS

ESTOP_SOURCES = {1: "the e-stop button", 2: "an unknown source", 3: "a joint fault",
                 4: "the motor controller"}  # fmt: skip
MAX_STEP_S = 0.1  # a command after a longer gap moves as if this long had passed


@dataclass(frozen=True)
class InteraTopics:
    """Intera's topic names for one limb, and how stale its joint states may get."""

    limb: str = "right"
    joint_states: str = "/robot/joint_states"
    robot_state: str = "/robot/state"
    state_timeout_s: float = 0.15  # Intera publishes joint states at 100 Hz
    command_timeout_s: float = 0.2  # Intera's: the robot stops when commands stop this long

    def limb_topic(self, name: str) -> str:
        return f"/robot/limb/{self.limb}/{name}"


class SawyerArm:
    def __init__(self, link: Ros1Link, follower: WristFollower, topics: InteraTopics) -> None:
        self.link, self.follower, self.topics = link, follower, topics
        self.kin = follower.kin
        self.joint_names = JOINTS
        self.errors: Counter[str] = link.errors
        self.info: dict[str, Any] = {
            "arm": "sawyer", "arm_limb": topics.limb,
            "arm_poses_clipped": 0, "arm_poses_unreachable": 0,
        }  # fmt: skip
        self.lock = threading.Lock()
        self.joints: tuple[float, Any] | None = None  # (monotonic s, JointState)
        self.endpoint: Any = None
        self.state: Any = None
        self.command_pub = self.timeout_pub = None
        self.last_command_s: float | None = None
        self.timeout_sent_s = -np.inf

    def _on_joints(self, msg: Any) -> None:
        with self.lock:
            self.joints = (time.monotonic(), msg)

    def _on_endpoint(self, msg: Any) -> None:
        with self.lock:
            self.endpoint = msg

    def _on_state(self, msg: Any) -> None:
        with self.lock:
            self.state = msg

    def connect(self) -> None:
        if self.command_pub is None:
            t = self.topics
            command = t.limb_topic("joint_command")
            self.command_pub = self.link.publisher(command, wire.JOINT_COMMAND)
            self.timeout_pub = self.link.publisher(
                t.limb_topic("joint_command_timeout"), wire.FLOAT64
            )
            self.link.subscribe(t.joint_states, wire.JOINT_STATE, self._on_joints)
            self.link.subscribe(t.limb_topic("endpoint_state"), wire.ENDPOINT_STATE,
                                self._on_endpoint)  # fmt: skip
            self.link.subscribe(t.robot_state, wire.ROBOT_STATE, self._on_state)
        q = self._check()
        self._send_timeout(force=True)
        self.follower.reset(q)
        self.last_command_s = None

    def _check(self) -> np.ndarray:
        """The measured arm joints (rad) if the arm may move; LinkLost or DeviceStopped."""
        with self.lock:
            joints, state = self.joints, self.state
        if joints is None:
            raise LinkLost(f"no {self.topics.joint_states} from the Sawyer yet")
        age = time.monotonic() - joints[0]
        if age > self.topics.state_timeout_s:
            raise LinkLost(f"no {self.topics.joint_states} from the Sawyer for {age:.2f} s")
        if state is None:
            raise LinkLost(f"no {self.topics.robot_state} from the Sawyer yet")
        if state.stopped:
            source = ESTOP_SOURCES.get(int(state.estop_source), "an unknown source")
            raise DeviceStopped(f"the Sawyer is e-stopped (by {source}); release it and "
                                "enable the robot")  # fmt: skip
        if state.error:
            raise DeviceStopped("the Sawyer reports an error; clear it and enable the robot")
        if not state.enabled:
            raise DeviceStopped("the Sawyer is not enabled (enable it: rosrun intera_interface "
                                "enable_robot.py -e)")  # fmt: skip
        msg = joints[1]
        index = {n: i for i, n in enumerate(msg.name)}
        missing = [n for n in JOINTS if n not in index]
        if missing:
            raise LinkLost(f"{self.topics.joint_states} lacks joints {missing}")
        return np.array([msg.position[index[n]] for n in JOINTS], float)

    def _send_timeout(self, force: bool = False) -> None:
        """Intera's command timeout, sent at connect and then every second (a robot restarted
        meanwhile gets it again)."""
        now = time.monotonic()
        if force or now - self.timeout_sent_s >= 1.0:
            self.timeout_pub.put(wire.float64(self.topics.command_timeout_s))
            self.timeout_sent_s = now

    def _send(self, q_rad: np.ndarray) -> None:
        msg = wire.joint_command(list(JOINTS), q_rad.tolist(), stamp_ns=time.time_ns())
        self.command_pub.put(msg)

    def command(self, position_m: list[float], orientation_xyzw: list[float]) -> None:
        self._check()
        now = time.monotonic()
        dt = 0.0 if self.last_command_s is None else min(MAX_STEP_S, now - self.last_command_s)
        self.last_command_s = now
        step = self.follower.step(position_m, orientation_xyzw, dt)
        for flag in ("clipped", "unreachable"):
            if getattr(step, flag):
                self.info[f"arm_poses_{flag}"] += 1
        self.info["arm_pose"] = (
            "unreachable: holding" if step.unreachable
            else "clipped to the workspace" if step.clipped else "following"
        )  # fmt: skip
        self._send(step.q_rad)
        self._send_timeout()

    def hold(self) -> None:
        """Command the joints where they are once; the arm stops there (and, with no more
        commands, by Intera's own timeout)."""
        q = self._check()
        self.follower.reset(q)
        self.last_command_s = None
        self._send(q)

    def read_state(self) -> DeviceState:
        q = self._check()
        with self.lock:
            msg, endpoint = self.joints[1], self.endpoint
        index = {n: i for i, n in enumerate(msg.name)}

        def column(values) -> np.ndarray:
            if len(values) != len(msg.name):
                return np.zeros(len(JOINTS))
            return np.array([values[index[n]] for n in JOINTS], float)

        if endpoint is not None:
            p, o = endpoint.pose.position, endpoint.pose.orientation
            pos, orn = self.kin.wrist_from_endpoint((p.x, p.y, p.z), (o.x, o.y, o.z, o.w))
        else:
            pos, orn = self.kin.wrist_pose(q)
        return DeviceState(q, column(msg.velocity), column(msg.effort), {},
                           pos.tolist(), orn.tolist())  # fmt: skip

    def close(self) -> None:
        try:
            if self.command_pub is not None:
                self.hold()
        except LinkLost:
            pass
