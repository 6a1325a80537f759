"""The runtime's bus: key expressions, the in-memory bus, and a runtime driven by hand."""

import threading

import pytest

from common.bus import MemoryBus, MemoryNetwork, key_matches
from common.codec import encode
from common.inbound import InboundQueue
from common.keys import KeySpace
from common.messages import Status, SubspacePoint
from common.runtime import HEARTBEAT_PERIOD_S, Rejected
from tests.conftest import wait_for
from tests.memory import KEYS, Rig


def psi(seq: int, value=(0.1, 0.2, 0.3)) -> SubspacePoint:
    return SubspacePoint(
        seq=seq, psi=list(value), mode="normal", gesture="normal", method="t",
        source_seq=seq, source_stamp_ns=0, published_ns=0,
    )  # fmt: skip


@pytest.mark.parametrize(
    "pattern, key, hit",
    [
        ("teleop/rig0/emg", "teleop/rig0/emg", True),
        ("teleop/*/task", "teleop/rig-1/task", True),
        ("teleop/*/task", "teleop/rig0/state", False),
        ("teleop/rig0/**", "teleop/rig0/status/decoder", True),
        ("teleop/rig0/**", "teleop/rig0", True),
        ("teleop/**/decoder", "teleop/rig0/status/decoder", True),
        ("teleop/rig0/alive/decoder/*", "teleop/rig0/alive/decoder/a/b", False),
    ],
)
def test_key_expressions(pattern, key, hit):
    assert key_matches(pattern, key) is hit


def test_the_memory_bus_follows_subscriptions_as_they_come_and_go():
    """A key's subscribers are looked up once and kept: every declaration, undeclaration and
    close must still change who a put reaches."""
    net = MemoryNetwork()
    bus, other = MemoryBus(net), MemoryBus(net)
    got: list[tuple[str, bytes]] = []
    pub = bus.publisher("teleop/rig0/emg", "e", True, False)
    assert not pub.matching
    pub.put(b"0")
    first = other.subscribe("teleop/*/emg", lambda k, p, e: got.append(("first", p)))
    assert pub.matching
    pub.put(b"1")
    second = other.subscribe("teleop/rig0/**", lambda k, p, e: got.append(("second", p)))
    other.subscribe("teleop/rig1/emg", lambda k, p, e: got.append(("rig1", p)))
    pub.put(b"2")
    first.undeclare()
    pub.put(b"3")
    second.undeclare()
    assert not pub.matching
    other.subscribe("teleop/rig0/emg", lambda k, p, e: got.append(("third", p)))
    pub.put(b"4")
    other.close()
    pub.put(b"5")
    assert got == [
        ("first", b"1"), ("first", b"2"), ("second", b"2"), ("second", b"3"), ("third", b"4")
    ]  # fmt: skip


def test_handlers_run_one_at_a_time_bad_input_is_counted():
    rig = Rig()
    rt = rig.runtime("mapper")
    seen = []

    def handler(msg):
        if msg.seq == 3:
            raise Rejected("seq 3 is not wanted")
        if msg.seq == 4:
            raise RuntimeError("a bug")
        seen.append(msg.seq)

    rt.subscribe(KEYS.subspace, SubspacePoint, handler)
    rig.put(KEYS.subspace, psi(1))
    rig.put(KEYS.subspace, b"\xc1 not msgpack", "application/msgpack;SubspacePoint/1")
    rig.put(KEYS.subspace, encode(psi(2)), "application/msgpack;SubspacePoint/9")
    for seq in (3, 4, 5):
        rig.put(KEYS.subspace, psi(seq))
    assert seen == []  # callbacks decode and queue; handlers run on the loop
    assert rt.counters["rejected"] == 2  # the undecodable two, counted as they arrive
    assert rt.process() == 4
    assert seen == [1, 5]
    assert rt.counters["received"] == 6 and rt.counters["rejected"] == 3
    assert rt.counters["errors"] == 1


def test_a_message_is_stamped_published_as_it_goes_out():
    """published_ns is the runtime clock's time at the put, not when the message was built:
    the hop a receiver measures holds no time its sender spent building it."""
    rig = Rig()
    rt = rig.runtime("decoder")
    out = rig.tap(KEYS.subspace)
    pub = rt.publisher(KEYS.subspace, SubspacePoint)
    msg = psi(1)  # built (and checked) at the clock's start, published_ns 0
    rig.clock.advance(0.25)
    pub.put(msg)
    (sent,) = out.of(SubspacePoint)
    assert sent.published_ns == msg.published_ns == rig.clock.time_ns() == 1000.25e9
    assert sent.model_dump(exclude={"published_ns"}) == psi(1).model_dump(exclude={"published_ns"})
    with pytest.raises(TypeError, match="SubspacePoint"):
        pub.put(Status(service="x", instance="x", host="x", pid=1, uptime_s=0.0, counters={},
                       rates_hz={}, latency={}, info={}, published_ns=0))  # fmt: skip


def test_heartbeat_and_periodic_tasks_follow_the_clock():
    rig = Rig()
    rt = rig.runtime("decoder")
    status = rig.tap(KEYS.status("decoder"))
    ticks = []
    rt.every(0.1, lambda: ticks.append(rig.clock.now_s))
    rig.advance(0.35)
    assert len(ticks) == 3 and not status.messages
    rig.advance(0.7)
    assert len(ticks) == 10
    (beat,) = status.of(Status)
    assert beat.service == "decoder" and beat.instance == "decoder-0"
    rig.advance(5.0, step_s=5.0)  # a long stall: overdue tasks run once, and are counted
    assert len(ticks) == 11 and rt.counters["overruns"] == 1


def test_liveliness_takeover_and_waiting_for_upstream():
    rig = Rig()
    old = rig.runtime("decoder")
    old.allow_takeover()
    assert rig.bus.alive(KEYS.alive_of("decoder")) == [KEYS.alive("decoder", "decoder-0")]
    new = rig.runtime("decoder", instance="decoder-1")
    assert new.take_over(timeout_s=0.2) == ["decoder-0"]  # old has not closed yet: no wait
    old.process()
    assert old.stopped and old.info["taken_over_by"] == "decoder-1"
    source = rig.runtime("emg_source", after=("decoder",))
    source.stop()
    assert source.wait_for(("robot_bridge",), poll_s=0.001) is False  # stopped while waiting
    waiting = rig.runtime("mapper")
    assert waiting.wait_for(("decoder",), poll_s=0.001)
    old.close()
    assert rig.bus.alive(KEYS.alive_of("decoder")) == [KEYS.alive("decoder", "decoder-1")]


def running(rt) -> threading.Thread:
    """``rt.run()`` on a thread named "loop", returned once its loop dispatches."""
    started = threading.Event()
    loop = threading.Thread(target=rt.run, name="loop", daemon=True)
    loop.start()
    rt.post(started.set)
    assert started.wait(10), "the loop did not start"
    return loop


def test_an_idle_loop_leaves_a_message_to_its_receiving_thread_a_busy_one_queues_it():
    """No hand-off to the loop's thread when it has nothing to do; while a handler runs, what
    comes is queued and handled after it, in order, by the loop; never two at once."""
    rig = Rig()
    rt = rig.runtime("mapper")
    handled: list[tuple[int, str]] = []
    entered, release = threading.Event(), threading.Event()

    def handler(msg):
        handled.append((msg.seq, threading.current_thread().name))
        if msg.seq == 1:
            entered.set()
            assert release.wait(10)

    rt.subscribe(KEYS.subspace, SubspacePoint, handler)
    loop = running(rt)
    rig.put(KEYS.subspace, psi(0))  # the loop idles: handled here, as it is put
    assert handled == [(0, "MainThread")]
    busy = threading.Thread(target=rig.put, args=(KEYS.subspace, psi(1)), name="receiver")
    busy.start()
    assert entered.wait(10)
    rig.put(KEYS.subspace, psi(2))  # a handler runs: queued for the loop
    rig.put(KEYS.subspace, psi(3))
    assert len(handled) == 2 and rt.inbound.depth == 2
    release.set()
    wait_for(lambda: len(handled) == 4, 10, "the queued psi")
    rig.put(KEYS.subspace, psi(4))  # idle again
    assert handled == [(0, "MainThread"), (1, "receiver"), (2, "loop"), (3, "loop"),
                       (4, "MainThread")]  # fmt: skip
    rt.stop()
    loop.join(10)
    rig.put(KEYS.subspace, psi(5))  # the loop has ended and closed its bus: not received
    assert len(handled) == 5 and rt.counters["received"] == 5


def test_messages_from_many_threads_are_handled_one_at_a_time_each_stream_in_order():
    rig = Rig()
    rt = rig.runtime("mapper")
    keys = [KeySpace(rig=f"r{i}").subspace for i in range(3)]
    seen: dict[str, list[int]] = {k: [] for k in keys}
    inside = threading.Lock()
    overlaps = []

    def on(key):
        def handler(msg):
            if not inside.acquire(blocking=False):
                overlaps.append(msg.seq)
                return
            try:
                seen[key].append(msg.seq)
            finally:
                inside.release()

        return handler

    for key in keys:
        rt.subscribe(key, SubspacePoint, on(key))
    loop = running(rt)
    senders = [
        threading.Thread(target=lambda k=k: [rig.put(k, psi(i)) for i in range(300)]) for k in keys
    ]
    for t in senders:
        t.start()
    for t in senders:
        t.join(30)
    wait_for(lambda: all(len(v) == 300 for v in seen.values()), 10, lambda: seen)
    rt.stop()
    loop.join(10)
    assert not overlaps
    assert all(v == list(range(300)) for v in seen.values())


def test_a_runtime_stopped_behind_a_full_queue_releases_the_receiving_threads():
    """SIGTERM while the loop lags: a receiving thread waiting for room must return once the
    loop is gone, or the process waits on it and does not exit."""
    rig = Rig()
    rt = rig.runtime("mapper")
    rt.inbound = InboundQueue(max_depth=2, block_timeout_s=3600.0)
    rt.subscribe(KEYS.subspace, SubspacePoint, lambda msg: None)
    for seq in range(2):
        rig.put(KEYS.subspace, psi(seq))
    sender = threading.Thread(target=lambda: rig.put(KEYS.subspace, psi(2)), daemon=True)
    sender.start()
    wait_for(lambda: rt.inbound.waiting == 1, 10, "the third message to wait for room")
    rt.stop()
    rt.run()  # the loop ends at once: stop was asked before it started
    sender.join(10)
    assert not sender.is_alive()
    assert rt.inbound.dropped == 1


def test_a_loop_of_many_rigs_runs_each_rigs_schedule_when_it_is_due():
    rig = Rig()
    rt = rig.runtime("decoder")
    rigs = [rt.serve_rig(f"r{i}") for i in range(3)]
    beats = [rig.tap(r.keys.status("decoder")) for r in [rt, *rigs]]
    ticks: list[tuple[str, float]] = []
    rigs[1].every(0.3, lambda: ticks.append(("r1", rig.clock.now_s)))
    start = rig.clock.now_s
    assert rt.run_due_group() == pytest.approx(0.3)
    rig.clock.advance(0.3)
    assert rt.run_due_group() == pytest.approx(0.3)
    assert ticks == [("r1", start + 0.3)]
    # scheduled later (as by a handler): the loop waits no longer than the new task's period
    rigs[2].every(0.05, lambda: ticks.append(("r2", rig.clock.now_s)))
    assert rt.run_due_group() == pytest.approx(0.05)
    rig.clock.advance(0.05)
    rt.run_due_group()
    assert ticks[-1] == ("r2", pytest.approx(start + 0.35))
    while rig.clock.now_s < start + 2 * HEARTBEAT_PERIOD_S:  # the loop's own waits, no others
        rig.clock.advance(rt.run_due_group())
    assert [len(tap.of(Status)) for tap in beats] == [1, 1, 1, 1]  # each rig's, spread out
    assert [who for who, _ in ticks].count("r1") == 6
    assert [who for who, _ in ticks].count("r2") == pytest.approx(33, abs=1)
