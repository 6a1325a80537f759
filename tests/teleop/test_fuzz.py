"""Fuzzing every key a service subscribes to, over a real router, with the services as
processes: 10,000 malformed payloads a key (random bytes, truncated msgpack, other schemas,
bad encodings, wrong types, NaN/inf, huge arrays, missing or extra fields, out-of-range stamps,
and messages that decode but the service must refuse: wrong channel counts, joints beyond their
limits, psi out of range), with a valid message after every tenth. Each service runs on a rig
of its own, so all the traffic on its keys is the fuzzer's. Pass: no service exits or stalls,
every bad payload is counted in ``rejected``, every payload is counted in ``received``, every
valid message of a keep-all stream is processed (its output names it), the valid ones of a
keep-latest stream are handled or replaced by newer ones, and memory stays bounded."""

from __future__ import annotations

import random
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
import zenoh

from common.codec import decode_any, encode, encoding_of
from common.hand_model import CALIBRATION_POSES
from common.messages import (
    CalibrationPrompt,
    EmgFrame,
    GestureLabel,
    GloveFrame,
    HandCommand,
    Message,
    RobotState,
    Status,
    SubspacePoint,
    TrackerPose,
)
from common.method_registry import method_class
from common.subspace import SubspaceMap
from services.decoder.methods.base import fit_recording
from services.emg_source.simulated_operator.scenarios import training_protocol
from services.emg_source.simulated_operator.session_file import record_synthetic
from tests.common.wire_examples import SDH_JOINTS, examples
from tests.conftest import wait_for
from tests.fuzz_payloads import Fuzzer

pytestmark = [pytest.mark.realtime, pytest.mark.slow]

BAD_PER_KEY = 10_000
VALID_EVERY = 10
RSS_GROWTH_MB = 150  # the first round: allocator arenas, caches
RSS_AGAIN_MB = 20  # a second round of the same: bounded memory does not grow again
EXAMPLE = {type(m): m for m in examples()}


def valid(cls: type[Message], i: int, rng: random.Random) -> Message:
    """The i-th valid message of a stream (seq i where the schema has one)."""
    now = time.time_ns()
    fields = EXAMPLE[cls].model_dump()
    if "seq" in fields:
        fields["seq"] = i
    if cls is EmgFrame:
        fields.update(samples=[[rng.randint(-60, 60) for _ in range(8)] for _ in range(2)],
                      stamp_ns=now, published_ns=now)  # fmt: skip
    elif cls is GloveFrame:
        fields.update(layout="human_cyberglove22", angles_rad=[0.2] * 22)
    elif cls is SubspacePoint:
        fields.update(psi=[rng.random(), rng.random(), rng.random()], source_seq=i)
    elif cls is HandCommand:
        fields.update(positions_rad=[rng.uniform(0.0, 0.15) for _ in SDH_JOINTS], source_seq=i)
    elif cls is GestureLabel:
        fields.update(label="spread", phase=("start", "stop")[i % 2])
    elif cls is CalibrationPrompt:
        fields.update(pose=CALIBRATION_POSES[i % len(CALIBRATION_POSES)])
    elif cls is Status:
        fields.update(service="decoder", info={"method": "hybrid", "channels": 8})
    return cls(**fields)


def semantic_emg(rng: random.Random) -> dict:
    return rng.choice([
        dict(channels=16, samples=[[1] * 16, [2] * 16]),
        dict(rate_hz=1000.0),
        dict(sample_type="float32", units="V", samples=[[1e-5] * 8, [2e-5] * 8]),
    ])  # fmt: skip


def semantic_glove(rng: random.Random) -> dict:
    return rng.choice([dict(layout="human_cyberglove22", angles_rad=[0.1] * 15),
                       dict(layout="another_glove", angles_rad=[0.1] * 22)])  # fmt: skip


def semantic_psi(rng: random.Random) -> dict:
    return rng.choice([dict(psi=[5.0, 0.1, 0.1]),
                       dict(robot_hand="barrett_bh8_282", joints_rad=[0.1] * 7)])  # fmt: skip


def semantic_command(rng: random.Random) -> dict:
    return rng.choice([dict(positions_rad=[10.0] * 7),
                       dict(joint_names=[f"j{k}" for k in range(7)])])  # fmt: skip


@dataclass
class Target:
    """One key a service subscribes to, and what to send there."""

    service: str  # the service's rig is named after it
    topic: str  # the key's tail under the rig
    cls: type[Message]
    semantic: object = None
    output: str | None = None  # the topic where the service answers each valid message


TARGETS = [
    Target("decoder", "emg", EmgFrame, semantic_emg, output="subspace"),
    Target("decoder", "state", RobotState),
    Target("glove", "glove", GloveFrame, semantic_glove, output="subspace"),
    Target("mapper", "subspace", SubspacePoint, semantic_psi, output="command"),
    Target("mapper", "tracker", TrackerPose),
    Target("mapper", "state", RobotState),
    Target("bridge", "command", HandCommand, semantic_command),
    Target("source", "status/decoder", Status),
    Target("source", "calibration", CalibrationPrompt),
    Target("source", "gesture", GestureLabel),
]


PREFIX = "fuzz"
RIGS = {"decoder": "d", "glove": "g", "mapper": "m", "bridge": "b", "source": "s"}


class Observer:
    """Latest heartbeat of every service and the source_seq of every output, per rig."""

    def __init__(self, session: zenoh.Session) -> None:
        self.lock = threading.Lock()
        self.status: dict[str, Status] = {}
        self.outputs: dict[str, set[int]] = {}
        self._declared = [
            session.declare_subscriber(f"{PREFIX}/*/status/*", self._on_status),
            session.declare_subscriber(f"{PREFIX}/*/subspace", self._on_output),
            session.declare_subscriber(f"{PREFIX}/*/command", self._on_output),
        ]

    def _on_status(self, sample: zenoh.Sample) -> None:
        key = str(sample.key_expr)
        try:
            st = decode_any(bytes(sample.payload), str(sample.encoding))
        except ValueError:
            return  # the fuzzer's own junk on s/status/decoder
        if not isinstance(st, Status) or st.instance.startswith("fuzzer"):
            return  # the fuzzer's messages of other schemas, its valid statuses
        with self.lock:
            self.status[key.split("/")[1]] = st

    def _on_output(self, sample: zenoh.Sample) -> None:
        key = str(sample.key_expr)
        try:
            msg = decode_any(bytes(sample.payload), str(sample.encoding))
        except ValueError:
            return  # the fuzzer's junk on an input key
        if isinstance(msg, SubspacePoint | HandCommand):
            with self.lock:
                self.outputs.setdefault(key, set()).add(msg.source_seq)

    def counters(self, rig: str) -> dict[str, int]:
        with self.lock:
            st = self.status.get(rig)
            return dict(st.counters) if st else {}

    def last(self, rig: str) -> Status | None:
        with self.lock:
            return self.status.get(rig)

    def output(self, key: str) -> set[int]:
        with self.lock:
            return set(self.outputs.get(key, set()))

    def close(self) -> None:
        for d in self._declared:
            d.undeclare()


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0.0


def fuzz(session: zenoh.Session, watch: Observer, target: Target, seed: int) -> str:
    """Send BAD_PER_KEY malformed payloads and a valid message after every VALID_EVERY to the
    target's key; check the service's counters and outputs. Returns a line of figures."""
    rig = RIGS[target.service]
    key = f"{PREFIX}/{rig}/{target.topic}"
    before = watch.counters(rig)
    fuzzer = Fuzzer(target.cls, seed, target.semantic)  # type: ignore[arg-type]
    rng = random.Random(seed)
    block = zenoh.CongestionControl.BLOCK
    sent_valid: list[int] = []
    t0 = time.monotonic()
    for n in range(BAD_PER_KEY):
        payload, encoding, _ = fuzzer.one()
        session.put(key, payload, encoding=encoding or None, congestion_control=block)
        if n % VALID_EVERY == VALID_EVERY - 1:
            i = len(sent_valid)
            msg = valid(target.cls, i, rng)
            if isinstance(msg, Status):
                msg = msg.model_copy(update={"instance": "fuzzer"})
            session.put(key, encode(msg), encoding=encoding_of(target.cls),
                        congestion_control=block)  # fmt: skip
            sent_valid.append(i)
    total = BAD_PER_KEY + len(sent_valid)

    def settled():
        """A heartbeat after everything arrived and the queue emptied (callbacks count a
        message as it arrives; the loop handles it later), and the next one."""
        st = watch.last(rig)
        arrived = st and st.counters.get("received", 0) - before.get("received", 0) >= total
        return arrived and st.info.get("queue_depth") == 0 and st

    drained = wait_for(settled, 120, f"{target.service} to handle what {key} got")
    after = wait_for(
        lambda: (st := watch.last(rig)).published_ns > drained.published_ns and st.counters,
        30,
        "the next heartbeat",
    )
    got = {k: after.get(k, 0) - before.get(k, 0) for k in after}
    assert got["received"] == total, (key, got)
    assert got["rejected"] == BAD_PER_KEY, (key, got)
    assert got.get("queue_dropped", 0) == 0 and got.get("errors", 0) == 0, (key, got)
    if target.output is not None:  # keep-all: one output for every valid message
        assert got["published"] == len(sent_valid), (key, got)
        if target.output == "subspace":  # psi is kept whole on its way too: see every one
            out = f"{PREFIX}/{rig}/{target.output}"
            wait_for(lambda: watch.output(out) >= set(sent_valid), 60, f"every valid {key}")
    elif target.cls is HandCommand:  # keep-latest: handled (applied or superseded) or replaced
        handled = got.get("applied", 0) + got.get("superseded", 0) + got["queue_replaced"]
        assert handled == len(sent_valid), (key, got)
    return f"{key}: {total} in {time.monotonic() - t0:.1f} s, {got['queue_replaced']} replaced"


def test_fuzzing_every_subscribed_key_loses_nothing(router, session, spawn, human, tmp_path):
    rec = record_synthetic(human, training_protocol(0.5), seed=3)
    method = method_class("hybrid")(n_trees=5, krr_max_samples=200, cv_folds=2)
    model = fit_recording(method, rec, SubspaceMap.for_hand(human)).save(tmp_path / "m.npz")
    watch = Observer(session)
    common = ["--prefix", PREFIX, "--connect", router]
    procs = {
        "decoder": spawn("run", "decoder", "--model", str(model), "--rig", "d", *common),
        "glove": spawn("run", "decoder", "--method", "glove", "--rig", "g", *common),
        "mapper": spawn("run", "mapper", "--rig", "m", *common),
        "bridge": spawn("run", "robot_bridge", "--rig", "b", *common),
        "source": spawn("run", "emg_source", "--scenario", "prompted", "--rig", "s", *common),
    }
    wait_for(lambda: all(watch.last(r) for r in RIGS.values()), 60, "every service's status")
    pids = {name: watch.last(RIGS[name]).pid for name in procs}
    rss = {name: rss_mb(pid) for name, pid in pids.items()}
    lines = [fuzz(session, watch, t, seed) for seed, t in enumerate(TARGETS)]
    warm = {name: rss_mb(pid) for name, pid in pids.items()}
    lines.append(fuzz(session, watch, TARGETS[0], len(TARGETS)))  # again: memory stays put
    grown = rss_mb(pids["decoder"]) - warm["decoder"]
    assert grown < RSS_AGAIN_MB, f"a second round grew the decoder by {grown:.0f} MB"
    end_ns = time.time_ns()
    for name, proc in procs.items():
        assert proc.poll() is None, f"{name} exited"
        wait_for(lambda n=name: (st := watch.last(RIGS[n])) and st.published_ns > end_ns, 30,
                 f"{name}'s heartbeat after the fuzzing")  # fmt: skip
        grown = rss_mb(pids[name]) - rss[name]
        assert grown < RSS_GROWTH_MB, f"{name} grew by {grown:.0f} MB"
        lines.append(f"{name}: RSS {rss[name]:.0f} -> {rss_mb(pids[name]):.0f} MB")
    watch.close()
    print("\n".join(lines))
