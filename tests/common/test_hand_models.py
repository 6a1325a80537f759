"""Every bundled hand model: properties of the mapping into and out of T (hypothesis)."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from common.hand_model import HandModelError, available_hands, load_hand
from common.subspace import SubspaceMap

MODELS = sorted({p.stem for p in available_hands().values()})
MAPS = {name: SubspaceMap.for_hand(load_hand(name)) for name in MODELS}
unit = st.floats(0.0, 1.0)


def pose(sm: SubspaceMap, fractions) -> np.ndarray:
    m = sm.model
    return m.lower_rad + np.asarray(fractions[: m.dof]) * (m.upper_rad - m.lower_rad)


def test_at_least_four_robot_hands_and_two_gloves():
    kinds = [MAPS[n].model.kind for n in MODELS]
    assert kinds.count("robot") >= 4 and kinds.count("human") >= 2
    assert {"human_cyberglove22", "human_cyberglove15", "schunk_sdh", "parallel_jaw"} <= set(MODELS)


@pytest.mark.parametrize("name", MODELS)
@settings(max_examples=60, deadline=None)
@given(fr=st.lists(unit, min_size=22, max_size=22))
def test_round_trip_is_the_projection_onto_the_span(name, fr):
    sm = MAPS[name]
    m = sm.model
    q = pose(sm, fr)
    projected = m.origin_rad + (q - m.origin_rad) @ m.A @ m.A.T
    expected = np.clip(projected, m.lower_rad, m.upper_rad)
    np.testing.assert_allclose(sm.from_subspace(sm.to_subspace(q)), expected, atol=1e-9)


@pytest.mark.parametrize("name", MODELS)
@settings(max_examples=60, deadline=None)
@given(psi=st.lists(st.floats(-3, 3), min_size=3, max_size=3))
def test_out_of_t_always_within_joint_limits(name, psi):
    sm = MAPS[name]
    q = sm.from_subspace(np.array(psi))
    assert np.all(q >= sm.model.lower_rad - 1e-12) and np.all(q <= sm.model.upper_rad + 1e-12)


@pytest.mark.parametrize("name", MODELS)
@settings(max_examples=40, deadline=None)
@given(axis=st.integers(0, 2), step=st.floats(0.01, 0.1))
def test_each_axis_moves_its_joints_in_the_stated_direction(name, axis, step):
    sm = MAPS[name]
    a = sm.model.A[:, axis]
    q0 = sm.from_subspace(np.zeros(3))
    psi = np.zeros(3)
    psi[axis] = step
    up, down = sm.from_subspace(psi), sm.from_subspace(-psi)
    moved = np.sign(np.round(up - down, 12))
    free = (q0 > sm.model.lower_rad) & (q0 < sm.model.upper_rad)
    np.testing.assert_array_equal(moved[a == 0], 0)  # other joints stay
    for j in np.flatnonzero(a != 0):
        if free[j]:
            assert moved[j] == np.sign(a[j]), (name, sm.model.joint_names[j])
        else:  # at a limit the joint may only move away from it, in the stated direction
            assert moved[j] in (0, np.sign(a[j]))


def test_a_hand_without_an_axis_still_maps():
    sm = MAPS["parallel_jaw"]
    assert sm.ranges_rad[0] == 0 and sm.ranges_rad[2] == 0
    np.testing.assert_allclose(sm.from_subspace(np.array([0.7, 0.0, 0.7])), [0.0])
    assert sm.from_subspace(np.array([0.0, -1.0, 0.0]))[0] == pytest.approx(0.8)
    assert sm.to_subspace(np.array([0.4]))[[0, 2]].tolist() == [0.0, 0.0]


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda d: d.update(units="furlongs"), "units"),
        (lambda d: d["joints"][0].update(min=100), "is not below max"),
        (lambda d: d.update(origin=[500] * 7), "outside"),
        (lambda d: d.update(origin=[0, 0]), "origin has 2 values"),
        (lambda d: d["axes"].update(twist={"knuckle": 1}), "axes"),
        (lambda d: d["axes"]["size"].update(f1_prox=2), "axes"),
    ],
)
def test_invalid_files_are_refused_with_the_reason(tmp_path, change, message):
    data = json.loads(available_hands()["schunk_sdh"].read_text())
    change(data)
    path = tmp_path / "hand.json"
    path.write_text(json.dumps(data))
    with pytest.raises(HandModelError, match=message):
        load_hand(path)
