"""Dataglove joint-to-joint mapping, one of the earlier teleoperation mappings the paper's
dataglove figures compare with (Meeker et al. 2018: 56.7-62.3 s against the subspace's 27.5 s).

Each robot joint follows one human joint (the robot hand model's ``human_joints``; the SDH's
fingers 1 and 2 follow the index and middle fingers, its thumb the thumb, its knuckle the
index-middle abduction): the human joint's range maps linearly onto the robot joint's, in the
direction that moves both the same way along their shared axis of T (spread, size or curl).
Joints without a counterpart get no say, and the finger spread follows one small human
abduction: what makes such mappings hard for a non-anthropomorphic hand. It learns nothing
(glove_mapping.py). Meeker et al. 2018 name their baselines joint-to-joint and fingertip
mappings without this project's having their exact form; this is the common range-to-range
form of a joint mapping (fingertip_map.py is the other).
"""

from __future__ import annotations

import numpy as np

from common.hand_model import HandModel
from common.method_card import MethodCard
from services.decoder.methods.glove_mapping import GloveToRobotMapping
from services.decoder.methods.pca import NATURAL_HAND

CARD = MethodCard(
    name="joint_map",
    title="dataglove joint-to-joint",
    summary="dataglove joint-to-joint mapping: each robot joint follows one glove joint "
    "(Meeker 2018's baseline; no model to train)",
    input="glove",
    targets="none",
    demo_scenario="natural_grasp",
    instructions=NATURAL_HAND,
)


def correspondence(human: HandModel, robot: HandModel) -> tuple[np.ndarray, np.ndarray]:
    """For each robot joint, the index of the human joint it follows and the sign (+-1) that
    moves both the same way along an axis of T they share (+1 when they share none)."""
    pairs = robot.human_joints.get(human.name)
    if pairs is None or set(pairs) != set(robot.joint_names):
        raise ValueError(
            f"hand model {robot.name} names no human joint for every joint of "
            f"{human.name} (its human_joints: {sorted(robot.human_joints)})"
        )
    index, sign = [], []
    for j, name in enumerate(robot.joint_names):
        if pairs[name] not in human.joint_names:
            raise ValueError(f"{robot.name}: {pairs[name]!r} is not a joint of {human.name}")
        h = human.joint_names.index(pairs[name])
        shared = np.flatnonzero((robot.A[j] != 0) & (human.A[h] != 0))
        s = np.sign(robot.A[j, shared[0]] * human.A[h, shared[0]]) if shared.size else 1.0
        index.append(h)
        sign.append(float(s))
    return np.array(index), np.array(sign)


class JointMapMethod(GloveToRobotMapping):
    """Joint-to-joint mapping. Fitted: ``index_``, ``sign_`` (see :func:`correspondence`)."""

    card = CARD

    def build(self) -> None:
        self.index_, self.sign_ = correspondence(self.human_, self.robot_)

    def joints(self, angles_rad: np.ndarray, previous_rad: np.ndarray | None = None) -> np.ndarray:
        h, r = self.human_, self.robot_
        q_h = np.reshape(angles_rad, -1)[self.index_]
        lo, hi = h.lower_rad[self.index_], h.upper_rad[self.index_]
        f = np.clip((q_h - lo) / (hi - lo), 0.0, 1.0)
        f = np.where(self.sign_ > 0, f, 1.0 - f)
        return r.clip(r.lower_rad + f * (r.upper_rad - r.lower_rad))
