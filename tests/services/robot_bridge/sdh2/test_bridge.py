"""The bridge driving an SDH2 over a real pty and a real TCP socket, the hand played by the
byte-level fake firmware: handshake, commands, stalls, faults, link cuts, the deadman, exit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from common.hand_model import load_hand
from common.messages import HandCommand, RobotState
from fakes.sdh2_firmware import FakeFirmware
from fakes.sdh2_server import PtyServer, TcpServer
from services.robot_bridge.device_node import DeviceBridgeNode, DeviceSettings
from services.robot_bridge.sdh2.device import Sdh2Device
from services.robot_bridge.sim.sdh_hand import SDH
from tests.conftest import wait_for
from tests.memory import KEYS, Rig

AXES = SDH.firmware_axes["sdh2"]
PERIOD_S = 0.04  # 25 Hz


def command(seq: int, targets_deg: dict[str, float]) -> HandCommand:
    q = dict(zip(SDH.joint_names, np.degrees(SDH.origin_rad), strict=True))
    q.update(targets_deg)
    return HandCommand(
        seq=seq,
        hand="schunk_sdh",
        joint_names=list(q),
        positions_rad=[math.radians(v) for v in q.values()],
        source_seq=seq,
        source_stamp_ns=0,
        subspace_published_ns=0,
        published_ns=0,
    )


class Bench:
    """A fake SDH2 behind a server, and a bridge on an in-memory rig driving it."""

    def __init__(self, transport: str, fw: FakeFirmware | None = None, **settings) -> None:
        self.fw = fw or FakeFirmware(crc=transport == "pty")
        self.server = (PtyServer if transport == "pty" else TcpServer)(self.fw)
        self.rig = Rig()
        self.rt = self.rig.runtime("robot_bridge")
        self.device = Sdh2Device(self.server.url, SDH, max_velocity_rad_s=1.0, reply_timeout_s=0.2)
        options = {"reconnect_period_s": 0.2, **settings}
        self.node = DeviceBridgeNode(self.rt, self.device, DeviceSettings(**options))
        self.node.start()
        self.states = self.rig.tap(KEYS.state)
        self.seq = 0

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self.rig.advance(PERIOD_S, PERIOD_S)

    def until(self, predicate, what: str, timeout: float = 20.0):
        def check():
            self.step()
            return predicate()

        return wait_for(check, timeout, lambda: self.explain(what))

    def drive(self, targets_deg: dict[str, float], predicate, what: str, timeout: float = 20.0):
        """Command ``targets_deg`` every control period (as a running pipeline does) until
        ``predicate()``."""

        def check():
            self.send(targets_deg)
            self.step()
            return predicate()

        return wait_for(check, timeout, lambda: self.explain(what))

    def explain(self, what: str) -> str:
        """``what`` and the bridge's and the fake hand's state, for a failure message."""
        position = [round(v, 2) for v in self.fw.position]
        target = [round(v, 2) for v in self.fw.target]
        return (f"{what}; robot {self.robot!r}, counters {dict(self.rt.counters)}, "
                f"hand at {position}, target {target}")  # fmt: skip

    def send(self, targets_deg: dict[str, float]) -> None:
        self.rig.put(KEYS.command, command(self.seq, targets_deg))
        self.seq += 1
        self.rig.settle()

    @property
    def robot(self) -> str:
        return self.rt.info.get("robot", "")

    def last_state(self) -> RobotState:
        return self.states.of(RobotState)[-1]

    def close(self) -> None:
        self.rt.close()
        self.server.close()


@pytest.fixture(params=["pty", "tcp"])
def bench(request):
    b = Bench(request.param)
    yield b
    b.close()


def test_handshake_reads_the_hand_and_powers_it(bench):
    bench.until(lambda: bench.robot == "idle: waiting for commands", "the handshake")
    log = bench.fw.log
    for cmd in ("ver", "p_min", "p_max", "vlim", "alim", "con", "V=", "ILIM", "POWER=", "POS",
                "temp"):  # fmt: skip
        assert cmd in log, (cmd, log)
    assert log.index("ver") < log.index("vlim") < log.index("POWER=")
    assert bench.rt.info["firmware"] == "0.0.3.3"
    assert bench.rt.info["motor_temperature_max_c"] == 38.5
    # the velocity limit: 1 rad/s = 57.3 deg/s, capped by the firmware's 81..140 deg/s
    assert bench.fw.v_deg_s == pytest.approx([math.degrees(1.0)] * 7, abs=1e-3)
    assert bench.fw.powered == [1.0] * 7
    state = bench.until(lambda: bench.states.of(RobotState), "a state")[-1]
    assert state.joint_names == list(SDH.joint_names)


def test_commands_map_axes_by_name_in_degrees_and_clip(bench):
    bench.until(lambda: bench.robot.startswith("idle"), "the handshake")
    bench.send({"knuckle": 20.0, "thumb_prox": -30.0, "f2_dist": 200.0})  # beyond the limit
    bench.until(lambda: "m" in bench.fw.log, "a move")
    target = dict(zip(AXES, bench.fw.target, strict=True))
    # each step is bounded by what the axes cover within the deadman time (57 deg/s * 0.2 s)
    assert target["knuckle"] == pytest.approx(11.46, abs=0.05)
    assert target["thumb_prox"] == pytest.approx(-11.46, abs=0.05)
    assert target["f2_dist"] == pytest.approx(11.46, abs=0.05)
    deg = lambda: dict(zip(AXES, bench.fw.position, strict=True))  # noqa: E731
    bench.drive(  # the targets close in on the command
        {"knuckle": 20.0, "thumb_prox": -30.0, "f2_dist": 200.0},
        lambda: deg()["f2_dist"] >= 89.99 and deg()["thumb_prox"] < -29.99,
        "the thumb at -30 deg, f2_dist at its limit",
    )
    assert deg()["knuckle"] == pytest.approx(20.0, abs=0.1)
    assert deg()["f2_dist"] == pytest.approx(90.0, abs=0.1)  # the model's and firmware's limit
    state = bench.until(
        lambda: [s for s in bench.states.of(RobotState) if s.commands_applied > 3], "a state"
    )[-1]
    got = dict(zip(state.joint_names, state.positions_rad, strict=True))
    assert got["thumb_prox"] == pytest.approx(math.radians(-30.0), abs=0.01)


def test_a_target_a_hair_from_the_last_one_sent_is_still_sent(bench):
    """A step that ends a few hundredths of a degree short of the command is followed by the
    rest of the way, not taken for the same target."""
    bench.until(lambda: bench.robot.startswith("idle"), "the handshake")
    f2 = AXES.index("f2_dist")
    bench.drive({"f2_dist": 40.0}, lambda: bench.fw.position[f2] > 39.99, "f2_dist at 40 deg")
    bench.drive({"f2_dist": 40.03}, lambda: bench.fw.target[f2] > 40.029, "a target of 40.03")


def test_a_finger_on_the_object_reports_stalled():
    fw = FakeFirmware(crc=True, obstacle_deg={AXES.index("f1_prox"): -25.0})
    bench = Bench("pty", fw)
    try:
        bench.until(lambda: bench.robot.startswith("idle"), "the handshake")

        def stalled():
            s = bench.states.of(RobotState)
            return s and s[-1].stalled[s[-1].finger_names.index("f1")]

        bench.drive({"f1_prox": -60.0, "thumb_prox": -60.0}, stalled, "f1 to stall")
        state = bench.last_state()
        got = dict(zip(state.joint_names, state.positions_rad, strict=True))
        assert got["f1_prox"] == pytest.approx(math.radians(-25.0), abs=0.01)
        assert not state.stalled[state.finger_names.index("f2")]
        assert bench.rt.info["axis_state"].split(",")[AXES.index("f1_prox")] in ("4", "5")
    finally:
        bench.close()


def test_corrupted_bytes_are_counted_and_the_bridge_carries_on():
    bench = Bench("pty")
    try:
        bench.until(lambda: bench.robot.startswith("idle"), "the handshake")
        n = len(bench.states.of(RobotState))
        bench.fw.corrupt_next = 2
        bench.fw.garbage_before_next = b"\xfe\x01garbage"
        bench.until(lambda: bench.rt.counters["protocol_errors"] >= 2, "the errors counted")
        bench.until(lambda: len(bench.states.of(RobotState)) > n + 3, "states again")
        c = bench.rt.counters
        assert c["device_errors_crc"] + c["device_errors_garbage"] >= 2, c
        assert bench.rt.counters["link_losses"] == 0
        bench.fw.mute_next = 1  # a reply that never comes: a timeout
        bench.until(lambda: bench.rt.counters["device_errors_timeout"], "a timeout counted")
        bench.drive({"knuckle": 5.0}, lambda: bench.fw.position[0] > 4.9, "the hand to move")
    finally:
        bench.close()


def test_a_firmware_error_is_counted():
    bench = Bench("tcp")
    try:
        bench.until(lambda: bench.robot.startswith("idle"), "the handshake")
        bench.fw.powered = [0.0] * 7  # the firmware refuses m when unpowered: E2
        bench.send({"knuckle": 5.0})
        bench.until(lambda: bench.rt.counters["device_errors_firmware"], "E2 counted")
    finally:
        bench.close()


@pytest.mark.parametrize("transport", ["pty", "tcp"])
def test_a_cut_link_holds_and_reconnects_without_a_restart(transport):
    bench = Bench(transport)
    try:
        bench.until(lambda: bench.robot.startswith("idle"), "the handshake")
        bench.drive({"knuckle": 40.0}, lambda: bench.fw.position[0] > 3.0, "the hand to move")
        bench.server.unplug()  # mid-grasp
        bench.until(lambda: bench.robot == "holding: link lost, reconnecting", "the loss")
        # bounded: the last target is at most one deadman period of motion ahead
        assert max(bench.fw.target[0], bench.fw.position[0]) < 40.0
        assert bench.rt.counters["link_losses"] == 1
        n = len(bench.states.of(RobotState))
        bench.server.plug()
        bench.until(lambda: bench.robot.startswith("idle"), "the reconnect")
        assert bench.rt.counters["connect_failures"] >= 0
        bench.until(lambda: len(bench.states.of(RobotState)) > n, "states again")
        bench.drive({"knuckle": 40.0}, lambda: bench.fw.position[0] > 39.99, "fresh commands")
    finally:
        bench.close()


def test_no_commands_for_the_timeout_stops_the_hand_and_fresh_ones_resume(bench):
    bench.until(lambda: bench.robot.startswith("idle"), "the handshake")
    bench.send({"knuckle": 60.0})
    bench.step()
    assert bench.robot == "moving"
    stops = bench.fw.log.count("stop")
    bench.step(round(0.2 / PERIOD_S) + 1)  # 0.2 s of bridge time without a command
    assert bench.robot == "holding: no commands"
    assert bench.fw.log.count("stop") == stops + 1
    assert bench.fw.goal == bench.fw.position  # stopped where it was
    assert bench.rt.counters["deadman_stops"] == 1
    moves = bench.fw.log.count("m")
    bench.send({"knuckle": 60.0})
    bench.step()
    assert bench.robot == "moving" and bench.fw.log.count("m") == moves + 1


def test_a_hand_whose_limits_disagree_with_the_model_is_never_moved():
    fw = FakeFirmware(crc=False, max_deg=(90.0, 5.0, 90.0, 90.0, 90.0, 90.0, 90.0))
    bench = Bench("tcp", fw)
    try:
        bench.until(lambda: bench.rt.stopped, "the refusal")
        assert bench.rt.exit_code == 1
        assert "f1_prox" in bench.rt.info["failed"] and "disagrees" in bench.rt.info["failed"]
        assert "POWER=" not in fw.log and "m" not in fw.log
    finally:
        bench.close()


def test_exit_stops_and_powers_off_unless_kept_powered():
    for keep, powered in ((False, [0.0] * 7), (True, [1.0] * 7)):
        bench = Bench("tcp", keep_powered=keep)
        bench.until(lambda b=bench: b.robot.startswith("idle"), "the handshake")
        bench.rt.at_close(bench.node.close)
        bench.rt.close()
        assert "stop" in bench.fw.log
        assert bench.fw.powered == powered
        bench.server.close()


def test_the_model_names_every_firmware_axis():
    hand = load_hand("schunk_sdh")
    assert sorted(hand.firmware_axes["sdh2"]) == sorted(hand.joint_names)
    assert hand.firmware_axes["sdh2"][0] == "knuckle"
