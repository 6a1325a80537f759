"""`teleop evaluate --recalibrate K`: a model of one day scored on later days of the band put
on again, on files in the long-term armband dataset's layout (and on the real ones when
../shared has them)."""

import json
import subprocess

import pytest

from fakes.long_term_armband import write_day
from tests.conftest import ROOT, teleop

LONG_TERM = ROOT.parent / "shared" / "data" / "kanoga_longterm" / "data"
CLASSES = ["--classes", "rest=1,spread=2,contraction=3"]


def run(*args):
    res = subprocess.run(teleop("evaluate", *args), capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    return res


@pytest.fixture(scope="module")
def subject(human, tmp_path_factory):
    """Day 1; day 2 the band turned by two electrodes; day 3 at day 1's place. Segments of
    3 s: a trial (one segment of each motion) then lasts 9 s, near the real dataset's 12 s."""
    folder = tmp_path_factory.mktemp("sub1")
    for day, turn in ((1, 0), (2, 2), (3, 0)):
        write_day(folder, human, day, turn, segment_s=3.0)
    return folder


def test_later_days_in_four_columns_with_the_turn_found(subject, tmp_path):
    out = tmp_path / "sessions.json"
    res = run("--subjects", str(subject), *CLASSES, "--recalibrate", "4.5", "--json", str(out))
    assert "Cross-session" in res.stdout and "same session" in res.stdout
    table = json.loads(out.read_text())["cross_session"][subject.name]
    turned, same = table["sessions"]
    assert table["tests"][0].endswith("day2") and table["classes"] == ["contraction", "normal",
                                                                         "spread"]  # fmt: skip
    assert turned["rotation_electrodes"] == 2 and same["rotation_electrodes"] == 0
    assert turned["recalibration_s"] == pytest.approx(4.5, abs=0.01)
    # turning the band costs accuracy that the rotation and the recalibration win back
    assert turned["as_is"] < turned["rotation_corrected"] - 0.1
    assert turned["recalibrated"] >= turned["rotation_corrected"] - 0.02
    assert turned["stale"] and not same["stale"]
    assert not any(table["same_session_stale"]) and table["same_session"] > 0.9


def test_a_known_turn_is_checked_and_bad_settings_are_refused(subject, tmp_path):
    out = tmp_path / "turned.json"
    run("--train", str(subject / "day1"), "--test", str(subject / "day3"), *CLASSES,
        "--recalibrate", "4.5", "--turn", "-3", "--json", str(out))  # fmt: skip
    row = json.loads(out.read_text())["cross_session"]["subject"]["sessions"][0]
    assert row["rotation_known"] == -3 == row["rotation_electrodes"]
    res = subprocess.run(
        teleop("evaluate", "--subjects", str(subject), *CLASSES, "--recalibrate", "0"),
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert res.returncode != 0 and "--recalibrate 0" in res.stderr


@pytest.mark.slow
@pytest.mark.skipif(not LONG_TERM.is_dir(), reason="../shared/data/kanoga_longterm is absent")
def test_real_re_worn_days_recalibrated_beat_the_unadapted_model(tmp_path):
    out = tmp_path / "real.json"
    day = LONG_TERM / "sub1"
    motions = "rest=1,flexion=2,extension=3,radial=4,ulnar=5,pronation=6,supination=7,close=8"
    run("--train", str(day / "day1"), "--test", str(day / "day3"), "--classes", motions,
        "--recalibrate", "12", "--json", str(out))  # fmt: skip
    row = json.loads(out.read_text())["cross_session"]["subject"]["sessions"][0]
    # day 3 is a shifted placement (the dataset's "O"): the unadapted model loses accuracy
    assert row["recalibrated"] > max(row["as_is"], row["fresh"]) and row["stale"]


def test_a_session_of_one_repetition_is_held_out_by_thirds_of_each_class(libemg_dir, tmp_path):
    """LibEMG's real Myo recordings: trained on repetition 0, its same-session accuracy is
    scored on a third of each class at a time, and the same band raises no alarm."""
    out = tmp_path / "myo.json"
    run("--train", str(libemg_dir), "--train-reps", "0", "--test-reps", "1", "--classes",
        "rest=2,open=1,close=0", "--recalibrate", "3", "--json", str(out))  # fmt: skip
    table = json.loads(out.read_text())["cross_session"]["subject"]
    assert table["same_session"] > 0.8 and len(table["same_session_stale"]) == 3
    assert not any(table["same_session_stale"])
    assert table["sessions"][0]["as_is"] > 0.9 and not table["sessions"][0]["stale"]
