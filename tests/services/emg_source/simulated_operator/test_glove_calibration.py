"""A simulated operator calibrates the glove as a participant does (the five poses of
`teleop calibrate`'s protocol): the file holds the operator's own poses, not the nominal ones,
and a study's glove methods decode with it."""

import numpy as np

from common.calibration import human_map, load_calibration, save_calibration
from common.hand_model import load_hand
from services.emg_source.simulated_operator.glove_calibration import calibrate_operator
from services.emg_source.simulated_operator.hand_motion import operator_poses
from teleop.study.in_process_study import SessionJob, build_method

HUMAN = load_hand("human_cyberglove22")


def test_the_calibration_holds_the_operators_own_poses(tmp_path):
    for operator in (0, 3):
        calib = calibrate_operator(HUMAN, operator, seed=7)
        own = operator_poses(HUMAN, operator)
        for name, q in own.items():
            held = np.asarray(calib.poses[name])
            assert np.degrees(np.abs(held - q)).max() < 1.0, name  # the glove's noise only
            assert calib.noise_rad[name] < np.radians(2.0)
        apart = max(
            np.abs(np.asarray(calib.poses[k]) - HUMAN.calibration_rad[k]).max() for k in own
        )
        assert (np.degrees(apart) > 5.0) == (operator != 0)  # operator 0 makes the nominal poses
        path = save_calibration(calib, tmp_path / f"o{operator}.json")
        assert load_calibration(path).poses == calib.poses


def test_a_study_glove_session_decodes_with_the_operators_calibration(tmp_path):
    path = save_calibration(calibrate_operator(HUMAN, 3), tmp_path / "o3.json")
    for method in ("glove", "joint_map", "fingertip_map"):
        job = SessionJob(operator=3, method=method, objects="can", seed=0, model=path)
        assert build_method(job).calibration == str(path)
    calibrated = human_map(HUMAN, path)
    nominal = human_map(HUMAN, None)
    fist = operator_poses(HUMAN, 3)["fist"]
    assert not np.allclose(calibrated.to_subspace(fist[None]), nominal.to_subspace(fist[None]))
