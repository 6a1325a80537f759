"""The operator's constants: one table with meaning and source, drawn per operator,
perturbed for the sensitivity check, saved and loaded, improved by practice."""

import json
from dataclasses import fields

import pytest

from services.emg_source.simulated_operator.operator import GRASP_SHAPES
from services.emg_source.simulated_operator.operator_constants import (
    CLOSED_HAND,
    CONSTANTS,
    OperatorModel,
    Traits,
    constants_table,
)


def test_every_constant_has_a_meaning_a_unit_and_a_source():
    assert {f.name for f in fields(Traits)} == set(CONSTANTS)
    for name, c in CONSTANTS.items():
        assert c.meaning and c.unit and c.source, name
        assert c.value >= 0 and 0 <= c.between < 1, name
    table = constants_table()
    assert all(f"| {name} |" in table for name in CONSTANTS)


def test_operators_differ_within_their_spread_and_are_reproducible():
    a, b = Traits.for_operator(0), Traits.for_operator(1)
    assert a == Traits.for_operator(0) and a != b
    for name, c in CONSTANTS.items():
        lo, hi = c.value * (1 - c.between), c.value * (1 + c.between)
        assert lo - 1e-12 <= getattr(a, name) <= hi + 1e-12, name


def test_a_perturbed_model_moves_every_constant_within_the_fraction():
    base = OperatorModel()
    other = base.perturbed(0.3, seed=1)
    ratios = [other.values[k] / base.values[k] for k in CONSTANTS if not CONSTANTS[k].rig]
    assert all(0.7 <= r <= 1.3 for r in ratios) and len(set(ratios)) == len(ratios)
    rig = [k for k, c in CONSTANTS.items() if c.rig]
    assert "grasp_height_m" in rig and all(other.values[k] == base.values[k] for k in rig)
    assert other.values == base.perturbed(0.3, seed=1).values
    assert other.traits(0) != base.traits(0)
    with pytest.raises(ValueError, match="not in"):
        base.perturbed(1.5, seed=0)


def test_constants_are_saved_and_loaded_and_bad_files_say_why(tmp_path):
    path = tmp_path / "c.json"
    OperatorModel({"reaction_s": 0.5}).save(path)
    assert OperatorModel.load(path).values["reaction_s"] == 0.5
    path.write_text(json.dumps({"telepathy": 1.0}))
    with pytest.raises(ValueError, match="unknown operator constants \\['telepathy'\\]"):
        OperatorModel.load(path)
    path.write_text("{not json")
    with pytest.raises(ValueError, match="not a JSON file"):
        OperatorModel.load(path)
    path.write_text(json.dumps({"reaction_s": -1}))
    with pytest.raises(ValueError, match="reaction_s = -1"):
        OperatorModel.load(path)


def test_practice_makes_it_steadier_down_to_a_floor():
    novice = Traits.for_operator(0)
    some = novice.practised(task_trials=13, method_trials=5)
    assert some.wrong_gesture_p < novice.wrong_gesture_p and some.reaction_s < novice.reaction_s
    assert some.motor_noise_m < novice.motor_noise_m
    lots = novice.practised(10_000, 10_000)
    assert lots.reaction_s == pytest.approx(novice.reaction_s * novice.practice_floor)
    assert novice.practised(0, 0) == novice


def test_the_grasps_amounts_are_constants_perturbed_with_the_others():
    typical = Traits.for_operator(0)
    assert typical.grasp_spread("precision") == pytest.approx(2 / 3)
    assert typical.closed_hand("pinch") == CLOSED_HAND["pinch"]
    model = OperatorModel().perturbed(0.3, seed=4)
    moved = model.traits(0)
    assert moved.closed_hand("power")[2] == pytest.approx(model.values["power_curl"])
    assert moved.closed_hand("power")[:2] == CLOSED_HAND["power"][:2]  # a fist stays a fist
    assert moved.grasp_spread("precision") == pytest.approx(model.values["precision_spread"])
    wide = OperatorModel({"pinch_spread": 1.3, "pinch_curl": 1.2}).traits(0)
    assert (
        wide.grasp_spread("pinch") == 1.0 and wide.closed_hand("pinch")[2] == 1.0
    )  # as far as it goes
    assert "| precision | 0.67 | (0.60, 0.05, 0.45) |" in constants_table()


def test_the_grasp_poses_are_constants_perturbed_with_the_others():
    typical = Traits.for_operator(0)
    for grasp in GRASP_SHAPES:
        assert tuple(typical.grasp_shape(grasp)) == pytest.approx(GRASP_SHAPES[grasp])
    model = OperatorModel().perturbed(0.3, seed=4)
    moved = model.traits(0)
    pose = [model.values[f"precision_pose_{part}"] for part in ("spread", "size", "curl")]
    assert moved.grasp_shape("precision") == pytest.approx(pose)
    assert moved.hand_dynamics().grasp_shape("precision") == pytest.approx(pose)
    assert "| pinch | 1.00 | (0.10, 0.00, 0.50) | (0.10, 0.30, 0.75) |" in constants_table()
