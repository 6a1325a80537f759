"""A replayed recording whose channel count the running decoder's model does not take: the
decoder refuses its frames, and both the source and `teleop ps` say so (real router and
processes)."""

import json
import subprocess

import pytest

from common.codec import decode_any
from common.keys import KeySpace
from common.method_registry import method_class
from common.subspace import SubspaceMap
from services.decoder.methods.base import fit_recording
from services.emg_source.simulated_operator.forward_model import AMPLIFIERS
from services.emg_source.simulated_operator.scenarios import training_protocol
from services.emg_source.simulated_operator.session_file import record_synthetic
from tests.conftest import teleop, wait_for

pytestmark = pytest.mark.realtime


@pytest.mark.slow
def test_a_mismatched_replay_is_reported_by_the_source_and_ps(
    router, session, spawn, human, tmp_path
):
    myo = record_synthetic(human, training_protocol(0.5), seed=3)
    method = method_class("hybrid")(n_trees=5, krr_max_samples=200, cv_folds=2)
    model = fit_recording(method, myo, SubspaceMap.for_hand(human)).save(tmp_path / "m.npz")
    other = record_synthetic(human, training_protocol(0.5), seed=4, amplifier=AMPLIFIERS["int16"])
    recording = other.save(tmp_path / "sixteen.mcap")
    problems: dict[str, str] = {}

    def on_status(sample):
        st = decode_any(bytes(sample.payload), str(sample.encoding))
        if "problem" in st.info:
            problems[st.service] = str(st.info["problem"])

    keys = KeySpace()
    session.declare_subscriber(f"{keys.root}/status/*", on_status)
    spawn("run", "decoder", "--model", str(model), "--connect", router)
    spawn("run", "emg_source", "--source", "replay", "--file", str(recording),
          "--after", "decoder", "--connect", router)  # fmt: skip
    wait_for(lambda: {"decoder", "emg_source"} <= set(problems), 60, "both to report it")
    assert "expects 8 channels (this stream has 16)" in problems["emg_source"]
    assert "1000 Hz" in problems["emg_source"]
    assert "refusing EMG frames: frame has 16 channels, the model 8" in problems["decoder"]

    def ps_notes():
        out = subprocess.run(
            teleop("ps", "--json", "--connect", router), capture_output=True, text=True, timeout=30
        )
        notes = {r["service"]: r.get("note") or "" for r in json.loads(out.stdout or "[]")}
        return "expects 8 channels" in notes.get("emg_source", "") and notes

    notes = wait_for(ps_notes, 30, "teleop ps to show the mismatch")
    assert "refusing EMG frames" in notes["decoder"]
