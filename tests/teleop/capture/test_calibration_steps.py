import numpy as np

from common.hand_model import load_hand
from common.subspace import SubspaceMap
from teleop.capture.calibration_steps import hold_summary, problem

HUMAN = load_hand("human")
NOMINAL = SubspaceMap.for_hand(HUMAN).ranges_rad
POSES = HUMAN.calibration_rad


def held(pose, q, noise_deg=0.3, n=40, seed=0):
    rng = np.random.default_rng(seed)
    return hold_summary(pose, q + np.radians(noise_deg) * rng.standard_normal((n, q.size)))


def check(h, accepted):
    return problem(h, accepted, HUMAN, NOMINAL, np.radians(4.0), 10)


def test_a_good_sequence_passes():
    accepted = {}
    for pose in ("l_shape", "spread", "fist", "curl", "distal_extended"):
        h = held(pose, POSES[pose])
        assert check(h, accepted) is None
        accepted[pose] = h.mean_rad


def test_a_noisy_hold_is_redone():
    assert "too noisy" in check(held("l_shape", POSES["l_shape"], noise_deg=8.0), {})


def test_a_pose_out_of_order_is_redone():
    accepted = {"l_shape": POSES["l_shape"]}
    assert "out of order" in check(held("spread", POSES["l_shape"]), accepted)
    assert "out of order" in check(held("fist", POSES["spread"]), accepted)
    accepted["curl"] = POSES["curl"]
    assert "out of order" in check(held("distal_extended", POSES["curl"]), accepted)


def test_no_glove_data_is_reported():
    assert "is the glove publishing" in check(held("l_shape", POSES["l_shape"], n=2), {})
