"""Dataglove joint-to-joint mapping (Meeker 2018's baseline): each SDH joint follows its glove
joint, range onto range, the same way along T's axes, within the limits."""

import numpy as np
import pytest

from common.hand_model import load_hand
from common.messages import SubspacePoint
from services.decoder.methods.joint_map import JointMapMethod, correspondence


def test_each_robot_joint_follows_its_glove_joint_the_same_way():
    m = JointMapMethod().fit()
    human, robot = m.human_, m.robot_
    lowest = m.stepper().step(human.lower_rad).joints_rad
    assert lowest == pytest.approx(np.where(m.sign_ > 0, robot.lower_rad, robot.upper_rad))
    q = human.origin_rad.copy()
    mpj, ab = human.joint_names.index("IndexMPJ"), human.joint_names.index("MiddleIndexAb")
    q[mpj] += 0.2  # the index finger closes at its base
    q[ab] -= 0.2  # and spreads from the middle finger
    before = m.stepper().step(human.origin_rad)
    d = m.stepper().step(q)
    moved = dict(zip(robot.joint_names, d.joints_rad - before.joints_rad, strict=True))
    scale = (robot.upper_rad - robot.lower_rad) / (human.upper_rad - human.lower_rad)[m.index_]
    assert moved["f1_prox"] == pytest.approx(0.2 * scale[1])
    assert moved["knuckle"] == pytest.approx(0.2 * scale[0])
    assert all(v == 0 for k, v in moved.items() if k not in ("f1_prox", "knuckle"))
    base = before.psi
    assert d.psi[1] < base[1] and d.psi[0] > base[0]  # closing and spreading, seen in T
    assert d.robot_hand == "schunk_sdh"


def test_postures_stay_within_the_robot_limits_and_go_on_the_wire():
    m = JointMapMethod().fit()
    d = m.stepper().step(m.human_.upper_rad * 3)
    assert np.all(d.joints_rad <= m.robot_.upper_rad) and np.all(d.joints_rad >= m.robot_.lower_rad)
    SubspacePoint(seq=0, psi=list(d.psi), mode="normal", gesture="none", method="joint_map",
                  source_seq=0, source_stamp_ns=0, published_ns=0, robot_hand=d.robot_hand,
                  joints_rad=list(d.joints_rad))  # fmt: skip
    with pytest.raises(ValueError, match="come together"):
        SubspacePoint(seq=0, psi=[0, 0, 0], mode="normal", gesture="none", method="x",
                      source_seq=0, source_stamp_ns=0, published_ns=0,
                      joints_rad=[0.0])  # fmt: skip


def test_a_robot_without_a_correspondence_for_the_glove_is_refused():
    with pytest.raises(ValueError, match="names no human joint"):
        correspondence(load_hand("human_cyberglove22"), load_hand("barrett_bh8_282"))
