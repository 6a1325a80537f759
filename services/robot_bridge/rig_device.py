"""The paper's rig as one device: a hand (any :class:`~services.robot_bridge.device.HandDevice`,
e.g. the SDH2) on an arm (an :class:`~services.robot_bridge.device.ArmDevice`, e.g. the Sawyer),
driven from one ``command`` stream and reported in one ``state``. Whatever fails on either
(a lost link, an e-stop, a fault) holds both, and the error names which one: ``hand: ...`` or
``arm: ...``. One bridge process drives both, so one deadman and one state cover the rig."""

from __future__ import annotations

import contextlib
from collections import Counter
from typing import Any

import numpy as np

from services.robot_bridge.device import (
    ArmDevice,
    DeviceFault,
    DeviceRefused,
    DeviceState,
    HandDevice,
    LinkLost,
)


def _named(which: str, exc: Exception) -> Exception:
    """The same kind of error, its message starting with the device's name."""
    message = f"{which}: {exc}"
    if isinstance(exc, DeviceFault):
        return DeviceFault(f"{which}_{exc.kind}", message)
    return type(exc)(message)


class RigDevice:
    def __init__(self, hand: HandDevice, arm: ArmDevice) -> None:
        self.hand, self.arm = hand, arm
        self.joint_names = tuple(hand.joint_names) + tuple(arm.joint_names)
        self.fingers = hand.fingers

    @property
    def errors(self) -> Counter:
        out: Counter = Counter()
        for which, device in (("hand", self.hand), ("arm", self.arm)):
            out.update({f"{which}_{kind}": n for kind, n in device.errors.items()})
        return out

    @property
    def info(self) -> dict[str, Any]:
        return {**self.hand.info, **self.arm.info}

    def _each(self, which: str, call) -> Any:
        try:
            return call()
        except (LinkLost, DeviceFault, DeviceRefused) as exc:
            self._hold_other(which)
            raise _named(which, exc) from exc

    def _hold_other(self, failed: str) -> None:
        other = self.arm if failed == "hand" else self.hand
        with contextlib.suppress(LinkLost, DeviceFault):
            other.hold()

    def connect(self) -> None:
        """The arm first: its check has no side effects (an e-stopped arm leaves the hand's
        link alone while the bridge retries)."""
        self._each("arm", self.arm.connect)
        self._each("hand", self.hand.connect)

    def command(
        self,
        targets_rad: dict[str, float],
        arm_position_m: list[float] | None,
        arm_orientation_xyzw: list[float] | None,
    ) -> None:
        """The hand's joints to the hand, the wrist pose (if the command has one) to the arm."""
        ours = set(self.hand.joint_names)
        hand_targets = {n: q for n, q in targets_rad.items() if n in ours}
        self._each("hand", lambda: self.hand.command(hand_targets, None, None))
        if arm_position_m is not None and arm_orientation_xyzw is not None:
            self._each("arm", lambda: self.arm.command(arm_position_m, arm_orientation_xyzw))

    def hold(self) -> None:
        """Both hold; the first failure is raised after both were tried."""
        failures = []
        for which, device in (("hand", self.hand), ("arm", self.arm)):
            try:
                device.hold()
            except (LinkLost, DeviceFault) as exc:
                failures.append(_named(which, exc))
        if failures:
            raise failures[0]

    def read_state(self) -> DeviceState:
        hand = self._each("hand", self.hand.read_state)
        arm = self._each("arm", self.arm.read_state)
        return DeviceState(
            np.concatenate([hand.positions_rad, arm.positions_rad]),
            np.concatenate([hand.velocities_rad_s, arm.velocities_rad_s]),
            np.concatenate([hand.efforts_nm, arm.efforts_nm]),
            hand.stalled,
            arm.wrist_position_m,
            arm.wrist_orientation_xyzw,
        )

    def close(self, power_off: bool) -> None:
        self.arm.close()
        self.hand.close(power_off)
