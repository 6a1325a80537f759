"""The Myo source against a fake band at the GATT level, publishing on a real zenoh router."""

import threading
import time

import numpy as np
import pytest

from common.codec import decode_any
from common.messages import EmgFrame, Status
from common.runtime import ServiceRuntime
from services.emg_source.myo import protocol
from services.emg_source.myo.source import MyoSource
from services.emg_source.service import build_parser
from tests.conftest import wait_for
from tests.services.emg_source.myo.fake_myo import FakeBand, fake_factory

pytestmark = pytest.mark.realtime


def real_samples(folder, n):
    rows = [np.loadtxt(folder / f"R_0_C_{c}_EMG.csv", delimiter=",") for c in range(5)]
    return np.concatenate(rows)[:n].astype(np.int8)


@pytest.mark.slow
def test_decodes_reconnects_and_reports_gaps(router, session, libemg_dir):
    samples = real_samples(libemg_dir, 1000)  # 500 notifications, 5 s
    band = FakeBand(samples, disconnect_at={150}, duplicate_at={40}, swap_at={60}, lose_at={80})
    make, find = fake_factory(band)
    frames: list[EmgFrame] = []
    status: list[Status] = []
    session.declare_subscriber(
        "teleop/rig0/emg",
        lambda s: frames.append(decode_any(s.payload.to_bytes(), str(s.encoding))),
    )
    session.declare_subscriber(
        "teleop/rig0/status/emg_source",
        lambda s: status.append(decode_any(s.payload.to_bytes(), str(s.encoding))),
    )
    args = build_parser().parse_args(["--source", "myo", "--connect", router])
    rt = ServiceRuntime.from_args("emg_source", args, {"source": "myo"})
    src = MyoSource(rt, client_factory=make, find_device=find, scan_timeout_s=1.0)
    loop = threading.Thread(target=rt.run)
    loop.start()
    src.start()
    wait_for(lambda: band.sent >= band.total, 30, "the band's notifications")
    sent_ns = time.time_ns()

    def settled() -> bool:  # two heartbeats after the band finished agree with what arrived
        late = [s for s in status if s.published_ns > sent_ns]
        counts = [s.counters["published"] for s in late[-2:]]
        return len(counts) == 2 and counts[0] == counts[1] == len(frames)

    wait_for(settled, 30, "the source to publish everything the band sent")
    src.stop()
    rt.stop()
    loop.join(10)

    # configured on every connection: never sleep, then filtered EMG
    assert band.connections == 2
    assert band.commands.count(protocol.NEVER_SLEEP) == 2
    assert band.commands.count(bytes([0x01, 0x03, 0x02, 0x00, 0x00])) == 2
    # every frame decodes to the band's real samples, in order, seq = the band's packet index
    seqs = [f.seq for f in frames]
    assert seqs == sorted(set(seqs))
    for f in frames:
        np.testing.assert_array_equal(f.samples, samples[2 * f.seq : 2 * f.seq + 2])
        assert f.rate_hz == 200.0 and f.channels == 8
    assert 80 not in seqs and 60 in seqs and 61 in seqs
    after = [s for s in seqs if s > 150]
    assert after and after[0] > 160  # the time the band was away is a gap in seq
    before = [f for f in frames if f.seq < 150]
    per_packet = np.diff([f.stamp_ns for f in before]) / np.diff([f.seq for f in before])
    assert np.all(np.abs(per_packet - 10_000_000) < 100_000)  # a steady 200 Hz source clock
    last = status[-1]
    assert last.counters["duplicates"] >= 1 and last.counters["reordered"] == 1
    assert last.counters["samples_lost"] >= 2 + 2 * 10 and last.counters["resyncs"] == 1
    assert last.info["battery_pct"] == 87 and last.info["connections"] == 2
    assert any(s.info.get("rate_hz", 0) > 150 for s in status)
