"""The runtime's bounded inbound queue: every message of a keep-all stream, in order, the
callback waiting for room; only the newest of a keep-latest stream; control items always."""

import threading

from common.inbound import KEEP_LATEST, InboundQueue
from tests.conftest import wait_for


def drain(q: InboundQueue) -> list:
    out = []
    while True:
        try:
            out.append(q.get(0.0))
        except TimeoutError:
            return out


def test_keep_all_waits_for_room_and_loses_nothing():
    q = InboundQueue(max_depth=3, block_timeout_s=30.0)
    done = threading.Event()

    def producer():
        for i in range(10):
            assert q.put(i)
        done.set()

    t = threading.Thread(target=producer)
    t.start()
    got = []
    while len(got) < 10:
        got.append(q.get(30.0))
        assert q.depth <= 3
    t.join(30)
    assert got == list(range(10)) and done.is_set() and q.dropped == 0 and q.peak <= 3


def test_keep_all_drops_only_when_the_loop_is_stalled():
    q = InboundQueue(max_depth=2, block_timeout_s=0.05)
    assert q.put("a") and q.put("b")
    assert not q.put("c")
    assert q.dropped == 1 and drain(q) == ["a", "b"]


def test_closing_releases_a_callback_waiting_for_room_and_later_ones_never_wait():
    """When the loop has ended behind a full queue (a service stopped while it lagged), zenoh's
    threads must not sit in put() for block_timeout_s per buffered sample: the process would
    not exit while they do."""
    q = InboundQueue(max_depth=1, block_timeout_s=3600.0)
    assert q.put("a")
    returned = []
    waiting = threading.Thread(target=lambda: returned.append(q.put("b")))
    waiting.start()
    wait_for(lambda: q.waiting == 1, 10, "the second put to wait for room")
    q.close()
    waiting.join(10)
    assert not waiting.is_alive() and returned == [False]
    assert q.put("c") is False and q.dropped == 2
    assert drain(q) == ["a"]


def test_keep_latest_replaces_the_waiting_message_of_its_stream():
    q = InboundQueue(max_depth=2)
    q.put("emg0")
    for i in range(5):
        q.put(f"state{i}", KEEP_LATEST, "state")
    q.put("cmd0", KEEP_LATEST, "command")
    q.put("emg1")
    assert q.replaced == 4 and q.depth == 4
    assert drain(q) == ["emg0", "state4", "cmd0", "emg1"]
    q.put("state5", KEEP_LATEST, "state")  # the slot is free again
    assert drain(q) == ["state5"] and q.replaced == 4


def test_control_items_are_never_bounded():
    q = InboundQueue(max_depth=1, block_timeout_s=0.01)
    q.put("data")
    for i in range(5):
        q.put_control(i)
    assert drain(q) == ["data", 0, 1, 2, 3, 4] and q.dropped == 0


def test_a_control_item_can_be_queued_while_the_queue_is_locked_on_the_same_thread():
    # what a signal handler does when SIGTERM arrives while the loop is inside get()
    q = InboundQueue()
    with q._cond:
        q.put_control("stop")
    assert drain(q) == ["stop"]


def test_wait_says_an_item_came_and_takes_none():
    q = InboundQueue()
    assert q.wait(0.0) is False and q.wait(0.01) is False
    put = threading.Timer(0.05, q.put, args=("a",))
    put.start()
    assert q.wait(30.0) is True  # woken by the put, not by the timeout
    assert q.depth == 1 and q.wait(0.0) is True
    put.join()
    assert drain(q) == ["a"]
