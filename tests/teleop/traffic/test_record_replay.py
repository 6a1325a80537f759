"""A session recorded with `teleop record` replays into a new decoder with the same output."""

import signal
from collections import Counter

import pytest

from common.keys import KeySpace
from common.mcap_log import read_mcap
from common.messages import EmgFrame, SubspacePoint
from common.subspace import SubspaceMap
from services.decoder.methods.base import fit_recording
from services.decoder.methods.hybrid import HybridMethod
from services.emg_source.simulated_operator.scenarios import training_protocol
from services.emg_source.simulated_operator.session_file import record_synthetic
from tests.conftest import wait_for

# every hop blocks instead of dropping, and the comparison does not depend on timing: this runs
# beside the other tests, not in the real-time pass
KEYS = KeySpace()


@pytest.fixture(scope="module")
def small_model(tmp_path_factory, human):
    rec = record_synthetic(human, training_protocol(minutes=1.0), seed=5)
    method = HybridMethod(
        n_trees=20, krr_max_samples=400, cv_folds=3, krr_alphas=(0.1, 1.0), krr_gammas=(0.03, 0.1)
    )
    model = fit_recording(method, rec, SubspaceMap.for_hand(human))
    return model.save(tmp_path_factory.mktemp("m") / "model.npz")


def wait_alive(session, names, timeout=60):
    def alive() -> set[str]:
        return {str(r.ok.key_expr).split("/")[-2] for r in session.liveliness().get(
            KEYS.alive_of()) if r.ok}  # fmt: skip

    wait_for(lambda: set(names) <= alive(), timeout, f"{names} never came up")


def stop(proc):
    proc.send_signal(signal.SIGINT)
    assert proc.wait(20) == 0


def by_source(path):
    return {
        m.message.source_seq: m.message
        for m in read_mcap(path)
        if isinstance(m.message, SubspacePoint)
    }


@pytest.mark.slow
def test_replayed_session_gives_the_live_decoder_output(
    router, session, spawn, small_model, tmp_path
):
    live, again = tmp_path / "live.mcap", tmp_path / "again.mcap"
    seen = Counter()
    for key in (KEYS.emg, KEYS.subspace):
        session.declare_subscriber(key, lambda s, k=key: seen.update([k]))
    probe = session.declare_publisher(KEYS.subspace)  # matches once the recorder subscribes
    # a session recorded to compare with: block instead of dropping, so no frame is lost
    lossless = ["--connect", router, "--congestion", "block"]
    decoder = spawn("run", "decoder", "--model", str(small_model), *lossless)
    recorder = spawn("record", str(live), KEYS.emg, KEYS.subspace, "--connect", router)
    wait_alive(session, ["decoder"])
    wait_for(lambda: probe.matching_status.matching, 60, "the recorder never subscribed")
    source = spawn("run", "emg_source", "--scenario", "grasp", "--seed", "3", *lossless)
    assert source.wait(60) == 0
    wait_for(lambda: seen[KEYS.subspace] == seen[KEYS.emg] > 0, 60, "the decoder fell behind")
    stop(recorder)
    stop(decoder)

    fresh = spawn("run", "decoder", "--model", str(small_model), *lossless, "--instance", "fresh")
    recorder = spawn("record", str(again), KEYS.subspace, "--connect", router)
    wait_alive(session, ["decoder"])
    wait_for(lambda: probe.matching_status.matching, 60, "the second recorder never subscribed")
    before = seen[KEYS.subspace]
    # as fast as the decoder takes it: the output must not depend on the pace
    replay = spawn("replay", str(live), "--only", KEYS.emg, "--speed", "0", "--connect", router)
    assert replay.wait(60) == 0
    wait_for(lambda: seen[KEYS.subspace] - before == seen[KEYS.emg] // 2, 60, "replay not decoded")
    stop(recorder)
    stop(fresh)

    emg = [m for m in read_mcap(live) if isinstance(m.message, EmgFrame)]
    first, second = by_source(live), by_source(again)
    assert len(emg) > 1500 and len(first) == len(emg) == len(second)
    for seq, msg in first.items():
        other = second[seq]
        assert (other.psi, other.mode, other.gesture) == (msg.psi, msg.mode, msg.gesture), seq
    assert {m.mode for m in first.values()} >= {"normal", "closing"}
