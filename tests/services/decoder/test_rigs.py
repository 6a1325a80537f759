"""One decoder process serving several rigs: each rig's frames decoded with its own model and
stream state, published on its own keys, with its own liveliness and heartbeat."""

import signal
import threading

import numpy as np
import pytest

from common.codec import decode_any
from common.method_registry import method_class
from tests.conftest import wait_for
from tests.services.decoder.methods.test_base import PLUGIN

pytestmark = pytest.mark.realtime


@pytest.mark.slow
def test_one_decoder_serves_two_rigs_each_with_its_model(router, session, spawn, tmp_path):
    shared, own = tmp_path / "shared.npz", tmp_path / "own.npz"
    for path, psi in ((shared, [0.2, 0.4, 0.6]), (own, [0.7, 0.5, 0.3])):
        method_class(PLUGIN)().fit(np.zeros((4, 8)), np.tile(psi, (4, 1))).save(path)
    got: dict[str, list] = {"emg": [], "subspace": [], "status": []}
    lock = threading.Lock()

    def keep(sample):
        msg = decode_any(sample.payload.to_bytes(), str(sample.encoding))
        key = str(sample.key_expr).split("/")
        with lock:
            got["status" if key[2] == "status" else key[2]].append((key[1], msg))

    for topic in ("emg", "subspace", "status/decoder"):
        session.declare_subscriber(f"teleop/*/{topic}", keep)
    spawn("run", "decoder", "--method", PLUGIN, "--trust", "--model", str(shared),
          "--rigs", "left,right", "--rig-model", f"right={own}", "--connect", router)  # fmt: skip
    sources = {
        rig: spawn(
            "run",
            "emg_source",
            "--rig",
            rig,
            "--seed",
            str(i),
            "--connect",
            router,
            "--after",
            "decoder",
        )  # fmt: skip
        for i, rig in enumerate(("left", "right"))
    }

    def of(topic, rig):
        with lock:
            return [m for r, m in got[topic] if r == rig]

    def counts():
        return [len(of("subspace", r)) for r in ("left", "right")]

    wait_for(lambda: min(counts()) >= 100, 60, lambda: f"100 points per rig, got {counts()}")
    assert {tuple(p.psi) for p in of("subspace", "left")} == {(0.2, 0.4, 0.6)}
    assert {tuple(p.psi) for p in of("subspace", "right")} == {(0.7, 0.5, 0.3)}
    for rig in ("left", "right"):
        frames = {f.seq: f.stamp_ns for f in of("emg", rig)}
        points = of("subspace", rig)
        assert all(frames.get(p.source_seq) == p.source_stamp_ns for p in points[-50:])
        assert [p.seq for p in points] == list(range(points[0].seq, points[0].seq + len(points)))
    wait_for(lambda: {s.info.get("model") for s in of("status", "right")} >= {str(own)}, 10,
             "the right rig's heartbeat naming its model")  # fmt: skip
    assert {s.info.get("model") for s in of("status", "left")} == {str(shared)}
    assert {s.info.get("rigs") for s in of("status", "left")} == {"left,right"}

    sources["left"].send_signal(signal.SIGINT)
    assert sources["left"].wait(15) == 0
    wait_for(lambda: of("status", "left")[-1].info.get("problem", "").startswith("no EMG"), 15,
             "the left rig's heartbeat saying its frames stopped")  # fmt: skip
    before = len(of("subspace", "right"))
    wait_for(lambda: len(of("subspace", "right")) > before + 100, 15, "the right rig going on")
    assert "problem" not in of("status", "right")[-1].info
