"""Service runtime: liveliness token, 1 Hz heartbeat, one dispatch loop, clean shutdown.

Subscriber callbacks check and decode the payload (one over its schema's size limit is refused
unread) and queue the message for the service's main loop; handlers run one at a time, under
the loop's dispatch lock, so service cores need no locks of their own. While the loop runs and
is idle (nothing queued, no handler or task running), a message that arrives is handled at once
on the thread that received it instead: no hand-off to the loop's thread, which stays asleep
(~0.2 ms a hop here). Either way a stream's messages are handled in the order they came. A
payload that fails to decode, or that a handler refuses by raising :class:`Rejected`, is
counted and logged, never fatal. The queue is bounded and keeps, per stream, every message or
only the newest valid one (common/inbound.py); publishers of streams whose every message counts
(EMG, glove, psi, events) wait for slow subscribers instead of dropping.

The runtime talks through a :class:`~common.bus.Bus`: :meth:`ServiceRuntime.from_args` puts it on
a zenoh session, a test hands it a :class:`~common.bus.MemoryBus` and a
:class:`~common.clock.ManualClock` and drives it with :meth:`ServiceRuntime.process` and
:meth:`ServiceRuntime.run_due`, with no network and no waiting.
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import faulthandler
import gc
import io
import logging
import math
import os
import signal
import socket
import sys
import threading
import time
from collections import Counter, deque
from collections.abc import Callable
from typing import Any

import numpy as np

from common.bus import Bus, BusPublisher
from common.clock import SystemClock
from common.codec import DecodeError, decode, encode, encoding_of
from common.inbound import KEEP_ALL, InboundQueue
from common.keys import KeySpace
from common.messages import LatencyFigures, Message, Status
from common.session import add_session_args, keyspace_from_args
from common.stop_signals import stop_on_signals

log = logging.getLogger(__name__)
HEARTBEAT_PERIOD_S = 1.0
CLOSE_TIMEOUT_S = 3.0  # how long closing the bus may take before the process leaves without it
EXIT_GRACE_S = 1.0  # after the main thread is done, how long a normal exit may take then


class Rejected(ValueError):
    """Raised by a handler for a message that decoded but cannot be used."""


def add_service_args(parser: argparse.ArgumentParser) -> None:
    """Session flags plus --instance and --log-level."""
    add_session_args(parser)
    parser.add_argument(
        "--instance", default=None, help="instance name in the liveliness key (default: host-pid)"
    )
    parser.add_argument(
        "--log-level",
        default="INFO",
        choices=["DEBUG", "INFO", "WARNING", "ERROR"],
        help="the lowest level of log lines printed",
    )
    parser.add_argument(
        "--after",
        type=_service_list,
        default=(),
        metavar="SERVICES",
        help="start working only once these services of the rig are alive (their liveliness "
        "tokens), e.g. robot_bridge,mapper,decoder: a source then loses nothing to services "
        "still starting",
    )
    parser.add_argument(
        "--congestion",
        choices=["drop", "block"],
        default="drop",
        help="when a subscriber is slow: drop (live use) replaces robot states, commands and "
        "tracker poses by their newest value; block (simulated studies) keeps every message. "
        "EMG, glove, psi and events are never dropped either way",
    )


def _service_list(text: str) -> tuple[str, ...]:
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    for name in names:
        KeySpace().alive_of(name)  # a valid key segment, or a ValueError argparse reports
    return names


def setup_logging(level: str, name: str) -> None:
    """Log lines as ``HH:MM:SS <service> LEVEL message``; SIGUSR1 prints every thread's stack
    (faulthandler) to stderr, to see where a service that does not answer is stuck."""
    if hasattr(signal, "SIGUSR1"):
        with contextlib.suppress(io.UnsupportedOperation, ValueError):  # stderr without a file
            faulthandler.register(signal.SIGUSR1, all_threads=True)
    logging.basicConfig(
        level=getattr(logging, level),
        format=f"%(asctime)s {name} %(levelname)s %(message)s",
        datefmt="%H:%M:%S",
    )


class LatencyRecorder:
    """Rolling window of latencies (ms) with p50 / p99."""

    def __init__(self, window: int = 5000) -> None:
        self._values: deque[float] = deque(maxlen=window)

    def add_ns(self, delta_ns: int) -> None:
        self._values.append(delta_ns / 1e6)

    def add_ms(self, value_ms: float) -> None:
        self._values.append(value_ms)

    def figures(self) -> LatencyFigures:
        if not self._values:
            return LatencyFigures(p50_ms=0.0, p99_ms=0.0, count=0)
        p50, p99 = np.percentile(np.fromiter(self._values, float), [50, 99])
        return LatencyFigures(p50_ms=float(p50), p99_ms=float(p99), count=len(self._values))


class Publisher:
    """A publisher for one message type that counts what it sends and stamps its
    ``published_ns`` as it goes out."""

    def __init__(self, runtime: ServiceRuntime, pub: BusPublisher, key: str, cls: type[Message]):
        self._pub = pub
        self._cls = cls
        self._runtime = runtime
        self._stamped = "published_ns" in cls.model_fields
        self.key = key

    @property
    def has_subscribers(self) -> bool:
        """Whether any subscriber matches this publisher's key right now."""
        return self._pub.matching

    def put(self, msg: Message) -> None:
        """Send ``msg``; its ``published_ns`` becomes the runtime clock's now, taken after the
        message was built and checked, as it is encoded and handed to the bus (the stamps a
        message's receivers measure its hop from)."""
        if not isinstance(msg, self._cls):
            raise TypeError(f"publisher of {self._cls.SCHEMA} got {type(msg).__name__}")
        if self._stamped:
            msg.published_ns = self._runtime.clock.time_ns()
        self._pub.put(encode(msg))
        self._runtime.counters["published"] += 1


class ServiceRuntime:
    """One service process: bus, token, heartbeat, subscriptions and periodic tasks."""

    def __init__(
        self,
        name: str,
        bus: Bus,
        keys: KeySpace,
        *,
        instance: str | None = None,
        info: dict[str, Any] | None = None,
        block: bool = False,
        after: tuple[str, ...] = (),
        clock: Any = None,
        shared_loop: ServiceRuntime | None = None,
    ):
        """``block``: every stream is kept whole (--congestion block): publishers wait for
        slow subscribers and subscribers keep every message; ``after``: services whose
        liveliness :meth:`run` waits for before it dispatches anything; ``clock``:
        ``monotonic()`` / ``time_ns()`` (default: the system's); ``shared_loop``: the runtime
        whose queue and loop this one uses (:meth:`serve_rig`)."""
        self.name = name
        self.bus = bus
        self.keys = keys
        self.clock = clock or SystemClock()
        self.host = socket.gethostname()
        self.instance = instance or f"{self.host}-{os.getpid()}"
        self.info: dict[str, Any] = dict(info or {})
        self.counters: Counter[str] = Counter(received=0, published=0, rejected=0, errors=0)
        self._count_lock = threading.Lock()  # received and rejected: counted by callbacks too
        self.latency: dict[str, LatencyRecorder] = {}
        self.inbound = shared_loop.inbound if shared_loop else InboundQueue()
        self._stop = shared_loop._stop if shared_loop else threading.Event()
        self._loop: ServiceRuntime = shared_loop._loop if shared_loop else self
        # the loop's runtime: held while a handler or task runs, on whichever thread; and
        # whether a message may be handled on the thread that received it (run() is looping)
        self._dispatch_lock = shared_loop._dispatch_lock if shared_loop else threading.Lock()
        self._direct = False
        self._siblings: list[ServiceRuntime] = []
        self._periodic: list[list] = []
        # the loop's runtime: when (monotonic s) the group's next task or heartbeat is due at
        # the earliest; lowered by every new schedule, recomputed when it comes
        self._group_due_s = -math.inf
        self._started = self.clock.monotonic()
        self._next_hb = self._started + HEARTBEAT_PERIOD_S
        self._loop._group_due_s = min(self._loop._group_due_s, self._next_hb)
        self._last_counts: dict[str, int] = {}
        self._last_hb = self._started
        self._declared: list = []
        self._token = bus.declare_token(self.keys.alive(name, self.instance))
        self.block = block
        self.after = tuple(after)
        self.exit_code = 0
        self._at_close: list[Callable[[], None]] = []
        # the heartbeat is not one of the service's messages: it is not counted as published
        self._status = bus.publisher(self.keys.status(name), encoding_of(Status), False, False)
        log.info("%s started as %s on %s", name, self.instance, self.keys.root)

    @classmethod
    def from_args(
        cls, name: str, args: argparse.Namespace, info: dict[str, Any] | None = None
    ) -> ServiceRuntime:
        """A runtime on the zenoh session that the service flags (add_service_args) describe."""
        from common.session import session_from_args

        return cls.on_session(name, session_from_args(args), args, info)

    @classmethod
    def on_session(
        cls, name: str, session: Any, args: argparse.Namespace, info: dict[str, Any] | None = None
    ) -> ServiceRuntime:
        """A runtime on an open zenoh ``session`` (a part that speaks zenoh itself, such as a
        ROS 2 participant, shares it; the runtime closes it), with the service flags' key space,
        instance and congestion. BLAS and OpenMP run one thread: a service's arithmetic per
        message is small, and more threads only contend for the cores the other services
        need."""
        from threadpoolctl import threadpool_limits

        from common.zenoh_bus import ZenohBus

        threadpool_limits(1)
        return cls(
            name,
            ZenohBus(session),
            keyspace_from_args(args),
            instance=args.instance,
            info=info,
            block=getattr(args, "congestion", "drop") == "block",
            after=getattr(args, "after", ()),
        )

    @property
    def stopped(self) -> bool:
        return self._stop.is_set()

    # -- wiring ---------------------------------------------------------------------------
    def publisher(
        self, key: str, cls: type[Message], express: bool = True, block: bool | None = None
    ) -> Publisher:
        """``block``: wait for slow subscribers instead of dropping (default: yes for streams
        that keep every message, else --congestion)."""
        if block is None:
            block = self.block or cls.KEEP == KEEP_ALL
        return Publisher(self, self.bus.publisher(key, encoding_of(cls), express, block), key, cls)

    def subscribe(
        self,
        key: str,
        cls: type[Message],
        handler: Callable[[Any], None],
        check: Callable[[Any], None] | None = None,
        keep: str | None = None,
    ) -> None:
        """Call ``handler(msg)`` on the main loop for every valid ``cls`` message on ``key``
        (only the newest waiting one for a stream that keeps the latest, unless --congestion
        block). ``check(msg)``, when given, runs as the message arrives, on the subscriber's
        thread, and refuses it by raising :class:`Rejected`: it must only read the message, so
        a refused one is counted even when a newer one would have replaced it. ``keep``
        overrides the stream's policy (``all``: a lockstep node needs every message)."""
        keep = keep or (KEEP_ALL if self.block else cls.KEEP)

        def on_payload(_key: str, payload: bytes, encoding: str) -> None:
            with self._count_lock:
                self.counters["received"] += 1
            try:
                msg = decode(payload, encoding, cls)
                if check is not None:
                    check(msg)
            except (DecodeError, Rejected) as exc:
                self._reject(str(exc))
                return
            if not self._handled_now(cls, handler, msg):
                self.inbound.put((self, cls, handler, msg), keep, key)

        self._declared.append(self.bus.subscribe(key, on_payload))

    def _handled_now(self, cls: type[Message], handler: Callable[[Any], None], msg: Any) -> bool:
        """Handle ``msg`` on this (receiving) thread when the running loop is idle: nothing
        queued that came before it, no handler or task running. False: queue it."""
        loop = self._loop
        if not loop._direct or not loop._dispatch_lock.acquire(blocking=False):
            return False
        try:
            if not loop._direct or self.inbound.depth:
                return False
            self._dispatch(cls, handler, msg)
            return True
        finally:
            loop._dispatch_lock.release()

    def post(self, fn: Callable[..., None], *args: object) -> None:
        """Run ``fn(*args)`` on the main loop; safe to call from any thread."""
        self.inbound.put_control((self, None, fn, args))

    def every(self, period_s: float, fn: Callable[[], None]) -> None:
        """Run ``fn`` every ``period_s`` seconds on the main loop (absolute schedule)."""
        due_s = self.clock.monotonic() + period_s
        self._periodic.append([period_s, due_s, fn])
        self._loop._group_due_s = min(self._loop._group_due_s, due_s)

    def allow_takeover(self) -> None:
        """Stop (exit cleanly) when another instance of this service on the rig takes over."""

        def on_query(by: str) -> str | None:
            if by == self.instance:
                return None
            log.warning("%s taken over by %s: stopping", self.instance, by or "?")
            self.info["taken_over_by"] = by or "?"
            self.post(self.stop)
            return self.instance

        self._declared.append(self.bus.queryable(self.keys.takeover(self.name), on_query))

    def take_over(self, timeout_s: float = 3.0) -> list[str]:
        """Ask every running instance of this service on the rig to stop; wait until their
        liveliness tokens are gone. Returns the instances that stopped."""
        stopped = self.bus.query(self.keys.takeover(self.name), self.instance, timeout_s)
        deadline = time.monotonic() + timeout_s
        alive = self.keys.alive_of(self.name)
        while stopped and time.monotonic() < deadline:
            left = {key.rsplit("/", 1)[-1] for key in self.bus.alive(alive)}
            if not left & set(stopped):
                break
            time.sleep(0.05)
        for other in stopped:
            log.info("took over from %s", other)
        self.info["took_over_from"] = ",".join(stopped) or "-"
        return stopped

    def wait_for(self, services: tuple[str, ...], poll_s: float = 0.1) -> bool:
        """Block until every service in ``services`` has a live instance on the rig, or until
        :meth:`stop`; True when they are all up."""
        missing = list(services)
        logged = -1.0
        started = time.monotonic()
        while missing and not self._stop.is_set():
            missing = [s for s in missing if not self.bus.alive(self.keys.alive_of(s))]
            if not missing:
                break
            waited = time.monotonic() - started
            if waited - logged >= 10.0:
                log.info("waiting for %s to come up (%.0f s so far)", ", ".join(missing), waited)
                logged = waited
            self._stop.wait(poll_s)
        if not missing:
            log.info("%s alive: starting", ", ".join(services))
            now = self.clock.monotonic()
            for task in self._periodic:
                task[1] = now + task[0]
        return not missing

    def at_close(self, fn: Callable[[], None]) -> None:
        """Run ``fn`` when the runtime closes, before its bus does (last registered first):
        a robot is stopped while the session still works."""
        self._at_close.append(fn)

    def recorder(self, name: str) -> LatencyRecorder:
        return self.latency.setdefault(name, LatencyRecorder())

    # -- loop -----------------------------------------------------------------------------
    def fail(self, why: str) -> None:
        """Stop because this service cannot work as configured: logged, and :attr:`exit_code`
        becomes 1 (the service's process exits with it)."""
        log.error("%s", why)
        self.info["failed"] = why
        self.exit_code = 1
        self.stop()

    def stop(self, *_: object) -> None:
        self._stop.set()
        self.inbound.put_control(None)

    def run(self) -> None:
        """Dispatch messages and periodic tasks until SIGINT/SIGTERM or :meth:`stop` (messages
        that arrive while it is idle are handled on their receiving threads meanwhile)."""
        if threading.current_thread() is threading.main_thread():
            stop_on_signals(self.stop)
        try:
            if self.after:
                self.wait_for(self.after)
            # what start-up loaded (libraries, models) stays: the collector's full passes then
            # walk only what the loop allocates (they took milliseconds of the p99 before)
            gc.collect()
            gc.freeze()
            self._group_due_s = -math.inf  # wait_for may have moved the schedules
            lock = self._dispatch_lock
            self._direct = True
            while not self._stop.is_set():
                with lock:
                    wait_s = self.run_due_group()
                if not self.inbound.wait(wait_s):
                    continue
                with lock:  # taken and handled under the lock: none is handled before it
                    try:
                        item = self.inbound.get(0.0)
                    except TimeoutError:
                        continue
                    if item is not None:
                        item[0]._dispatch(*item[1:])
        finally:
            with self._dispatch_lock:
                self._direct = False
            self.inbound.close()  # callbacks stop waiting for a loop that is gone
            self.close()

    def process(self) -> int:
        """Dispatch every message queued now (and those their handlers cause); returns how
        many. What :meth:`run` does between periodic tasks, for driving a runtime by hand."""
        n = 0
        while True:
            try:
                item = self.inbound.get(0.0)
            except TimeoutError:
                return n
            if item is not None:
                item[0]._dispatch(*item[1:])
                n += 1

    def serve_rig(self, rig: str, info: dict[str, Any] | None = None) -> ServiceRuntime:
        """This service on one more rig, in this process: a runtime with the rig's keys, its
        own liveliness token, heartbeat, counters and info, on this runtime's bus, queue and
        loop (:meth:`run` dispatches for both; a stop, or a takeover on any rig, stops all)."""
        sibling = ServiceRuntime(
            self.name,
            self.bus,
            KeySpace(prefix=self.keys.prefix, rig=rig),
            instance=self.instance,
            info=info,
            block=self.block,
            clock=self.clock,
            shared_loop=self,
        )
        self._siblings.append(sibling)
        # heartbeats spread over the period (golden-ratio steps), not all due at one instant
        sibling._next_hb += HEARTBEAT_PERIOD_S * ((len(self._siblings) * 0.618034) % 1.0)
        return sibling

    def _group(self) -> list[ServiceRuntime]:
        return [self, *self._siblings]

    def run_due_group(self) -> float:
        """Run what is due of every rig this loop serves (:meth:`serve_rig`); returns the
        seconds until the next task or heartbeat of any of them is due. Each rig's schedule is
        looked at only when the earliest of them comes, not for every message: a decoder of
        many rigs would otherwise spend more on schedules than on frames."""
        loop = self._loop
        now = self.clock.monotonic()
        if now >= loop._group_due_s:
            for rt in loop._group():
                rt.run_due()
            loop._group_due_s = min(rt.next_due_s() for rt in loop._group())
            now = self.clock.monotonic()
        return max(0.0, loop._group_due_s - now)

    def run_due(self) -> None:
        """Run the periodic tasks and the heartbeat that are due by the clock's now."""
        now = self.clock.monotonic()
        for task in self._periodic:
            if now >= task[1]:
                task[1] += task[0]
                if task[1] < now - task[0]:
                    task[1] = now + task[0]
                    self.counters["overruns"] += 1
                self._guard(task[2])
        if now >= self._next_hb:
            self._next_hb += HEARTBEAT_PERIOD_S
            if self._next_hb < now:
                self._next_hb = now + HEARTBEAT_PERIOD_S
            self.publish_status()

    def next_due_s(self) -> float:
        """When (``clock.monotonic()``, s) the next periodic task or heartbeat is due."""
        return min([self._next_hb] + [p[1] for p in self._periodic])

    def _guard(self, fn: Callable[..., None], *a: object) -> None:
        try:
            fn(*a)
        except Rejected as exc:
            self._reject(str(exc))
        except Exception:
            self.counters["errors"] += 1
            log.exception("error in %s (the service keeps running)", getattr(fn, "__name__", fn))

    def _dispatch(self, cls: type[Message] | None, handler: Callable, arg) -> None:
        if cls is None:  # posted from another thread: arg holds the call's arguments
            self._guard(handler, *arg)
        else:
            self._guard(handler, arg)

    def _reject(self, why: str) -> None:
        """Count and log (the first ten, then every hundredth) a refused message; safe from
        subscriber threads."""
        with self._count_lock:
            self.counters["rejected"] += 1
            n = self.counters["rejected"]
        if n <= 10 or n % 100 == 0:
            log.warning("rejected message #%d: %s", n, why)

    def status(self) -> Status:
        q = self.inbound
        self.counters["queue_replaced"], self.counters["queue_dropped"] = q.replaced, q.dropped
        self.info.update(queue_depth=q.depth, queue_peak=q.peak)
        now = self.clock.monotonic()
        dt = max(now - self._last_hb, 1e-9)
        rates = {k: (v - self._last_counts.get(k, 0)) / dt for k, v in self.counters.items()}
        self._last_counts = dict(self.counters)
        self._last_hb = now
        return Status(
            service=self.name,
            instance=self.instance,
            host=self.host,
            pid=os.getpid(),
            uptime_s=now - self._started,
            counters=dict(self.counters),
            rates_hz=rates,
            latency={k: r.figures() for k, r in self.latency.items()},
            info=self.info,
            published_ns=self.clock.time_ns(),
        )

    def publish_status(self) -> None:
        self._status.put(encode(self.status()))

    def close(self) -> None:
        """Run the at-close hooks, then say goodbye and close the bus within
        :data:`CLOSE_TIMEOUT_S`: a router that went away at the same moment (a whole launch
        killed) can leave zenoh's teardown waiting; then the process exits without it."""
        if self.bus.is_closed():
            return
        for rt in reversed(self._group()):
            while rt._at_close:
                rt._guard(rt._at_close.pop())
        closer = threading.Thread(target=self._close_bus, daemon=True)
        closer.start()
        closer.join(CLOSE_TIMEOUT_S)
        if closer.is_alive():
            log.warning("the bus did not close within %g s: exiting without it", CLOSE_TIMEOUT_S)

            def code() -> int:
                return self.exit_code

            atexit.register(_exit_now, code)
            if threading.current_thread() is threading.main_thread():  # a service's process
                threading.Thread(target=_exit_after_main, args=(code,), daemon=True).start()
        log.info("%s stopped: %s", self.name, dict(self.counters))

    def _close_bus(self) -> None:
        try:
            for rt in reversed(self._group()):
                rt.publish_status()
                rt._token.undeclare()
                for declared in rt._declared:
                    declared.undeclare()
        finally:
            self.bus.close()


def _exit_after_main(code: Callable[[], int]) -> None:
    """Leave :data:`EXIT_GRACE_S` after the main thread is done (whatever it still does after
    the bus, saving a session say, is finished first). Python waits for every other thread
    before it exits, and before it runs atexit hooks, and the stuck bus's receiving threads
    may never end."""
    threading.main_thread().join()
    time.sleep(EXIT_GRACE_S)
    _exit_now(code)


def _exit_now(code: Callable[[], int]) -> None:
    """Leave at once (atexit): the interpreter's own exit would wait on the stuck bus too."""
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code())
