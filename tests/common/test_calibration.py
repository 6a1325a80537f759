import numpy as np
import pytest

from common.calibration import (
    CalibrationError,
    calibrated,
    human_map,
    load_calibration,
    make_calibration,
    save_calibration,
)
from common.hand_model import load_hand
from services.emg_source.simulated_operator.hand_motion import operator_poses


def test_file_round_trip_and_it_changes_the_mapping(tmp_path):
    human = load_hand("human")
    poses = operator_poses(human, 3)  # an operator unlike the nominal one
    calib = make_calibration(human, poses, {k: 0.01 for k in poses}, "op3", "now")
    path = save_calibration(calib, tmp_path / "op3.json")
    mine = human_map(human, path)
    nominal = human_map(human, None)
    np.testing.assert_allclose(mine.to_subspace(poses["distal_extended"]), 0, atol=1e-12)
    assert mine.to_subspace(poses["curl"])[2] == pytest.approx(1.0)
    assert abs(nominal.to_subspace(poses["curl"])[2] - 1.0) > 0.02
    assert not np.allclose(mine.ranges_rad, nominal.ranges_rad)
    assert load_calibration(path).operator == "op3"


def test_bad_calibration_files(tmp_path):
    with pytest.raises(CalibrationError, match="does not exist"):
        load_calibration(tmp_path / "none.json")
    (tmp_path / "bad.json").write_text('{"format": "teleop-calibration"}')
    with pytest.raises(CalibrationError, match="invalid"):
        load_calibration(tmp_path / "bad.json")
    human = load_hand("human")
    calib = make_calibration(human, human.calibration_rad, {}, "", "")
    with pytest.raises(CalibrationError, match="not 'human_cyberglove15'"):
        calibrated(load_hand("cyberglove15"), calib)
