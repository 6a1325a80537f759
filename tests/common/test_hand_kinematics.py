"""Fingertip chains of the hand models: the SDH's agree with its URDF in pybullet; the human
glove model's fingertips close towards the palm."""

import numpy as np
import pybullet
import pytest
from pybullet_utils.bullet_client import BulletClient

from common.hand_kinematics import fingertip_positions
from common.hand_model import HandModelError, available_hands, load_hand
from services.robot_bridge.sim.simulation import urdf_path

TIP_M = 0.0685  # the SDH's distal link, from its joint to the tip (the URDF's collision box)


def test_sdh_chains_put_the_fingertips_where_pybullet_does():
    sdh = load_hand("schunk_sdh")
    p = BulletClient(connection_mode=pybullet.DIRECT)
    try:
        body = p.loadURDF(str(urdf_path()), useFixedBase=True)
        joint = {p.getJointInfo(body, i)[1].decode(): i for i in range(p.getNumJoints(body))}
        link = {p.getJointInfo(body, i)[12].decode(): i for i in range(p.getNumJoints(body))}
        rng = np.random.default_rng(0)
        for _ in range(5):
            q = rng.uniform(sdh.lower_rad, sdh.upper_rad)
            for name, value in zip(sdh.joint_names, q, strict=True):
                p.resetJointState(body, joint[name], value)
            p.resetJointState(body, joint["f2_knuckle"], q[0])  # geared to the knuckle
            palm = p.getLinkState(body, link["palm"], computeForwardKinematics=1)
            palm_rot = np.reshape(p.getMatrixFromQuaternion(palm[5]), (3, 3))
            tips = fingertip_positions(sdh.fingertips, q)
            for finger in sdh.fingers:
                state = p.getLinkState(body, link[f"{finger}_distal"], computeForwardKinematics=1)
                rot = np.reshape(p.getMatrixFromQuaternion(state[5]), (3, 3))
                world = np.array(state[4]) + rot @ [0.0, 0.0, TIP_M]
                in_palm = palm_rot.T @ (world - np.array(palm[4]))
                assert tips[finger] == pytest.approx(in_palm, abs=1e-6)
    finally:
        p.disconnect()


def test_human_fingertips_close_towards_the_palm_and_batch():
    human = load_hand("human_cyberglove22")
    poses = np.stack([human.calibration_rad["l_shape"], human.calibration_rad["fist"]])
    tips = fingertip_positions(human.fingertips, poses)
    for finger in ("index", "middle"):
        assert tips[finger].shape == (2, 3)
        open_m, fist_m = np.linalg.norm(tips[finger], axis=1)
        assert fist_m < open_m - 0.05  # a fist pulls the tip 5+ cm nearer the wrist
        single = fingertip_positions(human.fingertips, poses[1])[finger]
        assert single == pytest.approx(tips[finger][1])


def test_a_chain_naming_an_unknown_joint_is_refused(tmp_path):
    text = available_hands()["schunk_sdh"].read_text()
    path = tmp_path / "bad.json"
    path.write_text(text.replace('"joint": "f1_dist"', '"joint": "f1_distal"'))
    with pytest.raises(HandModelError, match="unknown joints"):
        load_hand(path)
