"""`teleop methods` lists every installed method from its card."""

import json

from teleop import methods


def test_lists_every_method_with_its_card(capsys):
    assert methods.main([]) == 0
    text = capsys.readouterr().out
    for name in ("hybrid", "pca", "matrone", "pose_force", "glove"):
        assert f"\n{name} " in f"\n{text}"
    assert "to close the robot hand: spread until the robot's fingers are turned" in text
    assert methods.main(["--json"]) == 0
    cards = {c["name"]: c for c in json.loads(capsys.readouterr().out)}
    assert cards["hybrid"]["training_scenario"] == "training"
    assert cards["pose_force"]["instructions"]["close"] == [["pose relax", "firm"]]
