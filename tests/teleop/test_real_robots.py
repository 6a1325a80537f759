"""The whole pipeline, one process per service under `teleop launch`, driving real-robot
backends: an SDH2 (the byte-level fake firmware on a TCP port) and a ROS 2 robot (a zenoh
session that behaves as an rmw_zenoh node). The operator closes the hand onto an object."""

from __future__ import annotations

import socket
import struct
import subprocess
import threading
from pathlib import Path

import pytest
import zenoh

from common.codec import decode_any
from common.messages import RobotState, Status
from common.session import client_config
from fakes.ros2_robot import STORE, FakeRos2Robot
from fakes.sdh2_firmware import FakeFirmware
from fakes.sdh2_server import TcpServer
from services.robot_bridge.sim.sdh_hand import SDH
from tests.conftest import free_port, teleop, wait_for

pytestmark = [pytest.mark.realtime, pytest.mark.slow]
AXES = SDH.firmware_axes["sdh2"]
DISTAL = ("f1_dist", "thumb_dist", "f2_dist")


def spec(port: int, bridge_args: list[str], scenario: str = "close") -> str:
    quoted = ", ".join(f'"{a}"' for a in bridge_args)
    return f"""
rig = "rig0"
connect = ["tcp/127.0.0.1:{port}"]
[hosts.local]
[[hosts.local.services]]
service = "router"
listen = ["tcp/127.0.0.1:{port}"]
[[hosts.local.services]]
service = "robot_bridge"
args = [{quoted}]
[[hosts.local.services]]
service = "mapper"
args = ["--hand", "schunk_sdh"]
[[hosts.local.services]]
service = "decoder"
args = ["--method", "glove"]
[[hosts.local.services]]
service = "emg_source"
restart = "never"
args = ["--scenario", "{scenario}", "--after", "robot_bridge,mapper,decoder"]
"""


class Pipeline:
    """`teleop launch` of the spec, and a session watching the rig."""

    def __init__(self, tmp_path: Path, bridge_args: list[str], scenario: str = "close") -> None:
        self.port = free_port()
        self.endpoint = f"tcp/127.0.0.1:{self.port}"
        path = tmp_path / "spec.toml"
        path.write_text(spec(self.port, bridge_args, scenario))
        self.proc = subprocess.Popen(
            teleop("launch", str(path)), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
        )
        self.lines: list[str] = []
        threading.Thread(target=lambda: self.lines.extend(self.proc.stdout), daemon=True).start()
        wait_for(self._router_up, 60, "the router")
        self.session = zenoh.open(client_config([self.endpoint]))
        self.states: list[RobotState] = []
        self.status: dict[str, Status] = {}
        self.subs = [
            self.session.declare_subscriber("teleop/rig0/state", self._on_state),
            self.session.declare_subscriber("teleop/rig0/status/*", self._on_status),
        ]

    def _router_up(self) -> bool:
        with socket.socket() as s:
            return s.connect_ex(("127.0.0.1", self.port)) == 0

    def _on_state(self, sample: zenoh.Sample) -> None:
        self.states.append(decode_any(sample.payload.to_bytes(), str(sample.encoding)))

    def _on_status(self, sample: zenoh.Sample) -> None:
        msg = decode_any(sample.payload.to_bytes(), str(sample.encoding))
        self.status[msg.service] = msg

    def bridge_info(self) -> dict:
        status = self.status.get("robot_bridge")
        return status.info if status else {}

    def close(self) -> str:
        for sub in self.subs:
            sub.undeclare()
        self.session.close()
        self.proc.terminate()
        self.proc.wait(60)
        return "".join(self.lines)


def stalled(states: list[RobotState], finger: str) -> bool:
    return bool(states) and states[-1].stalled[states[-1].finger_names.index(finger)]


def test_the_pipeline_closes_a_real_sdh2_on_an_object(tmp_path):
    obstacle = {AXES.index(j): 40.0 for j in DISTAL}
    fw = FakeFirmware(crc=False, obstacle_deg=obstacle)
    server = TcpServer(fw)
    pipeline = Pipeline(tmp_path, ["--backend", "sdh2", "--device", server.url])
    try:
        wait_for(lambda: stalled(pipeline.states, "f1"), 90, "f1 stalled on the object")
        state = pipeline.states[-1]
        got = dict(zip(state.joint_names, state.positions_rad, strict=True))
        assert got["f1_dist"] == pytest.approx(0.698, abs=0.02)  # blocked at 40 deg
        assert state.commands_applied > 10
        assert "m" in fw.log and "POWER=" in fw.log
        # the scenario ends; no more commands: the deadman holds the hand where it is
        wait_for(lambda: pipeline.bridge_info().get("robot") == "holding: no commands", 60,
                 "the deadman")  # fmt: skip
        assert pipeline.status["robot_bridge"].counters["deadman_stops"] >= 1
    finally:
        out = pipeline.close()
        server.close()
    assert fw.powered == [0.0] * 7, out  # powered off when the bridge stopped


def test_the_pipeline_drives_a_ros2_robot_over_zenoh(tmp_path):
    theirs = [SDH.ros_joint_names[n] for n in SDH.joint_names]
    pipeline = Pipeline(tmp_path, ["--backend", "ros2", "--ros2-mirror"])
    robot = None
    try:
        obstacle = {SDH.ros_joint_names[j]: 0.7 for j in DISTAL}
        robot = FakeRos2Robot(pipeline.session, theirs, obstacle_rad=obstacle, effort_nm=10.0)
        mirrored: list = []
        mirror_key = (
            "0/teleop/rig0/joint_states/sensor_msgs::msg::dds_::JointState_/"
            "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e"
        )
        sub = pipeline.session.declare_subscriber(
            mirror_key,
            lambda s: mirrored.append(
                STORE.deserialize_cdr(s.payload.to_bytes(), "sensor_msgs/msg/JointState")
            ),
        )
        wait_for(lambda: stalled(pipeline.states, "f1"), 90, "f1 stalled on the object")
        state = pipeline.states[-1]
        got = dict(zip(state.joint_names, state.positions_rad, strict=True))
        assert got["f1_dist"] == pytest.approx(0.7, abs=0.02)
        # what the robot received: trajectories with its own joint names and rmw attachments
        traj = robot.trajectories[-1]
        assert list(traj.joint_names) == theirs and len(traj.points) == 1
        seq, stamp_ns, gid_bytes, _ = struct.unpack("<qqB16s", robot.attachments[-1])
        assert seq >= 1 and stamp_ns > 0 and gid_bytes == 16
        # our node is visible in the ROS 2 graph
        tokens = [str(r.ok.key_expr) for r in pipeline.session.liveliness().get("@ros2_lv/0/**")]
        ours = [t for t in tokens if "/teleop_robot_bridge" in t]
        assert any("/NN/" in t for t in ours), tokens
        assert any("/MP/" in t and "joint_trajectory" in t for t in ours), ours
        assert any("/MS/" in t and "%joint_states" in t for t in ours), ours
        # the mirror: our state as JointState with the robot's names
        wait_for(lambda: mirrored, 30, "the mirrored joint states")
        assert list(mirrored[-1].name) == theirs
        sub.undeclare()
    finally:
        if robot is not None:
            robot.close()
        pipeline.close()
