"""A ROS 2 robot as ``rmw_zenoh`` puts it on zenoh, played by a plain zenoh session (no ROS
here): it declares its node, its ``/joint_states`` publisher and its trajectory subscription
as liveliness tokens, publishes CDR ``sensor_msgs/JointState`` with rmw_zenoh's attachment at
``rate_hz``, and moves its joints at ``velocity_rad_s`` towards the last
``trajectory_msgs/JointTrajectory`` point it got. A joint in ``obstacle_rad`` stops there with
its effort at ``effort_nm`` (a finger on an object). Keys and tokens are spelled out here from
rmw_zenoh's documented format, not built with the project's code."""

from __future__ import annotations

import os
import struct
import threading
import time

import numpy as np
import zenoh
from rosbags.typesys import Stores, get_typestore

JOINT_STATE_HASH = "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e"
STORE = get_typestore(Stores.ROS2_JAZZY)
TRAJECTORY = "trajectory_msgs/msg/JointTrajectory"


class FakeRos2Robot:
    def __init__(
        self,
        session: zenoh.Session,
        joints: list[str],
        *,
        trajectory_topic: str = "joint_trajectory_controller/joint_trajectory",
        obstacle_rad: dict[str, float] | None = None,
        effort_nm: float = 10.0,
        rate_hz: float = 50.0,
        velocity_rad_s: float = 1.0,
    ) -> None:
        self.session, self.joints = session, list(joints)
        self.obstacle = dict(obstacle_rad or {})
        self.effort_nm, self.period_s, self.velocity = effort_nm, 1.0 / rate_hz, velocity_rad_s
        self.position = np.zeros(len(joints))
        self.goal = np.zeros(len(joints))
        self.trajectories: list = []
        self.attachments: list[bytes] = []
        self.lock = threading.Lock()
        zid = str(session.info.zid())
        traj_hash = STORE.hash_rihs01(TRAJECTORY)
        traj_type = "trajectory_msgs::msg::dds_::JointTrajectory_"
        head = f"@ros2_lv/0/{zid}/0"
        qos = "::,10:,:,:,,"
        self.tokens = [
            session.liveliness().declare_token(f"{head}/0/NN/%/%/fake_robot"),
            session.liveliness().declare_token(
                f"{head}/1/MP/%/%/fake_robot/%joint_states/"
                f"sensor_msgs::msg::dds_::JointState_/{JOINT_STATE_HASH}/{qos}"
            ),
            session.liveliness().declare_token(
                f"{head}/2/MS/%/%/fake_robot/%{trajectory_topic.replace('/', '%')}/"
                f"{traj_type}/{traj_hash}/{qos}"
            ),
        ]
        self.pub = session.declare_publisher(
            f"0/joint_states/sensor_msgs::msg::dds_::JointState_/{JOINT_STATE_HASH}"
        )
        self.sub = session.declare_subscriber(
            f"0/{trajectory_topic}/{traj_type}/{traj_hash}", self._on_trajectory
        )
        self.gid = os.urandom(16)
        self.seq = 0
        self.stopping = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _on_trajectory(self, sample: zenoh.Sample) -> None:
        msg = STORE.deserialize_cdr(sample.payload.to_bytes(), TRAJECTORY)
        with self.lock:
            self.trajectories.append(msg)
            if sample.attachment is not None:
                self.attachments.append(sample.attachment.to_bytes())
            index = {n: i for i, n in enumerate(self.joints)}
            for name, q in zip(msg.joint_names, msg.points[-1].positions, strict=True):
                self.goal[index[name]] = q

    def _run(self) -> None:
        t = STORE.types
        while not self.stopping.wait(self.period_s):
            with self.lock:
                effort = np.zeros(len(self.joints))
                step = self.velocity * self.period_s
                before = self.position.copy()
                for i, name in enumerate(self.joints):
                    goal = self.goal[i]
                    stop = self.obstacle.get(name)
                    if stop is not None and abs(goal) > abs(stop) and goal * stop > 0:
                        goal = stop
                        if abs(self.position[i] - stop) < 1e-6:
                            effort[i] = self.effort_nm * np.sign(stop)
                    self.position[i] += np.clip(goal - self.position[i], -step, step)
                velocity = (self.position - before) / self.period_s
                now = time.time_ns()
                msg = t["sensor_msgs/msg/JointState"](
                    header=t["std_msgs/msg/Header"](
                        stamp=t["builtin_interfaces/msg/Time"](
                            sec=now // 1_000_000_000, nanosec=now % 1_000_000_000
                        ),
                        frame_id="",
                    ),
                    name=list(self.joints),
                    position=self.position.copy(),
                    velocity=velocity,
                    effort=effort,
                )
            self.seq += 1
            attachment = struct.pack("<qqB16s", self.seq, now, 16, self.gid)
            self.pub.put(bytes(STORE.serialize_cdr(msg, msg.__msgtype__)), attachment=attachment)

    def close(self) -> None:
        self.stopping.set()
        self.thread.join(2)
        for entity in (self.sub, self.pub, *self.tokens):
            entity.undeclare()
