"""A simulated operator calibrates the glove as a participant does (the five poses of
`teleop calibrate`'s protocol): the file holds the operator's own poses, not the nominal ones,
and a study's glove methods decode with it."""

import numpy as np
import pytest

from common.calibration import human_map, load_calibration, save_calibration
from common.hand_model import load_hand
from common.subspace import SubspaceMap
from services.emg_source.simulated_operator.body import FIST_SIZE
from services.emg_source.simulated_operator.glove_calibration import calibrate_operator
from services.emg_source.simulated_operator.hand_motion import PoseModel, operator_poses
from services.emg_source.simulated_operator.operator_constants import GRASP_SPREAD, Traits
from services.emg_source.simulated_operator.scenarios import OPEN_HAND
from teleop.study.in_process_study import SessionJob, build_method

HUMAN = load_hand("human_cyberglove22")
SDH = SubspaceMap.for_hand(load_hand("schunk_sdh"))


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


def _sdh_shapes(operator: int, calibration) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The SDH's joints (deg) for each grasp's planned closed hand and for a power grasp
    closed on to a fist's size (key "fist"), and the knuckle's turn (0..1) over the open
    hand's spreads."""
    glove, pose = human_map(HUMAN, calibration), PoseModel(HUMAN, operator_poses(HUMAN, operator))
    traits = Traits.for_operator(operator)

    def sdh_deg(latent) -> np.ndarray:
        return np.degrees(SDH.from_subspace(glove.to_subspace(pose.angles(np.asarray(latent)))))

    closed = {g: sdh_deg(traits.closed_hand(g)) for g in GRASP_SPREAD}
    closed["fist"] = sdh_deg([0.5, FIST_SIZE, traits.closed_hand("power")[2]])
    spreads = np.linspace(0.0, 1.0, 21)
    opened = sdh_deg([[s, *OPEN_HAND[1:]] for s in spreads])
    return closed, opened[:, 0] / 90.0


def test_calibrated_every_operator_gives_the_sdh_the_same_shape_for_each_plan(tmp_path):
    """Once each operator is calibrated (not without), the glove's planned closed shapes curl
    the SDH's fingers alike for every operator, a hand closing on to a fist's size closes its
    proximal joints to their limit, and every operator turns the fingers to the power and the
    precision plans' spreads. A pinch gets as far as the paper's map takes a human spread
    (beyond the precision grasp, short of 90 deg: the map's range starts at the operator's
    pose 5)."""
    tolerance = Traits.for_operator(0).spread_tolerance
    shut = np.degrees(SDH.model.upper_rad[[1, 3, 5]])  # the proximal joints' closing limit
    calibrated, nominal = [], []
    for op in range(5):
        path = save_calibration(calibrate_operator(HUMAN, op, seed=op), tmp_path / f"o{op}.json")
        closed, spread = _sdh_shapes(op, path)
        calibrated.append(closed)
        nominal.append(_sdh_shapes(op, None)[0])
        assert spread.min() <= GRASP_SPREAD["power"] + tolerance, op
        assert spread.max() >= GRASP_SPREAD["precision"], op
        assert closed["fist"][[1, 3, 5]] == pytest.approx(shut, abs=3.0), op
    for grasp in GRASP_SPREAD:
        distal = [
            np.array([c[grasp][[2, 4, 6]] for c in shapes]) for shapes in (calibrated, nominal)
        ]
        assert np.ptp(distal[0], axis=0).max() < 2.0, grasp  # degrees, across the operators
        assert np.ptp(distal[1], axis=0).max() > 5.0, grasp  # uncalibrated, they differ
