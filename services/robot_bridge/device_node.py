"""The robot bridge's node for a real robot (:class:`~services.robot_bridge.device.HandDevice`):
hand commands in, the robot driven at the control rate, its joint state out; a deadman that
stops the robot when commands stop; reconnecting when the link drops. Works on any
:class:`~common.runtime.ServiceRuntime`.

Faults by kind are counted as ``device_errors_<kind>`` (crc, garbage, timeout, firmware,
status) in the status's counters. What its ``info.robot`` says: ``connecting``, ``moving``,
``holding: no commands`` (no command for ``command_timeout_s``; motion resumes with the next
command), ``holding: link lost, reconnecting``, ``holding: <why the robot stopped>`` (an e-stop,
not enabled; retried until it is ready), ``idle: waiting for commands``, ``refused``;
``info.last_fault`` the last lost link or stop, naming the device of a rig (``arm: ...``). With
an arm the state also carries the wrist pose."""

from __future__ import annotations

import contextlib
import logging
from dataclasses import dataclass

from common.messages import HandCommand, RobotState
from common.runtime import Rejected, ServiceRuntime
from services.robot_bridge.device import (
    DeviceFault,
    DeviceRefused,
    DeviceState,
    DeviceStopped,
    HandDevice,
    LinkLost,
)

log = logging.getLogger("robot_bridge")


@dataclass(frozen=True)
class DeviceSettings:
    """Rates in Hz, times in s."""

    control_rate_hz: float = 25.0
    state_rate_hz: float = 25.0
    command_timeout_s: float = 0.2  # the deadman: hold when no command came for this long
    reconnect_period_s: float = 1.0
    faults_to_reconnect: int = 5  # this many failed exchanges in a row: reopen the link
    keep_powered: bool = False  # on exit, leave the motors powered


class DeviceBridgeNode:
    def __init__(self, rt: ServiceRuntime, device: HandDevice, settings: DeviceSettings) -> None:
        self.rt, self.device, self.settings = rt, device, settings
        self.out = rt.publisher(rt.keys.state, RobotState)
        self.connected = False
        self.next_connect_s = rt.clock.monotonic()
        self.pending: HandCommand | None = None
        self.pending_at_s = 0.0
        self.last: HandCommand | None = None
        self.last_command_s: float | None = None
        self.holding = True
        self.faults_in_row = 0
        self.seq = 0
        self.state_every = max(1, round(settings.control_rate_hz / settings.state_rate_hz))
        self.ticks = 0
        self.hop = rt.recorder("mapper_to_bridge")
        self.end_to_end = rt.recorder("source_to_applied")
        rt.counters.update(
            applied=0, deadman_stops=0, link_losses=0, robot_stops=0, protocol_errors=0
        )
        self._say("connecting")
        rt.subscribe(rt.keys.command, HandCommand, self.on_command, self.check_command)

    def _say(self, what: str) -> None:
        if self.rt.info.get("robot") != what:
            log.info("robot: %s", what)
        self.rt.info["robot"] = what
        self._count_errors()

    def _count_errors(self) -> None:
        for kind, n in self.device.errors.items():
            self.rt.counters[f"device_errors_{kind}"] = n

    def check_command(self, msg: HandCommand) -> None:
        """Refuse a command for joints the robot lacks (Rejected); reads only the message."""
        unknown = set(msg.joint_names) - set(self.device.joint_names)
        if unknown:
            raise Rejected(f"command for hand {msg.hand!r} names joints {sorted(unknown)} "
                           f"this robot lacks")  # fmt: skip

    def on_command(self, msg: HandCommand) -> None:
        self.hop.add_ns(self.rt.clock.time_ns() - msg.published_ns)
        if self.pending is not None:
            self.rt.counters["superseded"] += 1
        self.pending, self.pending_at_s = msg, self.rt.clock.monotonic()

    def tick(self) -> None:
        now = self.rt.clock.monotonic()
        if not self.connected:
            if now >= self.next_connect_s:
                self._connect(now)
            return
        try:
            self._drive(now)
            self.ticks += 1
            if self.ticks % self.state_every == 0:
                self.publish(self.device.read_state())
            self.faults_in_row = 0
        except DeviceFault as exc:
            self.rt.counters["protocol_errors"] += 1
            self.faults_in_row += 1
            self._count_errors()
            if self.faults_in_row >= self.settings.faults_to_reconnect:
                self._lost(f"{self.faults_in_row} failed exchanges in a row ({exc})")
        except LinkLost as exc:
            self._lost(str(exc), stopped=isinstance(exc, DeviceStopped))

    def _connect(self, now: float) -> None:
        try:
            self.device.connect()
        except DeviceRefused as exc:
            self._say("refused")
            self.rt.fail(str(exc))
            return
        except (LinkLost, DeviceFault) as exc:
            self.rt.counters["connect_failures"] += 1
            self.next_connect_s = now + self.settings.reconnect_period_s
            self.rt.info["last_fault"] = str(exc)
            if isinstance(exc, DeviceStopped):
                what = f"holding: {exc}"
            else:
                what = "connecting" if self.last is None else "holding: link lost, reconnecting"
            self._say(what)
            log.warning("cannot reach the robot (%s); retrying in %.1f s", exc,
                        self.settings.reconnect_period_s)  # fmt: skip
            return
        self.connected, self.holding, self.faults_in_row = True, True, 0
        self.rt.info.update(self.device.info)
        self._say("idle: waiting for commands")

    def _lost(self, why: str, stopped: bool = False) -> None:
        """The link broke or the robot stopped itself (``stopped``): the robot holds by itself
        (no new targets reach it); try to stop it, then reconnect. Commands received meanwhile
        are dropped unless fresh on reconnect."""
        log.error("robot %s: %s", "stopped" if stopped else "link lost", why)
        self.rt.counters["robot_stops" if stopped else "link_losses"] += 1
        self.rt.info["last_fault"] = why
        with contextlib.suppress(LinkLost, DeviceFault):
            self.device.hold()
        self.device.close(power_off=False)
        self.connected = False
        self.next_connect_s = self.rt.clock.monotonic() + self.settings.reconnect_period_s
        self._say(f"holding: {why}" if stopped else "holding: link lost, reconnecting")

    def _drive(self, now: float) -> None:
        cmd, self.pending = self.pending, None
        if cmd is not None and now - self.pending_at_s <= self.settings.command_timeout_s:
            self.device.command(
                dict(zip(cmd.joint_names, cmd.positions_rad, strict=True)),
                cmd.arm_position_m,
                cmd.arm_orientation_xyzw,
            )
            self.last, self.last_command_s, self.holding = cmd, now, False
            self.rt.counters["applied"] += 1
            self.end_to_end.add_ns(self.rt.clock.time_ns() - cmd.source_stamp_ns)
            self._say("moving")
            return
        stale = self.last_command_s is None or now - self.last_command_s > (
            self.settings.command_timeout_s
        )
        if not self.holding and stale:
            self.device.hold()
            self.holding = True
            self.rt.counters["deadman_stops"] += 1
            self._say("holding: no commands")

    def publish(self, state: DeviceState) -> None:
        self.rt.info.update(self.device.info)
        now = self.rt.clock.time_ns()
        self.out.put(
            RobotState(
                seq=self.seq,
                stamp_ns=now,
                joint_names=list(self.device.joint_names),
                positions_rad=state.positions_rad.tolist(),
                velocities_rad_s=state.velocities_rad_s.tolist(),
                efforts_nm=state.efforts_nm.tolist(),
                finger_names=list(self.device.fingers),
                stalled=[state.stalled.get(f, False) for f in self.device.fingers],
                wrist_position_m=state.wrist_position_m,
                wrist_orientation_xyzw=state.wrist_orientation_xyzw,
                commands_applied=self.rt.counters["applied"],
                last_command_seq=self.last.seq if self.last else None,
                last_command_source_stamp_ns=self.last.source_stamp_ns if self.last else None,
                published_ns=self.rt.clock.time_ns(),
            )
        )
        self.seq += 1

    def start(self) -> None:
        self.rt.every(1.0 / self.settings.control_rate_hz, self.tick)

    def close(self) -> None:
        """On exit: stop the robot; power off unless ``keep_powered``."""
        self.device.close(power_off=not self.settings.keep_powered)
        self.connected = False
