"""Dataglove fingertip mapping (Meeker 2018's other baseline, after Rohling 1993): the robot's
fingertips go where the affine map of the glove's fingertips puts them, within the limits."""

import numpy as np
import pytest

from common.hand_kinematics import fingertip_positions
from common.hand_model import load_hand
from common.messages import SubspacePoint
from common.subspace import SubspaceMap
from services.decoder.methods.base import load_method
from services.decoder.methods.fingertip_map import FingertipMapMethod, finger_pairs


def settle(method: FingertipMapMethod, reading: np.ndarray, steps: int = 20):
    stepper = method.stepper()
    for _ in range(steps):
        d = stepper.step(reading)
    return d


def robot_tips(method: FingertipMapMethod, q_rad: np.ndarray) -> np.ndarray:
    tips = fingertip_positions(method.robot_.fingertips, q_rad)
    return np.concatenate([tips[f] for f in method.pairs_])


def test_the_robot_opens_and_closes_with_the_glove():
    m = FingertipMapMethod().fit()
    human = SubspaceMap.for_hand(m.human_)
    opened = settle(m, human.from_subspace(np.array([0.0, 1.0, -1.0])))
    fist = settle(m, human.from_subspace(np.array([0.0, -1.0, 1.0])))
    assert opened.psi[1] > fist.psi[1] + 0.5  # size: open hand -> open robot hand
    assert fist.psi[2] > opened.psi[2] + 0.5  # curl
    assert opened.robot_hand == fist.robot_hand == "schunk_sdh"


def test_inverse_kinematics_brings_the_tips_nearer_their_targets():
    m = FingertipMapMethod().fit()
    rng = np.random.default_rng(3)
    human = SubspaceMap.for_hand(m.human_)
    for psi in rng.uniform(-1, 1, (5, 3)):
        reading = human.from_subspace(psi)
        want = m.tip_targets(reading)
        start = np.linalg.norm(robot_tips(m, m.robot_.origin_rad) - want)
        q = settle(m, reading).joints_rad
        assert np.linalg.norm(robot_tips(m, q) - want) < 0.5 * start
        assert np.all(q >= m.robot_.lower_rad) and np.all(q <= m.robot_.upper_rad)


def test_postures_go_on_the_wire_and_the_model_file_reloads(tmp_path):
    m = FingertipMapMethod().fit()
    d = m.stepper().step(m.human_.upper_rad * 3)  # beyond every limit
    assert np.all(d.joints_rad <= m.robot_.upper_rad) and np.all(d.joints_rad >= m.robot_.lower_rad)
    SubspacePoint(seq=0, psi=list(d.psi), mode="normal", gesture="none", method="fingertip_map",
                  source_seq=0, source_stamp_ns=0, published_ns=0, robot_hand=d.robot_hand,
                  joints_rad=list(d.joints_rad))  # fmt: skip
    path = m.save(tmp_path / "fingertip.npz")
    again = load_method(path, "fingertip_map")
    reading = m.human_.origin_rad
    assert again.stepper().step(reading).joints_rad == pytest.approx(
        m.stepper().step(reading).joints_rad
    )


def test_a_robot_without_finger_pairs_for_the_glove_is_refused():
    with pytest.raises(ValueError, match="names no human finger"):
        finger_pairs(load_hand("human_cyberglove22"), load_hand("barrett_bh8_282"))
