"""Overload: the whole pipeline (source, decoder, mapper, robot bridge as processes on a real
router) with three CPU hogs on every core (with the EMG published with congestion control
DROP, as before, frames were lost here). No EMG frame is lost on its way to the decoder (EMG is
published with congestion control BLOCK and queued whole), while robot states and commands may
be replaced by their newest value; every service's status shows its queue's depth and drops."""

import os
import subprocess
import sys
import threading

import pytest

from common.codec import decode_any
from common.keys import KeySpace
from common.method_registry import method_class
from common.subspace import SubspaceMap
from services.decoder.methods.base import fit_recording
from services.emg_source.simulated_operator.scenarios import training_protocol
from services.emg_source.simulated_operator.session_file import record_synthetic
from tests.conftest import wait_for

pytestmark = [pytest.mark.realtime, pytest.mark.slow]
HOG = "while True:\n    pass"
HOGS_PER_CORE = 3


@pytest.fixture
def hogs():
    procs = [
        subprocess.Popen([sys.executable, "-c", HOG])
        for _ in range(HOGS_PER_CORE * (os.cpu_count() or 2))
    ]
    yield procs
    for p in procs:
        p.kill()
        p.wait()


def test_with_every_core_busy_no_emg_frame_is_lost(router, session, spawn, human, tmp_path, hogs):
    rec = record_synthetic(human, training_protocol(0.5), seed=3)
    method = method_class("hybrid")(n_trees=10, krr_max_samples=300, cv_folds=2)
    model = fit_recording(method, rec, SubspaceMap.for_hand(human)).save(tmp_path / "m.npz")
    keys = KeySpace()
    lock = threading.Lock()
    emg_seqs: list[int] = []
    decoded: set[int] = set()
    status: dict[str, object] = {}

    def on(where, sample):
        msg = decode_any(bytes(sample.payload), str(sample.encoding))
        with lock:
            if where == "emg":
                emg_seqs.append(msg.seq)
            elif where == "psi":
                decoded.add(msg.source_seq)
            else:
                status[msg.service] = msg

    session.declare_subscriber(keys.emg, lambda s: on("emg", s))
    session.declare_subscriber(keys.subspace, lambda s: on("psi", s))
    session.declare_subscriber(f"{keys.root}/status/*", lambda s: on("status", s))
    for name, args in [
        ("robot_bridge", []),
        ("mapper", []),
        ("decoder", ["--model", str(model)]),
    ]:
        spawn("run", name, *args, "--connect", router)
    source = spawn("run", "emg_source", "--scenario", "grasp", "--after",
                   "robot_bridge,mapper,decoder", "--connect", router)  # fmt: skip
    assert source.wait(300) == 0
    wait_for(lambda: "emg_source" in status and status["emg_source"].uptime_s > 0, 30, "status")
    with lock:
        sent = sorted(set(emg_seqs))
    assert len(sent) > 1500 and sent == list(range(len(sent))), "the source skipped frames"

    def all_decoded():
        with lock:
            return decoded >= set(sent)

    wait_for(all_decoded, 120, "every EMG frame decoded")
    dec = wait_for(lambda: status.get("decoder"), 30, "the decoder's status")
    assert dec.counters.get("gaps", 0) == 0 and dec.counters["rejected"] == 0
    assert dec.counters["queue_dropped"] == 0 and dec.info["queue_peak"] >= 1
    assert all("queue_depth" in st.info and "queue_replaced" in st.counters
               for st in status.values())  # fmt: skip
