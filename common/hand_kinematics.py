"""Fingertip positions of a hand model (pure numpy): each finger is a chain of steps from the
palm frame to its fingertip, read from the hand file's ``fingertips``: a fixed move (m), a fixed
turn about a local axis, or a joint turning about a local axis (sign +-1). Positions in m in the
hand's palm frame; joint angles in rad in the model's joint order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

AXIS_INDEX = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class ChainStep:
    """One step of a finger chain: ``move_m`` (3,), or a turn about ``axis`` by ``angle_rad``
    plus ``sign`` times joint ``joint`` (an index into the model's joints; -1: fixed)."""

    move_m: tuple[float, float, float] | None = None
    axis: str = "z"
    angle_rad: float = 0.0
    joint: int = -1
    sign: float = 1.0


def _rotation(axis: str, angle_rad: np.ndarray) -> np.ndarray:
    """Rotations (B, 3, 3) about a local ``axis`` by the angles (B,) rad."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    r = np.zeros((angle_rad.size, 3, 3))
    i = AXIS_INDEX[axis]
    j, k = (i + 1) % 3, (i + 2) % 3
    r[:, i, i] = 1.0
    r[:, j, j], r[:, j, k], r[:, k, j], r[:, k, k] = c, -s, s, c
    return r


def fingertip_positions(
    chains: dict[str, tuple[ChainStep, ...]], q_rad: np.ndarray
) -> dict[str, np.ndarray]:
    """Per finger, its tip's position (..., 3) m in the palm frame for joints ``q_rad`` (..., N)."""
    q = np.asarray(q_rad, float)
    batch = q.reshape(-1, q.shape[-1])
    out = {}
    for finger, steps in chains.items():
        rot = np.broadcast_to(np.eye(3), (len(batch), 3, 3)).copy()
        pos = np.zeros((len(batch), 3))
        for step in steps:
            if step.move_m is not None:
                pos = pos + rot @ np.asarray(step.move_m)
                continue
            angle = np.full(len(batch), step.angle_rad)
            if step.joint >= 0:
                angle = angle + step.sign * batch[:, step.joint]
            rot = rot @ _rotation(step.axis, angle)
        out[finger] = pos.reshape(*q.shape[:-1], 3)
    return out
