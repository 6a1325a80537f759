"""An imitation of a Rethink Sawyer as zenoh-bridge-ros1 shows it on zenoh: Intera's ROS 1
topics under the bridge's keys, ROS 1 serialised (rosbags, Intera's message files). It
publishes ``/robot/joint_states`` and the limb's ``endpoint_state`` at 100 Hz and
``/robot/state`` at 20 Hz; it follows ``joint_command`` in position mode at the URDF's joint
velocity limits while enabled and not e-stopped, and holds when commands stop for its command
timeout (``joint_command_timeout``, Intera's default 0.2 s); ``/robot/set_super_enable`` enables
and disables it. Test controls: ``estop()``, ``release()``, ``enable()``, ``cut()`` and
``restore()`` (the bridge's link to the robot)."""

from __future__ import annotations

import threading
import time

import numpy as np
import pybullet as pb
import zenoh
from pybullet_utils.bullet_client import BulletClient

from services.robot_bridge.ros1 import wire
from services.robot_bridge.sawyer.kinematics import JOINTS, NEUTRAL_RAD, SAWYER_URDF

RATE_HZ = 100.0
STATE_EVERY = 5  # /robot/state at 20 Hz
LIMB = "/robot/limb/right/"
SETTLE_S = 0.05  # first-order approach to a target, under the velocity limits


class FakeSawyer:
    def __init__(self, session: zenoh.Session, enabled: bool = True) -> None:
        self.session = session
        self.p = BulletClient(connection_mode=pb.DIRECT)
        self.body = self.p.loadURDF(str(SAWYER_URDF), useFixedBase=True)
        index = {self.p.getJointInfo(self.body, j)[1].decode(): j
                 for j in range(self.p.getNumJoints(self.body))}  # fmt: skip
        self.joints = [index[n] for n in JOINTS]
        self.endpoint_link = index["right_hand"]
        info = [self.p.getJointInfo(self.body, j) for j in self.joints]
        self.lower = np.array([i[8] for i in info])
        self.upper = np.array([i[9] for i in info])
        self.vmax = np.array([i[11] for i in info])
        self.q = np.array(NEUTRAL_RAD)
        self.v = np.zeros(7)
        self.target = self.q.copy()
        self.lock = threading.Lock()
        self.enabled, self.stopped = enabled, False
        self.linked = True
        self.timeout_s = 0.2
        self.last_command_s = -np.inf
        self.commands: list[tuple[float, np.ndarray]] = []  # (monotonic s, positions) accepted
        self.refused = 0  # commands while disabled or stopped
        self.timeouts_set: list[float] = []
        pubs = {
            "joints": ("/robot/joint_states", wire.JOINT_STATE),
            "endpoint": (LIMB + "endpoint_state", wire.ENDPOINT_STATE),
            "state": ("/robot/state", wire.ROBOT_STATE),
        }
        self.pubs = {k: session.declare_publisher(wire.data_key(t, m)) for k, (t, m) in
                     pubs.items()}  # fmt: skip
        subs = (
            (LIMB + "joint_command", wire.JOINT_COMMAND, self._on_command),
            (LIMB + "joint_command_timeout", wire.FLOAT64, self._on_timeout),
            ("/robot/set_super_enable", wire.BOOL, self._on_enable),
        )
        self.subs = [session.declare_subscriber(wire.data_key(t, m), self._decoded(m, f))
                     for t, m, f in subs]  # fmt: skip
        self.stopping = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _decoded(self, msgtype: str, handler):
        def on_sample(sample: zenoh.Sample) -> None:
            if self.linked:
                handler(wire.decode(sample.payload.to_bytes(), msgtype))

        return on_sample

    def _on_command(self, msg) -> None:
        with self.lock:
            if not self.enabled or self.stopped or msg.mode != wire.POSITION_MODE:
                self.refused += 1
                return
            by_name = dict(zip(msg.names, msg.position, strict=True))
            q = np.array([by_name[n] for n in JOINTS])
            self.target = np.clip(q, self.lower, self.upper)
            self.last_command_s = time.monotonic()
            self.commands.append((self.last_command_s, q))

    def _on_timeout(self, msg) -> None:
        with self.lock:
            self.timeout_s = float(msg.data)
            self.timeouts_set.append(self.timeout_s)

    def _on_enable(self, msg) -> None:
        with self.lock:
            self.enabled = bool(msg.data) and not self.stopped

    def estop(self) -> None:
        """The red button: the robot stops and disables itself."""
        with self.lock:
            self.stopped, self.enabled = True, False

    def release(self) -> None:
        """The button released: still disabled until enabled again."""
        with self.lock:
            self.stopped = False

    def enable(self) -> None:
        with self.lock:
            self.enabled = not self.stopped

    def cut(self) -> None:
        """The link to the robot is gone: nothing comes from it, nothing reaches it."""
        self.linked = False

    def restore(self) -> None:
        self.linked = True

    def moving(self) -> bool:
        with self.lock:
            return bool(np.any(np.abs(self.v) > 1e-3))

    def _step(self, dt: float) -> None:
        with self.lock:
            active = (self.enabled and not self.stopped
                      and time.monotonic() - self.last_command_s <= self.timeout_s)  # fmt: skip
            if active:
                self.v = np.clip((self.target - self.q) / SETTLE_S, -self.vmax, self.vmax)
            else:
                self.v = np.zeros(7)
                self.target = self.q.copy()
            self.q = np.clip(self.q + self.v * dt, self.lower, self.upper)

    def _publish(self, tick: int) -> None:
        now = time.time_ns()
        with self.lock:
            q, v = self.q.copy(), self.v.copy()
            enabled, stopped = self.enabled, self.stopped
        names = ["head_pan", *JOINTS]
        js = wire.joint_state(names, [0.0, *q], [0.0, *v], [0.0] * 8, stamp_ns=now)
        self.pubs["joints"].put(wire.encode(js))
        for j, value in zip(self.joints, q, strict=True):
            self.p.resetJointState(self.body, j, float(value))
        s = self.p.getLinkState(self.body, self.endpoint_link, computeForwardKinematics=True)
        ep = wire.endpoint_state(list(s[4]), list(s[5]), stamp_ns=now)
        self.pubs["endpoint"].put(wire.encode(ep))
        if tick % STATE_EVERY == 0:
            state = wire.robot_state(enabled=enabled, stopped=stopped,
                                     estop_source=1 if stopped else 0)  # fmt: skip
            self.pubs["state"].put(wire.encode(state))

    def _run(self) -> None:
        period, tick = 1.0 / RATE_HZ, 0
        next_s = time.monotonic()
        while not self.stopping.is_set():
            self._step(period)
            if self.linked:
                self._publish(tick)
            tick += 1
            next_s += period
            self.stopping.wait(max(0.0, next_s - time.monotonic()))

    def close(self) -> None:
        self.stopping.set()
        self.thread.join(5)
        for s in self.subs:
            s.undeclare()
        for p in self.pubs.values():
            p.undeclare()
        self.p.disconnect()
