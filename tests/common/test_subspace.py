import dataclasses
import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from common.hand_model import HandModelError, available_hands, load_hand
from common.subspace import SubspaceMap, calibration_ranges

SDH = SubspaceMap.for_hand(load_hand("sdh"))


def test_sdh_columns_ranges_and_psi_spans():
    a = SDH.model.A
    np.testing.assert_allclose(a[:, 0], [1, 0, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(a[:, 1], [0, -0.57735, 0, -0.57735, 0, -0.57735, 0], atol=1e-5)
    np.testing.assert_allclose(a[:, 2], [0, 0, 0.57735, 0, 0.57735, 0, 0.57735], atol=1e-5)
    np.testing.assert_allclose(np.degrees(SDH.ranges_rad), [90, 173.2, 155.88], atol=0.01)
    lo, hi = SDH.to_subspace(SDH.model.lower_rad), SDH.to_subspace(SDH.model.upper_rad)
    np.testing.assert_allclose(np.minimum(lo, hi), [0, -0.05, 0], atol=1e-3)
    np.testing.assert_allclose(np.maximum(lo, hi), [1, 0.95, 1], atol=1e-3)


def test_sdh_origin_is_psi_zero_and_limits_hold():
    np.testing.assert_allclose(SDH.from_subspace(np.zeros(3)), np.radians([0, 5, 0, 5, 0, 5, 0]))
    q = SDH.from_subspace(np.array([5.0, -5.0, 5.0]))
    assert np.all(q <= SDH.model.upper_rad + 1e-12) and np.all(q >= SDH.model.lower_rad - 1e-12)


@given(st.lists(st.floats(-1.5, 1.5), min_size=3, max_size=3))
def test_out_of_t_always_within_limits(psi):
    q = SDH.from_subspace(np.array(psi))
    assert np.all(q <= SDH.model.upper_rad + 1e-12) and np.all(q >= SDH.model.lower_rad - 1e-12)


def test_round_trip_inside_the_range():
    psi = np.array([0.4, 0.3, 0.7])
    np.testing.assert_allclose(SDH.to_subspace(SDH.from_subspace(psi)), psi, atol=1e-12)


def test_human_ranges_use_the_new_pose_5_origin_not_the_old_one():
    human = load_hand("human")
    poses = human.calibration_rad
    stale = dataclasses.replace(human, origin_rad=poses["fist"] + np.radians(20.0))
    np.testing.assert_allclose(calibration_ranges(stale, poses), calibration_ranges(human, poses))
    # the public code's bug: calibration values projected with the old origin
    raw = {k: (v - stale.origin_rad) @ human.A for k, v in poses.items()}
    buggy_size = abs(raw["l_shape"][1]) + abs(raw["fist"][1])
    assert not np.isclose(buggy_size, calibration_ranges(human, poses)[1])
    hm = SubspaceMap.for_hand(human)
    np.testing.assert_allclose(hm.to_subspace(poses["distal_extended"]), 0, atol=1e-12)
    assert hm.to_subspace(poses["curl"])[2] == pytest.approx(1.0)
    assert hm.to_subspace(poses["spread"])[0] > hm.to_subspace(poses["l_shape"])[0]
    assert hm.to_subspace(poses["fist"])[1] < hm.to_subspace(poses["l_shape"])[1]


def test_bad_hand_files_say_what_is_wrong(tmp_path):
    with pytest.raises(HandModelError, match="no hand model named"):
        load_hand("nope")
    good = json.loads(available_hands()["sdh"].read_text())
    good["axes"]["size"]["ghost"] = 1
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(good))
    with pytest.raises(HandModelError, match="unknown joints"):
        load_hand(path)
    with pytest.raises(HandModelError, match="does not exist"):
        load_hand(tmp_path / "missing.json")
