"""What the simulated operator sees: only observable fields, late, noisy. The observation is
a typed object without contact counts, lifted flags or joint angles, and the perception reads
only the observable fields of the state: changing everything else changes nothing it sees."""

from dataclasses import fields

import numpy as np
import pytest

from common.messages import RobotState, TaskState
from services.emg_source.simulated_operator.operator_constants import Traits
from services.emg_source.simulated_operator.perception import (
    OBSERVED_FIELDS,
    Observation,
    Perception,
)


def state(stamp_s: float, **task) -> RobotState:
    rig = dict(
        object_height_m=0.06, fingers_in_contact=0, lifted=False, trial=2, object="can",
        object_position_m=[0.05, -0.15, 0.46], object_extent_m=[0.066, 0.066, 0.12],
        object_lying=False, goal_position_m=[0.05, 0.15, 0.4], wrist_position_m=[0, 0, 0.8],
        hand_closure=0.1, finger_gaps_m=[0.02, 0.03, 0.04], hand_opening_m=0.2,
        finger_spread=0.3,
    )  # fmt: skip
    rig.update(task)
    return RobotState(
        seq=0, stamp_ns=round(stamp_s * 1e9), joint_names=["a", "b"], positions_rad=[0.1, 0.2],
        velocities_rad_s=[0.5, -1.5], efforts_nm=[0.0, 0.0], finger_names=["f1"],
        stalled=[False], task=TaskState(**rig), commands_applied=0, published_ns=0,
    )  # fmt: skip


def seen(msg: RobotState, seed: int = 0) -> Observation:
    p = Perception(Traits.for_operator(0), np.random.default_rng(seed), delay_s=0.0)
    p.add(msg)
    obs = p.see(msg.stamp_ns / 1e9)
    assert obs is not None
    return obs


def test_the_observation_holds_only_what_a_person_sees():
    names = {f.name for f in fields(Observation)}
    assert names == {
        "t_s", "trial", "object_m", "extent_m", "lying", "goal_m", "wrist_m", "gaps_m",
        "opening_m", "spread", "finger_speed_rad_s",
    }  # fmt: skip
    hidden = {"fingers_in_contact", "lifted", "hand_closure", "object_height_m", "object"}
    assert not hidden & set(OBSERVED_FIELDS)
    assert set(OBSERVED_FIELDS) <= set(TaskState.model_fields)


def test_ground_truth_in_the_state_changes_nothing_it_sees():
    a = seen(state(1.0))
    other = state(1.0, fingers_in_contact=3, lifted=True, hand_closure=0.9, object="bottle",
                  object_height_m=0.2)  # fmt: skip
    other = other.model_copy(
        update={"positions_rad": [1.0, 1.0], "stalled": [True], "efforts_nm": [5.0, 5.0]}
    )
    b = seen(other)
    for f in fields(Observation):
        assert np.array_equal(getattr(a, f.name), getattr(b, f.name)), f.name


def test_it_sees_the_rig_late():
    p = Perception(Traits.for_operator(0), np.random.default_rng(1), delay_s=0.1)
    p.add(state(1.0))
    assert p.see(1.05) is None
    p.add(state(1.02, trial=3))
    assert p.see(1.1).trial == 2  # the state at 1.0 s, not yet the one at 1.02 s
    assert p.see(1.13).trial == 3
    p.add(state(1.2, trial=None))  # between runs: nothing new to see
    assert p.see(1.4).trial == 3


def test_distances_are_seen_with_noise_that_grows_with_the_distance():
    traits = Traits.for_operator(0)
    looks = [seen(state(1.0), seed) for seed in range(400)]
    gaps = np.array([o.gaps_m for o in looks])
    assert gaps.mean(axis=0) == pytest.approx([0.02, 0.03, 0.04], abs=0.002)
    sd = gaps.std(axis=0)
    assert sd[0] < sd[2] and sd[0] == pytest.approx(
        traits.gap_noise_m + 0.02 * traits.gap_weber, rel=0.2
    )
    assert np.mean([o.finger_speed_rad_s for o in looks]) == pytest.approx(1.5, rel=0.2)
    assert all(o.gaps_m.min() >= 0 for o in looks)
