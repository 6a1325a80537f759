"""`teleop experiment` end to end, short: one simulated novice picks and places the can with
the dataglove (no model to train) and with Method 1 (trained on its own synthetic session),
each through emg_source, decoder, mapper and robot_bridge over a real router, in lockstep
simulated time; the table, the chart and the CSV are written. In process, with its operator
constants perturbed: the reruns and whether the result holds are reported."""

import argparse
import csv
import json
import subprocess

import pytest

from services.decoder.node import DEFAULT_STATE_DELAY_S
from services.emg_source.simulated_operator.operator_constants import OperatorModel
from services.robot_bridge.sim.node import ARMS
from teleop.study.experiment import stall_state_delay_s, train_models
from teleop.study.in_process_study import SessionJob
from teleop.study.plan import STUDY_ARMS
from tests.conftest import free_port, teleop


@pytest.mark.slow
def test_a_short_study_runs_end_to_end(tmp_path):
    out = tmp_path / "study"
    argv = teleop(
        "experiment", "--operators", "1", "--methods", "glove,hybrid", "--objects", "can",
        "--trial-timeout", "90", "--training-minutes", "1", "--out", str(out),
        "--port", str(free_port()), "--frames",
    )  # fmt: skip
    run = subprocess.run(argv, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    rows = list(csv.DictReader((out / "trials.csv").open()))
    assert sorted(r["method"] for r in rows) == ["glove", "hybrid"]
    for r in rows:
        assert r["object"] == "can" and r["operator"] == "0"
        assert 0 < float(r["time_s"]) <= 90
        if r["success"] == "True":
            assert int(r["tries"]) >= 1
    table = json.loads((out / "table.json").read_text())
    assert [m["method"] for m in table["methods"]] == ["hybrid", "glove"]  # the paper's order
    assert "in the paper" in table["ordering"]
    text = (out / "table.md").read_text()
    assert "37.6 +- 3.8" in text and "## Per object category" in text
    assert "the paper" in text and "| reaction_s |" in (out / "operator_model.md").read_text()
    assert "practice" in (out / "trials" / "o0_glove.jsonl").read_text()
    # the glove session decoded with the operator's own calibration, made before the sessions
    calibration = out / "models" / "o0_glove_calibration.json"
    assert json.loads(calibration.read_text())["operator"] == "simulated operator 0"
    assert (out / "times_per_object.png").stat().st_size > 1000
    assert any((out / "frames").rglob("*.png"))
    # the study's default rig: the SDH on the paper's arm
    assert table["run"]["arm"] == "sawyer" and "the Rethink Sawyer" in text
    bridge_log = (out / "logs" / "o0_glove" / "robot_bridge.log").read_text()
    assert "the SDH on the sawyer" in bridge_log, bridge_log[-2000:]
    for service in ("emg_source", "decoder", "mapper", "robot_bridge"):
        log = (out / "logs" / "o0_hybrid" / f"{service}.log").read_text()
        assert "rejected': 0" in log and "errors': 0" in log, log[-2000:]
    # Method 1 decoded each frame with the robot state of its own instant, none cut short
    assert "state_waits_cut': 0" in (out / "logs" / "o0_hybrid" / "decoder.log").read_text()


def test_the_models_are_made_by_the_runs_person_and_not_reused_for_another(tmp_path):
    """An operator's glove calibration (as its training sessions) is made by the person the
    run's constants describe: four times the glove's noise reads four times as noisy; models
    made for other constants are not reused."""
    args = argparse.Namespace(seed=0, paper=False, training_minutes=1.0)
    typical = OperatorModel()
    noisy = OperatorModel({"glove_noise_rad": 4 * typical.values["glove_noise_rad"]})
    made = [
        train_models(args, tmp_path / k, m, [0], ["glove"])
        for k, m in [("a", typical), ("b", noisy)]
    ]
    calm, rough = (json.loads(m[(0, "glove")].read_text())["noise_rad"] for m in made)
    assert all(rough[pose] / calm[pose] == pytest.approx(4.0, rel=0.1) for pose in calm)
    again = train_models(args, tmp_path / "a", typical, [0], ["glove"])
    assert again == made[0]
    with pytest.raises(SystemExit, match="made for other operator constants"):
        train_models(args, tmp_path / "a", noisy, [0], ["glove"])


def test_the_study_offers_every_arm_of_the_simulated_rig_the_paper_s_first():
    assert set(STUDY_ARMS) == set(ARMS) and STUDY_ARMS[0] == "sawyer"
    assert SessionJob(operator=0, method="glove", objects="can", seed=0).arm == "sawyer"


def test_lockstep_sessions_decode_with_the_decoders_default_state_delay():
    """What `teleop experiment` passes as --state-delay, from the bridge's and the source's
    settings, is what the decoder's help gives as its default for those settings."""
    assert stall_state_delay_s() == pytest.approx(DEFAULT_STATE_DELAY_S)


CALIBRATION = "o0_glove_calibration.json"


@pytest.mark.slow
def test_an_in_process_study_reports_whether_it_holds_under_perturbation(tmp_path):
    out = tmp_path / "study"
    argv = teleop(
        "experiment", "--in-process", "--operators", "1", "--methods", "glove",
        "--objects", "can", "--trial-timeout", "40", "--practice", "0", "--out", str(out),
        "--perturb", "0.3", "--perturb-runs", "2", "--arm", "iiwa",
    )  # fmt: skip
    run = subprocess.run(argv, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    report = json.loads((out / "perturbation.json").read_text())
    assert report["runs"] == 2 and report["ranking"] == ["glove"] and report["ranking_holds"]
    assert "Perturbed operator constants" in (out / "table.md").read_text()
    assert json.loads((out / "table.json").read_text())["run"]["arm"] == "iiwa"
    for k in ("1", "2"):
        values = json.loads((out / "perturbed" / k / "operator_constants.json").read_text())
        base = json.loads((out / "operator_constants.json").read_text())
        ratios = [values[c] / base[c] for c in base if base[c]]
        assert all(0.7 <= r <= 1.3 for r in ratios) and max(ratios) > 1.05
        assert values["grasp_height_m"] == base["grasp_height_m"]  # the rig's, not perturbed
        # the perturbed person calibrated the glove (as it trains a model) on its own
        calibration = json.loads((out / "perturbed" / k / "models" / CALIBRATION).read_text())
        assert (
            calibration["poses"] != json.loads((out / "models" / CALIBRATION).read_text())["poses"]
        )
    assert len(list(csv.DictReader((out / "trials.csv").open()))) == 1


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--methods", "hybrid,telepathy"], "--methods hybrid,telepathy"),
        (["--methods", "pca,pca"], "distinct"),
        (["--objects", "can,anvil"], "unknown objects ['anvil']"),
        (["--operators", "0"], "must be positive"),
        (["--gui"], "--gui needs a display"),
        (["--perturb", "1.5"], "--perturb must be in [0, 1)"),
        (["--arm", "ur5"], "--arm: invalid choice: 'ur5'"),
        (["--objects", "can", "--practice", "3"], "--practice 3: choose 0 to 1"),
        (["--in-process", "--frames"], "--gui and --frames need the services"),
        (["--operator-constants", "/nonexistent.json"], "not a JSON file"),
    ],
)
def test_bad_arguments_say_what_is_wrong(tmp_path, monkeypatch, capsys, args, message):
    from teleop.study.experiment import main

    for var in ("DISPLAY", "WAYLAND_DISPLAY"):
        monkeypatch.delenv(var, raising=False)
    with pytest.raises(SystemExit) as exc:
        main(["--out", str(tmp_path), "--port", str(free_port()), *args])
    said = capsys.readouterr().err + str(exc.value.code)
    assert exc.value.code not in (0, None) and message in said, said
