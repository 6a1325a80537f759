"""The simulated novice: what it sees, how it plans and moves, how it works the hand with each
method, its errors and its retries (pure: views are made up here; the rig and the pipeline
drive it in tests/teleop/test_experiment.py)."""

from dataclasses import replace

import numpy as np
import pytest

from common.messages import RobotState, TaskState
from services.emg_source.novice import HOME_M, NoviceOperator, Reach, SceneView, Traits
from services.emg_source.techniques import pose_for, technique, techniques

TABLE = 0.4


def view(t_s: float, wrist, trial=0, contacts=0, held=False, obj=None, closure=0.0):
    """The can at the start, or ``obj``; with ``held`` it rides 3 cm off the wrist's axis."""
    wrist = np.asarray(wrist, float)
    if obj is None:
        obj = wrist + [0.03, 0.0, -0.2] if held else (0.05, -0.15, TABLE + 0.06)
    return SceneView(
        t_s=t_s, trial=trial, object_m=np.array(obj), extent_m=np.array([0.066, 0.066, 0.12]),
        lying=False, goal_m=np.array([0.05, 0.15, TABLE]), wrist_m=wrist, table_z_m=TABLE,
        contacts=contacts, held=held, closure=closure,
    )  # fmt: skip


def steady(traits: Traits) -> Traits:
    return replace(traits, wrong_gesture_p=0.0, motor_noise_m=0.0)


def follow(op: NoviceOperator, until_phase: str, t_s: float, **kw) -> float:
    """Let the robot's wrist follow the operator's exactly until it reaches ``until_phase``."""
    for _ in range(3000):
        wrist = op.wrist_path(np.array([t_s]))[0]
        op.update(view(t_s, wrist, **kw), t_s)
        if op.phase == until_phase:
            return t_s
        t_s += 0.02
    raise AssertionError(f"stuck in {op.phase}: {op.log}")


def test_operators_differ_and_are_reproducible():
    a, b = Traits.for_operator(0), Traits.for_operator(1)
    assert a == Traits.for_operator(0) and a != b
    assert 0.2 < a.reaction_s < 0.6 and 0 < a.wrong_gesture_p < 0.2


def test_a_reach_is_minimum_jerk_from_start_to_end():
    r = Reach(np.zeros(3), np.array([0.3, 0.0, 0.0]), t0_s=1.0, speed_m_s=0.15)
    assert r.duration_s == pytest.approx(0.3 + 2.0)
    p = r.at(np.array([0.0, 1.0, 1.0 + r.duration_s / 2, 10.0]))[:, 0]
    assert p[0] == p[1] == 0.0 and p[2] == pytest.approx(0.15) and p[3] == pytest.approx(0.3)
    assert not r.done(2.0) and r.done(3.4)


def test_it_sees_the_rig_in_the_robot_state():
    task = TaskState(
        object_height_m=0.06, fingers_in_contact=2, lifted=False, trial=3, object="can",
        object_position_m=[0.05, -0.15, 0.46], object_extent_m=[0.066, 0.066, 0.12],
        object_lying=False, goal_position_m=[0.05, 0.15, 0.4], wrist_position_m=[0, 0, 0.8],
    )  # fmt: skip
    state = RobotState(
        seq=0, stamp_ns=2_500_000_000, joint_names=[], positions_rad=[], velocities_rad_s=[],
        efforts_nm=[], finger_names=[], stalled=[], task=task, commands_applied=0,
        published_ns=0,
    )  # fmt: skip
    v = SceneView.from_state(state)
    assert v.t_s == 2.5 and v.trial == 3 and v.contacts == 2
    assert v.table_z_m == pytest.approx(0.4)
    assert SceneView.from_state(state.model_copy(update={"task": None})) is None


def test_it_reaches_above_the_object_descends_and_closes_when_it_sees_the_wrist_there():
    op = NoviceOperator("pca", steady(Traits.for_operator(0)), seed=1)
    op.update(view(0.0, HOME_M), 0.0)
    assert op.phase == "reach"
    above = op.reach.end
    assert above[:2] == pytest.approx([0.05, -0.15]) and above[2] > TABLE + 0.26
    t = follow(op, "descend", 0.0)
    assert t > 0.3  # it needs a reach and a reaction delay
    assert op.reach.end[2] == pytest.approx(TABLE + 0.26)
    follow(op, "close", t)
    assert op.segment.latent[1] < technique("pca").open[0][0].latent[1]  # closing the hand


def test_it_lifts_only_once_two_fingers_touch_and_carries_to_the_goal():
    op = NoviceOperator("glove", steady(Traits.for_operator(2)), seed=2)
    t = follow(op, "close", 0.0)
    t = follow(op, "lift", t, contacts=2)
    t = follow(op, "carry", t, contacts=3, held=True)
    t = follow(op, "lower", t, contacts=3, held=True)
    # the object sits 3 cm off the wrist in x: the wrist aims so that the object is on the goal
    assert op.reach.end[:2] == pytest.approx([0.02, 0.15], abs=0.011)
    follow(op, "release", t, contacts=3, held=True)


def test_it_opens_a_hand_it_sees_closed_before_going_down():
    op = NoviceOperator("hybrid", steady(Traits.for_operator(0)), seed=7)
    t = follow(op, "reach", 0.0)
    for _ in range(500):
        op.update(view(t, op.reach.end, closure=0.8), t)
        t += 0.02
    assert op.phase == "reach" and "hand closed: open it" in [w for _, w in op.log]
    assert op.segment.kind == "hold"  # the release contraction is over, it waits
    follow(op, "descend", t)  # opened: it goes on


def test_an_object_knocked_away_means_it_backs_off_and_aims_again():
    op = NoviceOperator("pca", steady(Traits.for_operator(1)), seed=8)
    t = follow(op, "descend", 0.0)
    op.update(view(t, HOME_M, obj=(0.12, -0.10, TABLE + 0.06)), t)
    assert op.phase == "back_off"
    t = follow(op, "reach", t, obj=(0.12, -0.10, TABLE + 0.06))
    assert op.reach.end[:2] == pytest.approx([0.12, -0.10])


def test_no_contact_for_too_long_means_it_opens_and_tries_again():
    traits = steady(Traits.for_operator(0))
    op = NoviceOperator("hybrid", traits, seed=3)
    t = follow(op, "close", 0.0)
    t = follow(op, "back_off", t, contacts=0)
    assert ("try again" in [what for _, what in op.log]) and t > traits.patience_s
    follow(op, "reach", t)
    assert op.attempts == 2


def test_a_new_object_starts_a_new_reach():
    op = NoviceOperator("pose_force", steady(Traits.for_operator(0)), seed=4)
    t = follow(op, "close", 0.0)
    op.update(view(t, HOME_M, trial=1, obj=(0.0, -0.2, TABLE + 0.02)), t)
    assert op.phase == "reach" and op.trial == 1 and op.attempts == 1
    assert op.reach.end[:2] == pytest.approx([0.0, -0.2])


def test_a_clumsy_operator_makes_the_wrong_gesture_first():
    op = NoviceOperator("hybrid", replace(Traits.for_operator(0), wrong_gesture_p=1.0), seed=5)
    follow(op, "close", 0.0)
    assert "wrong gesture" in [what for _, what in op.log]
    assert op.segment.kind == "contraction"  # the right order is spread, then contraction


def test_the_electrodes_drift_slowly():
    op = NoviceOperator("pca", Traits.for_operator(3), seed=6)
    for k in range(3000):  # one minute
        op.update(None, k * 0.02)
    change = np.abs(np.log(op.drift))
    assert 0.0 < change.mean() < 0.2


@pytest.mark.parametrize("method", ["hybrid", "pca", "matrone", "pose_force", "glove"])
def test_every_method_has_its_gestures(method):
    assert method in techniques()
    tech = technique(method, 0.03)
    assert tech.open and tech.close and tech.release and tech.wrong_close


def test_the_operator_follows_the_card_and_knows_no_method_without_one():
    hybrid = technique("hybrid")
    assert [seg.kind for seg, _ in hybrid.close] == ["spread", "hold", "contraction", "hold"]
    assert [s for _, s in hybrid.close] == [1.4, 1.0, 1.2, 0.0]
    with pytest.raises(ValueError, match="no instructions for method"):
        technique("tests.services.decoder.methods.plugin_example:ConstantMethod")


def test_method_4_poses_follow_the_object():
    assert pose_for(0.07, 0.12) == "power"  # a can
    assert pose_for(0.024, 0.024) == "precision"  # a marble
    assert pose_for(0.024, 0.09) == "pinch"  # an orange peg
