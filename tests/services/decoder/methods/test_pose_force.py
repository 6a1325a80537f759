"""Method 4: pose classifier + per-pose MVC force regressor -> theta -> the pose's trajectory."""

import numpy as np
import pytest

from services.decoder.methods.base import load_method
from services.decoder.methods.pose_force import POSES, TRAJECTORIES, PoseForceMethod

PATTERNS = np.array(
    [  # electrode gains of each pose's muscle pattern
        [1.0, 0.8, 0.3, 0.1, 0.1, 0.2, 0.5, 0.9],
        [0.2, 0.3, 1.0, 0.9, 0.4, 0.1, 0.1, 0.2],
        [0.1, 0.1, 0.2, 0.4, 1.0, 1.0, 0.5, 0.2],
    ]
)


def session(rng, seconds_per_hold=3.0, rate=200.0):
    """Each pose contracted fully (selects it), then held relaxed, twice: raw EMG and labels."""
    emg, labels, amplitude = [], [], []
    n = int(seconds_per_hold * rate)
    for _ in range(2):
        for k in range(3):
            for level in (1.0, 0.15):
                a = np.full(n, level)
                noise = rng.standard_normal((n, 8)) * PATTERNS[k] * 40 * a[:, None]
                emg.append(np.clip(np.rint(noise), -128, 127))
                labels.append(np.full(n, k))
                amplitude.append(a)
    return np.concatenate(emg).astype(np.int8), np.concatenate(labels), np.concatenate(amplitude)


def test_pose_force_classifies_and_more_contraction_opens(tmp_path):
    rng = np.random.default_rng(0)
    x, labels, _ = session(rng)
    method = PoseForceMethod(n_trees=30)
    method.fit(x, labels=labels, label_names=POSES, rate_hz=200.0)
    path = method.save(tmp_path / "pf.npz")
    loaded = load_method(path, "pose_force")

    x2, labels2, amp2 = session(np.random.default_rng(1))
    step = loaded.stepper()
    out = [step.step(x2[i : i + 2], False) for i in range(0, len(x2), 2)]
    steady = np.zeros(len(out), bool)
    for start in range(0, len(out), 300):  # skip the first second of every hold
        steady[start + 100 : start + 300] = True
    poses = np.array([o.gesture for o in out])
    truth = np.array(POSES)[labels2[::2]]
    assert (poses[steady] == truth[steady]).mean() > 0.95
    psi = np.array([o.psi for o in out])
    for pose in POSES:
        closed, opened = (np.array(p) for p in TRAJECTORIES[pose])
        relaxed = steady & (truth == pose) & (amp2[::2] < 0.5)
        strong = steady & (truth == pose) & (amp2[::2] > 0.5)
        np.testing.assert_allclose(psi[relaxed].mean(axis=0), closed, atol=0.15)
        np.testing.assert_allclose(psi[strong].mean(axis=0), opened, atol=0.15)
        assert psi[strong, 1].mean() > psi[relaxed, 1].mean() + 0.5  # contraction opens


def test_pose_force_needs_the_three_poses():
    with pytest.raises(ValueError, match="needs labelled holds"):
        PoseForceMethod().fit(np.zeros((100, 8)), labels=np.zeros(100, int), label_names=("power",))


def test_pose_changes_only_while_contracting():
    rng = np.random.default_rng(2)
    x, labels, _ = session(rng)
    method = PoseForceMethod(n_trees=30).fit(x, labels=labels, label_names=POSES, rate_hz=200.0)
    n = 600  # 3 s at 200 Hz
    relaxed_other = np.clip(np.rint(rng.standard_normal((n, 8)) * PATTERNS[2] * 6), -128, 127)
    strong = np.clip(np.rint(rng.standard_normal((n, 8)) * PATTERNS[0] * 40), -128, 127)
    step = method.stepper()
    poses = [step.step(f, False).gesture for f in np.split(np.r_[strong, relaxed_other], n)]
    assert poses[n // 2 - 1] == "power"
    assert set(poses[n // 2 :]) == {"power"}  # the relaxed pinch pattern does not switch it
