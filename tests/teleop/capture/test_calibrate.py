"""`teleop calibrate` against the synthetic operator over zenoh."""

import subprocess

import numpy as np
import pytest

from common.calibration import human_map, load_calibration
from common.hand_model import load_hand
from services.emg_source.simulated_operator.hand_motion import operator_poses
from tests.conftest import teleop

pytestmark = pytest.mark.realtime


@pytest.mark.slow
def test_calibrate_a_synthetic_operator_and_the_file_changes_the_mapping(router, spawn, tmp_path):
    source = spawn(
        "run",
        "emg_source",
        "--scenario",
        "prompted",
        "--operator",
        "3",
        "--glove-rate-hz",
        "50",
        "--connect",
        router,
    )
    out = tmp_path / "op3.json"
    res = subprocess.run(
        teleop(
            "calibrate",
            "--out",
            str(out),
            "--operator",
            "op3",
            "--settle",
            "0.8",
            "--hold",
            "0.8",
            "--wait",  # started with the source: on a loaded machine the source takes a while
            "60",
            "--connect",
            router,
        ),
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert res.returncode == 0, res.stdout + res.stderr
    assert "waiting for glove angles" in res.stdout
    assert "[5/5] distal_extended" in res.stdout and "wrote" in res.stdout
    assert source.wait(10) == 0  # the operator stops when calibration is done

    calib = load_calibration(out)
    human = load_hand("human")
    truth = operator_poses(human, 3)
    for pose, q in calib.poses.items():
        np.testing.assert_allclose(q, truth[pose], atol=np.radians(1.0))
    mine, nominal = human_map(human, out), human_map(human, None)
    # with the file, this operator's fist and curl reach the ends of T; without it they do not
    assert mine.to_subspace(truth["curl"])[2] == pytest.approx(1.0, abs=0.01)
    assert abs(nominal.to_subspace(truth["curl"])[2] - 1.0) > 0.02
    np.testing.assert_allclose(mine.to_subspace(truth["distal_extended"]), 0, atol=0.01)
    assert np.abs(mine.ranges_rad / nominal.ranges_rad - 1).max() > 0.05


def test_without_a_glove_it_says_so_and_writes_nothing(router, tmp_path):
    out = tmp_path / "none.json"
    res = subprocess.run(
        teleop("calibrate", "--out", str(out), "--wait", "1", "--connect", router),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode == 1, res.stdout + res.stderr
    assert "no 22-angle glove readings on teleop/rig0/glove within 1 s" in res.stderr
    assert "[1/5]" not in res.stdout and not out.exists()
