"""Method 1 updated for a new donning from 15 s of it: the band's turn found and undone, the
classifier grown again, the staleness monitor advising on the turned band and quiet on the
same one; the updated model is a normal model file that says what it was updated from."""

import numpy as np
import pytest

from common.subspace import SubspaceMap
from services.decoder.artifact import ArtifactError
from services.decoder.methods.base import fit_recording, update_recording
from services.decoder.methods.hybrid import HybridMethod
from services.decoder.node import attach
from services.decoder.staleness import DEFAULT_RATIO
from services.emg_source.simulated_operator.scenarios import (
    recalibration_protocol,
    training_protocol,
)
from services.emg_source.simulated_operator.session_file import record_synthetic
from tests.memory import Rig

TURN = 2


@pytest.fixture(scope="module")
def model(human):
    rec = record_synthetic(human, training_protocol(minutes=1.0), operator=2, seed=21)
    return fit_recording(HybridMethod(), rec, SubspaceMap.for_hand(human))


@pytest.fixture(scope="module")
def turned(human):
    """A test session of the band put on again turned by TURN electrodes."""
    return record_synthetic(human, training_protocol(minutes=1.0), operator=2, seed=22,
                            band_turn=TURN)  # fmt: skip


def decode(method, rec):
    """Gesture accuracy and the staleness monitor after decoding ``rec`` as live."""
    step = method.stepper()
    gestures = [step.step(rec.emg[i : i + 2]).gesture for i in range(0, len(rec.emg), 2)]
    truth = np.array(rec.label_names)[rec.labels][::2]
    return float((np.array(gestures) == truth).mean()), step.staleness.status()


def test_an_update_finds_the_turn_and_brings_the_accuracy_back(model, turned, human, tmp_path):
    short = record_synthetic(human, recalibration_protocol(), operator=2, seed=23, band_turn=TURN)
    assert short.duration_s == pytest.approx(15.0)
    lines = []
    new = update_recording(model, short, lines.append)
    assert any(f"turned +{TURN} electrodes" in line for line in lines)
    before, stale = decode(model, turned)
    after, fresh = decode(new, turned)
    assert after > before + 0.05 and after > 0.9
    assert stale.state == "advised" and fresh.state == "ok"
    # a normal model file, which says what it was updated from
    path = new.save(tmp_path / "updated.npz")
    loaded = HybridMethod.load(path)
    assert loaded.anchor_.rotation == TURN and loaded.updates_[0]["rotation_electrodes"] == TURN
    assert loaded.updates_[0]["seconds"] == pytest.approx(15.0)
    assert len(loaded.updates_[0]["electrode_gains"]) == 8 and loaded.anchor_.gain.shape == (8,)
    assert decode(loaded, turned)[0] == pytest.approx(after)
    assert model.anchor_.rotation == 0  # the original is left as it was


def test_the_same_donning_raises_no_alarm(model, human):
    same = record_synthetic(human, training_protocol(minutes=1.0), operator=2, seed=24)
    accuracy, status = decode(model, same)
    assert accuracy > 0.9 and status.state == "ok"
    assert status.confidence > DEFAULT_RATIO * model.anchor_.confidence


def test_the_decoder_status_says_when_to_recalibrate(model, turned):
    rig = Rig()
    rt = rig.runtime("decoder")
    node = attach(rt, model, model.stepper())
    for i in range(0, len(turned.emg), 2):
        node.stepper.step(turned.emg[i : i + 2])
    node.report_donning()
    assert rt.info["band_rotation_electrodes"] == 0
    assert "recalibration advised" in rt.info["recalibrate"] and "confidence" in rt.info["donning"]
    assert rt.info["input_levels"].endswith("of its session's") and rt.info["calibrated_h_ago"] < 1


def test_updates_that_cannot_be_made_say_why(model, human, tmp_path):
    short = record_synthetic(human, recalibration_protocol(), operator=2, seed=25)
    with pytest.raises(ValueError, match="channels"):
        model.update(short.emg[:, :4], labels=short.labels, label_names=short.label_names)
    with pytest.raises(ValueError, match="not the model's"):
        model.update(short.emg, labels=short.labels, label_names=("normal", "fist", "spread"))
    # a model file written before anchors existed: no rows to keep
    arrays, header = model.to_arrays()
    old = HybridMethod.from_arrays({k: v for k, v in arrays.items() if "anchor" not in k}, header)
    with pytest.raises(ValueError, match="train it again"):
        update_recording(old, short)
    # an edited anchor is refused like any edited array
    path = model.save(tmp_path / "m.npz")
    data = dict(np.load(path))
    data["anchor_rotation"] = np.array(3, np.int16)
    np.savez(path, **data)
    with pytest.raises(ArtifactError, match="digest"):
        HybridMethod.load(path)
