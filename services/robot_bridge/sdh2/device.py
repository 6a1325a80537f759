"""A real Schunk SDH2 as a :class:`~services.robot_bridge.device.HandDevice`: joint targets in
radians by our joint names become the firmware's 7 axes in degrees (the axis order is the hand
model's ``firmware_axes.sdh2``), clipped to the firmware's and the model's limits, moved in pose
mode (``p`` then ``m``) at no more than ``max_velocity_rad_s``; its actual positions,
velocities and axis states come back as joint state with per-finger stalls.

A target is never further from where an axis is than it moves in ``lead_s``: the firmware has
no watchdog, so a hand whose link is cut goes on to its last target; this bounds how far."""

from __future__ import annotations

import logging
import math
import time
from collections import Counter
from collections.abc import Callable
from typing import TypeVar

import numpy as np

from common.hand_model import HandModel
from services.robot_bridge.device import DeviceFault, DeviceRefused, DeviceState, LinkLost
from services.robot_bridge.sdh2.client import FirmwareInfo, ProtocolError, Sdh2Client
from services.robot_bridge.sdh2.link import Link, LinkError, open_link
from services.robot_bridge.sdh2.protocol import BLOCKED, N_AXES, Code
from services.robot_bridge.stall import StallRule

log = logging.getLogger("robot_bridge.sdh2")
LIMIT_TOLERANCE_DEG = 0.5
TEMPERATURE_PERIOD_S = 5.0  # how often the motors' and electronics' temperatures are read
# a target within this of the one last sent is not sent again (the same command repeated);
# a looser match would leave an axis short of its target by up to that much
SAME_TARGET_DEG = 1e-3
T = TypeVar("T")


class Sdh2Device:
    """``device``: ``serial:///dev/ttyUSB0`` or ``tcp://192.168.1.42:23``; ``current_limit_a``:
    set the motors' current limit (A per axis; None: keep the firmware's)."""

    def __init__(
        self,
        device: str,
        hand: HandModel,
        *,
        max_velocity_rad_s: float = 1.0,
        reply_timeout_s: float = 0.5,
        current_limit_a: float | None = None,
        lead_s: float = 0.2,
        stall: StallRule | None = None,
    ) -> None:
        if "sdh2" not in hand.firmware_axes:
            raise DeviceRefused(f"hand model {hand.name} has no firmware_axes.sdh2 axis order")
        self.url, self.hand = device, hand
        self.axis_joint = hand.firmware_axes["sdh2"]
        self.joint_names = hand.joint_names
        self.fingers = tuple(hand.fingers)
        self.order = np.array([hand.joint_names.index(n) for n in self.axis_joint])
        self.axis_index = {n: i for i, n in enumerate(self.axis_joint)}
        self.finger_joints = {
            f: [hand.joint_names.index(j) for j in joints] for f, joints in hand.fingers.items()
        }
        self.max_velocity_rad_s = max_velocity_rad_s
        self.reply_timeout_s = reply_timeout_s
        self.current_limit_a = current_limit_a
        self.lead_s = lead_s
        self.vmax_deg_s = np.full(N_AXES, math.degrees(max_velocity_rad_s))
        self.position_deg = np.zeros(N_AXES)
        self.rule = stall or StallRule()
        self.errors: Counter[str] = Counter()
        self.info: dict = {"device": device}
        self.link: Link | None = None
        self.client: Sdh2Client | None = None
        self.lower_deg = self.upper_deg = np.zeros(N_AXES)
        self.target_deg = np.zeros(N_AXES)
        self.sent_deg: np.ndarray | None = None
        self.short_for_s = np.zeros(N_AXES)
        self.last_read_s: float | None = None
        self.next_temperature_s = 0.0

    # -- plumbing ---------------------------------------------------------------------------

    def _io(self, exchange: Callable[[Sdh2Client], T]) -> T:
        """One exchange with the hand; link and protocol errors become LinkLost/DeviceFault."""
        if self.client is None:
            raise LinkLost("not connected")
        try:
            return exchange(self.client)
        except LinkError as exc:
            self._drop()
            raise LinkLost(str(exc)) from exc
        except ProtocolError as exc:
            raise DeviceFault(exc.kind, str(exc)) from exc

    def _drop(self) -> None:
        if self.link is not None:
            self.link.close()
        self.link = self.client = None

    def to_axes(self, joint_values: np.ndarray) -> np.ndarray:
        """Our joint order -> the firmware's axis order."""
        return np.asarray(joint_values, float)[self.order]

    def to_joints(self, axis_values) -> np.ndarray:
        out = np.empty(N_AXES)
        out[self.order] = axis_values
        return out

    # -- HandDevice -------------------------------------------------------------------------

    def connect(self) -> None:
        self._drop()
        try:
            self.link = open_link(self.url)
        except LinkError as exc:
            raise LinkLost(str(exc)) from exc
        self.client = Sdh2Client(self.link, self.reply_timeout_s, self.errors)
        info = self._io(lambda c: c.handshake())
        self.check(info)
        if info.controller != 0:
            self._io(lambda c: c.command("con=0"))  # pose control: p sets targets, m moves
        vmax = np.minimum(math.degrees(self.max_velocity_rad_s), info.vlim_deg_s)
        self._io(lambda c: c.binary(Code.V, list(vmax)))
        self.vmax_deg_s = vmax
        if self.current_limit_a is not None:
            limit = [self.current_limit_a] * N_AXES
            self._io(lambda c: c.binary(Code.ILIM, limit))
        ilim = self._io(lambda c: c.binary(Code.ILIM))
        self._io(lambda c: c.binary(Code.POWER, [1.0] * N_AXES))
        pos = np.array(self._io(lambda c: c.binary(Code.POS)))
        self.target_deg, self.position_deg = pos.copy(), pos.copy()
        self.sent_deg = None
        self.short_for_s[:] = 0.0
        self.info.update(
            firmware=info.version,
            velocity_limit_deg_s=",".join(f"{v:.1f}" for v in vmax),
            current_limit_a=",".join(f"{v:.3f}" for v in ilim),
            efforts="not measured (the SDH2 reports no motor torque)",
        )
        self.next_temperature_s = 0.0
        self.read_temperature()
        log.info("SDH2 %s connected: firmware %s, velocity limits %s deg/s",
                 self.url, info.version, self.info["velocity_limit_deg_s"])  # fmt: skip

    def check(self, info: FirmwareInfo) -> None:
        """Refuse a hand whose firmware limits do not cover the hand model's joint ranges."""
        fw_lo, fw_hi = np.array(info.min_deg), np.array(info.max_deg)
        lo = self.to_axes(np.degrees(self.hand.lower_rad))
        hi = self.to_axes(np.degrees(self.hand.upper_rad))
        bad = [
            f"{self.axis_joint[i]} (axis {i}): model {lo[i]:.1f}..{hi[i]:.1f} deg, "
            f"firmware {fw_lo[i]:.1f}..{fw_hi[i]:.1f} deg"
            for i in range(N_AXES)
            if lo[i] < fw_lo[i] - LIMIT_TOLERANCE_DEG or hi[i] > fw_hi[i] + LIMIT_TOLERANCE_DEG
        ]
        if bad:
            self._drop()
            raise DeviceRefused(
                f"the SDH2 at {self.url} disagrees with hand model {self.hand.name}: "
                + "; ".join(bad)
                + ". Not moving it: fix the hand model (or the hand's firmware limits)."
            )
        if np.any(np.array(info.vlim_deg_s) <= 0):
            self._drop()
            raise DeviceRefused(f"the SDH2 at {self.url} reports velocity limits {info.vlim_deg_s}")
        self.lower_deg, self.upper_deg = np.maximum(lo, fw_lo), np.minimum(hi, fw_hi)

    def command(self, targets_rad, arm_position_m=None, arm_orientation_xyzw=None) -> None:
        """The wrist pose is not the hand's: an SDH2 alone has no arm, so it is ignored."""
        target = self.target_deg.copy()
        for name, value in targets_rad.items():
            target[self.axis_index[name]] = math.degrees(value)
        target = np.clip(target, self.lower_deg, self.upper_deg)
        reach = self.vmax_deg_s * self.lead_s
        target = np.clip(target, self.position_deg - reach, self.position_deg + reach)
        self.target_deg = target
        same = self.sent_deg is not None and np.allclose(
            target, self.sent_deg, rtol=0.0, atol=SAME_TARGET_DEG
        )
        if same:
            return
        self._io(lambda c: c.binary(Code.P, list(target)))
        self._io(lambda c: c.command("m"))
        self.sent_deg = target

    def hold(self) -> None:
        self._io(lambda c: c.command("stop"))
        self.sent_deg = None

    def read_state(self) -> DeviceState:
        pos = np.array(self._io(lambda c: c.binary(Code.POS)))
        vel = np.array(self._io(lambda c: c.binary(Code.VEL)))
        state = np.array(self._io(lambda c: c.binary(Code.STATE))).round().astype(int)
        self.position_deg = pos
        self.read_temperature()
        blocked = np.isin(state, [int(s) for s in BLOCKED])
        short = self._stopped_short(pos, vel)
        stalled_axis = self.to_joints(blocked | short).astype(bool)
        stalled = {f: bool(stalled_axis[idx].any()) for f, idx in self.finger_joints.items()}
        self.info["axis_state"] = ",".join(str(v) for v in state)
        return DeviceState(
            positions_rad=np.radians(self.to_joints(pos)),
            velocities_rad_s=np.radians(self.to_joints(vel)),
            efforts_nm=np.zeros(N_AXES),
            stalled=stalled,
        )

    def read_temperature(self) -> None:
        """Every TEMPERATURE_PERIOD_S: ``temp`` (7 motors, FPGA, PCB, degC) into the status."""
        now = time.monotonic()
        if now < self.next_temperature_s:
            return
        self.next_temperature_s = now + TEMPERATURE_PERIOD_S
        line = self._io(lambda c: c.command("temp"))
        try:
            values = line.floats()
        except ValueError:
            self.errors["garbage"] += 1
            return
        self.info["motor_temperature_max_c"] = round(max(values[:N_AXES]), 1)
        if len(values) > N_AXES:
            self.info["electronics_temperature_max_c"] = round(max(values[N_AXES:]), 1)

    def _stopped_short(self, pos_deg: np.ndarray, vel_deg_s: np.ndarray) -> np.ndarray:
        """Axes that barely move while short of their target, for the rule's hold time (what a
        finger on an object does when the firmware does not flag it blocked)."""
        now = time.monotonic()
        dt = 0.0 if self.last_read_s is None else now - self.last_read_s
        self.last_read_s = now
        r = self.rule
        now_short = (np.abs(np.radians(vel_deg_s)) < r.max_velocity_rad_s) & (
            np.abs(np.radians(self.target_deg - pos_deg)) > r.min_error_rad
        )
        moving_cmd = self.sent_deg is not None
        self.short_for_s = np.where(now_short & moving_cmd, self.short_for_s + dt, 0.0)
        return self.short_for_s >= r.hold_s

    def close(self, power_off: bool) -> None:
        client = self.client
        if client is None:
            return
        steps: list[tuple[str, Callable[[], object]]] = [("stop", lambda: client.command("stop"))]
        if power_off:
            steps.append(("power off", lambda: client.binary(Code.POWER, [0.0] * N_AXES)))
        for what, step in steps:
            try:
                step()
            except (LinkError, ProtocolError) as exc:
                log.warning("SDH2 %s: %s on close failed: %s", self.url, what, exc)
        self._drop()
