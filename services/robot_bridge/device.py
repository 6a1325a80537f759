"""What the bridge needs of a real robot (an SDH2 on its serial/TCP port, a ROS 2 robot over
zenoh, an arm under a hand): connect, take joint targets, hold where it is, report its joint
state. Implementations raise :class:`LinkLost` when the robot cannot be reached (the bridge
reconnects), :class:`DeviceStopped` when it stopped itself (an e-stop, not enabled: the bridge
holds and retries), :class:`DeviceFault` for one failed exchange (counted; the bridge carries
on) and :class:`DeviceRefused` when it must not drive this robot at all (the service stops)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np


class LinkLost(Exception):
    """The robot cannot be reached: the link could not be opened or broke."""


class DeviceStopped(LinkLost):
    """The robot stopped itself or will not move (e-stop, fault, not enabled): the message says
    why; the bridge holds everything and tries again until the robot is ready."""


class DeviceFault(Exception):
    """One exchange with the robot failed (garbled, late, refused); ``kind`` names it."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind


class DeviceRefused(Exception):
    """The robot disagrees with the hand model (limits, firmware): never drive it."""


@dataclass(frozen=True)
class DeviceState:
    """Measured joints in the device's ``joint_names`` order: positions (rad), velocities
    (rad/s), efforts (N m; zeros where the robot does not measure them), per-finger stalls,
    and the hand's wrist pose in the scene (m, xyzw) where an arm reports it."""

    positions_rad: np.ndarray
    velocities_rad_s: np.ndarray
    efforts_nm: np.ndarray
    stalled: dict[str, bool] = field(default_factory=dict)
    wrist_position_m: list[float] | None = None
    wrist_orientation_xyzw: list[float] | None = None


class HandDevice(Protocol):
    joint_names: tuple[str, ...]  # our joint names (the hand model's)
    fingers: tuple[str, ...]
    errors: Counter  # faults by kind, for the status
    info: dict[str, Any]  # what the status shows about the robot (firmware, limits)

    def connect(self) -> None:
        """Open the link and check the robot; LinkLost, DeviceFault or DeviceRefused."""
        ...

    def command(
        self,
        targets_rad: dict[str, float],
        arm_position_m: list[float] | None,
        arm_orientation_xyzw: list[float] | None,
    ) -> None:
        """Move the joints towards ``targets_rad`` (by name) and the wrist to the pose."""
        ...

    def hold(self) -> None:
        """Stop where the robot is now (motion resumes with the next :meth:`command`)."""
        ...

    def read_state(self) -> DeviceState: ...

    def close(self, power_off: bool) -> None:
        """Hold, switch the motors off if ``power_off``, close the link; never raises."""
        ...


class ArmDevice(Protocol):
    """An arm that carries the hand: it follows the wrist pose of each command."""

    joint_names: tuple[str, ...]
    errors: Counter
    info: dict[str, Any]

    def connect(self) -> None:
        """Open the link and check the arm may move; LinkLost, DeviceStopped or DeviceRefused."""
        ...

    def command(self, position_m: list[float], orientation_xyzw: list[float]) -> None:
        """Move the hand's wrist towards the pose (scene frame, m and xyzw)."""
        ...

    def hold(self) -> None: ...

    def read_state(self) -> DeviceState:
        """The arm's joints and the wrist pose (no stalls)."""
        ...

    def close(self) -> None:
        """Hold and close the link; never raises."""
        ...
