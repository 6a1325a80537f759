import numpy as np
import pytest

from common.recording import RecordingError
from common.recording_files import load_recording
from common.subspace import SubspaceMap
from services.emg_source.simulated_operator.forward_model import GRASPS, WRIST_MOTIONS
from services.emg_source.simulated_operator.operator import (
    GRASP_SHAPES,
    LABEL_NAMES,
    TYPICAL_HAND,
    HandDynamics,
    Segment,
    SyntheticOperator,
)
from services.emg_source.simulated_operator.operator_constants import OperatorModel, Traits
from services.emg_source.simulated_operator.scenarios import (
    grasp_scenario,
    pose_training,
    training_protocol,
    wrist_protocol,
)
from services.emg_source.simulated_operator.session_file import record_synthetic


def test_emg_is_int8_eight_channels_and_chunking_does_not_matter(human):
    a = SyntheticOperator(human, seed=3)
    b = SyntheticOperator(human, seed=3)
    whole = a.generate(400)
    parts = [b.generate(2) for _ in range(200)]
    assert whole.emg.dtype == np.int8 and whole.emg.shape == (400, 8)
    np.testing.assert_array_equal(np.concatenate([p.emg for p in parts]), whole.emg)
    assert whole.glove_rad.shape == (400, 22)


def test_training_protocol_prompts_a_gesture_every_30_s():
    segs = training_protocol()
    assert sum(s.duration_s for s in segs) == pytest.approx(120.0)
    gestures = [s.kind for s in segs if s.kind in ("spread", "contraction")]
    assert gestures == ["spread"] * 2 + ["contraction"] * 2 + ["spread"] * 2 + ["contraction"] * 2


def test_gestures_have_distinct_emg_and_contraction_is_isometric(human):
    op = SyntheticOperator(human, training_protocol(), seed=4)
    c = op.generate(op.total_samples)
    level = [np.abs(c.emg[c.labels == k].astype(float)).mean(axis=0) for k in range(3)]
    assert level[2].mean() > 2 * level[0].mean()  # co-contraction is strong everywhere
    assert not np.allclose(level[1] / level[1].sum(), level[0] / level[0].sum(), atol=0.02)
    onsets = np.flatnonzero(np.diff((c.labels == 2).astype(int)) == 1)
    for i in onsets:
        drift = np.abs(c.latent[i + 200] - c.latent[i + 1]).max()
        assert drift < 0.01  # the hand does not move during an isometric contraction


def test_glove_projects_to_the_latent_hand_shape(human):
    op = SyntheticOperator(human, seed=5)
    c = op.generate(4000)
    psi = SubspaceMap.for_hand(human).to_subspace(c.glove_rad)
    assert np.corrcoef(psi[:, 1], c.latent[:, 1])[0, 1] > 0.99  # size
    assert np.corrcoef(psi[:, 2], c.latent[:, 2])[0, 1] > 0.99  # curl


def test_grasp_scenario_moves_the_wrist_and_ends(human):
    op = SyntheticOperator(human, grasp_scenario(), seed=6)
    c = op.generate(op.total_samples)
    assert op.done
    assert c.wrist_m[:, 2].min() < c.wrist_m[0, 2] < c.wrist_m[-1, 2]
    assert {0, 1, 2} == set(np.unique(c.labels))


def test_recording_round_trip_and_errors(human, tmp_path):
    rec = record_synthetic(human, training_protocol(minutes=0.5), seed=7)
    path = rec.save(tmp_path / "s.mcap")
    back = load_recording(path)
    np.testing.assert_array_equal(back.emg, rec.emg)
    np.testing.assert_array_equal(back.labels, rec.labels)
    assert back.label_names == LABEL_NAMES and LABEL_NAMES[:3] == (
        "normal",
        "spread",
        "contraction",
    )
    assert back.glove_rad.shape[1] == 22 and back.rate_hz == 200.0
    np.testing.assert_allclose(back.glove_at_emg()[::2], rec.glove_rad, atol=1e-6)
    with pytest.raises(RecordingError, match="does not exist"):
        load_recording(tmp_path / "none.mcap")
    (tmp_path / "bad.mcap").write_text("hello")
    with pytest.raises(RecordingError, match="not a readable MCAP"):
        load_recording(tmp_path / "bad.mcap")
    (tmp_path / "x.txt").write_text("hello")
    with pytest.raises(RecordingError, match="unknown recording type"):
        load_recording(tmp_path / "x.txt")


def test_wrist_motions_bend_the_glove_wrist_and_are_labelled(human):
    op = SyntheticOperator(human, wrist_protocol(repeats=1, sweep_s=2.0), seed=8)
    c = op.generate(op.total_samples)
    names = np.array(LABEL_NAMES)[c.labels]
    pitch, yaw = (human.joint_names.index(j) for j in ("WristPitch", "WristYaw"))
    late = np.zeros(len(names), bool)  # one second into every segment
    change = np.flatnonzero(np.r_[True, names[1:] != names[:-1]])
    for start in change:
        late[start + 200 : start + 600] = True
    assert c.glove_rad[late & (names == "flexion"), pitch].mean() > np.radians(45)
    assert c.glove_rad[late & (names == "extension"), pitch].mean() < -np.radians(40)
    assert c.glove_rad[late & (names == "abduction"), yaw].mean() > np.radians(15)
    assert c.glove_rad[late & (names == "adduction"), yaw].mean() < -np.radians(20)
    assert abs(c.glove_rad[late & (names == "normal"), pitch].mean()) < np.radians(5)
    # each motion has its own EMG pattern
    patterns = [
        np.abs(c.emg[late & (names == m)].astype(float)).mean(axis=0) for m in WRIST_MOTIONS
    ]
    for i in range(4):
        for j in range(i + 1, 4):
            assert (
                np.abs(patterns[i] / patterns[i].sum() - patterns[j] / patterns[j].sum()).max()
                > 0.03
            )


def test_grips_shape_the_hand_and_effort_scales_the_emg(human):
    op = SyntheticOperator(human, pose_training(repeats=1), seed=9)
    c = op.generate(op.total_samples)
    names = np.array(LABEL_NAMES)[c.labels]
    assert set(GRASPS) <= set(names)
    for grasp in GRASPS:
        held = np.flatnonzero(names == grasp)
        relaxed, strong = held[300:550], held[900:1150]  # inside the 0.05 and 1.0 holds
        np.testing.assert_allclose(c.latent[relaxed].mean(axis=0), GRASP_SHAPES[grasp], atol=0.05)
        level = [np.abs(c.emg[i].astype(float)).mean() for i in (relaxed, strong)]
        assert level[1] > 1.5 * level[0]


def test_bad_segments_and_gestures_are_refused(human):
    with pytest.raises(ValueError, match="wrist="):
        Segment("wrist", 1.0)
    with pytest.raises(ValueError, match="grasp="):
        Segment("grip", 1.0, grasp="fist")
    with pytest.raises(ValueError, match="outside"):
        Segment("grip", 1.0, grasp="power", effort=1.5)
    op = SyntheticOperator(human, seed=1)
    with pytest.raises(ValueError, match="unknown gesture"):
        op.perform("wave")
    op.perform("pinch")
    c = op.generate(400)
    assert (np.array(LABEL_NAMES)[c.labels] == "pinch").all()


def test_a_live_behaviour_and_wrist_path_override_the_script(human):
    op = SyntheticOperator(human, [Segment("free", 10.0)], seed=2)
    path = np.linspace([0.0, 0.0, 0.5], [0.1, 0.0, 0.5], 100)
    op.act(Segment("hold", 0.0, (0.3, 0.9, 0.1)))
    chunk = op.generate(100, path)
    np.testing.assert_allclose(chunk.wrist_m, path)
    assert chunk.latent[-1, 1] > chunk.latent[0, 1]  # opening towards the held pose
    op.act(Segment("contraction", 0.0))
    frozen = op.generate(200).latent
    assert np.ptp(frozen, axis=0).max() < 1e-9  # an isometric contraction: the pose stays
    assert (op.generate(1).labels == LABEL_NAMES.index("contraction")).all()
    op.act(None)
    assert (op.generate(1).labels == LABEL_NAMES.index("normal")).all()


def test_the_hands_dynamics_set_its_wobble_its_lag_and_the_gloves_noise(human):
    hold = [Segment("hold", 6.0, (0.5, 0.5, 0.5))]

    def held(dynamics: HandDynamics) -> np.ndarray:
        return SyntheticOperator(human, hold, seed=3, dynamics=dynamics).generate(1200).glove_rad

    still = held(HandDynamics(hold_tremor=0.0, glove_noise_rad=0.0))
    assert np.ptp(still[600:], axis=0).max() < 1e-9  # settled: nothing moves, nothing reads noise
    wobbly = held(HandDynamics(glove_noise_rad=0.0))
    noisy = held(HandDynamics(hold_tremor=0.0))
    assert np.degrees(wobbly[600:].std(axis=0).max()) > 0.5  # the default wobble: a degree or so
    assert np.degrees(noisy[600:].std(axis=0).mean()) == pytest.approx(0.5, rel=0.15)
    slow = held(HandDynamics(hold_tremor=0.0, glove_noise_rad=0.0, pose_lag_s=1.0))
    gap = np.abs(still[-1] - slow[:40]).max(axis=1), np.abs(still[-1] - still[:40]).max(axis=1)
    assert gap[0][-1] > 2 * gap[1][-1]  # 0.2 s in, a slower hand is further from the shape
    with pytest.raises(ValueError, match="lags must be positive"):
        HandDynamics(pose_lag_s=0.0)


def test_an_operators_hand_comes_from_its_constants_and_is_perturbed_with_them():
    def hand(model: OperatorModel | None) -> HandDynamics:
        return Traits.for_operator(2, model).hand_dynamics()

    assert hand(None) == HandDynamics() == TYPICAL_HAND  # no spread between operators
    calm = OperatorModel({"hold_tremor": 0.0, "pose_lag_s": 0.3})
    assert hand(calm) == HandDynamics(hold_tremor=0.0, pose_lag_s=0.3)
    moved = hand(OperatorModel().perturbed(0.3, seed=1))
    assert all(getattr(moved, k) != v for k, v in vars(HandDynamics()).items())


def test_a_grip_takes_the_hands_own_grasp_pose(human):
    own = ((0.3, 0.2, 0.5), (0.7, 0.5, 0.5), (0.0, 0.4, 0.9))
    dynamics = HandDynamics(hold_tremor=0.0, grasp_shapes=own)
    for grasp, shape in zip(GRASPS, own, strict=True):
        grip = [Segment("grip", 3.0, grasp=grasp, effort=0.3)]
        latent = SyntheticOperator(human, grip, dynamics=dynamics).generate(600).latent
        np.testing.assert_allclose(latent[-1], shape, atol=1e-3)
    with pytest.raises(ValueError, match="one latent in 0..1 for each"):
        HandDynamics(grasp_shapes=own[:2])
    with pytest.raises(ValueError, match="one latent in 0..1 for each"):
        HandDynamics(grasp_shapes=(*own[:2], (0.0, 0.4, 1.2)))
