"""Which robot state each EMG frame is decoded with, when it must not depend on timing. Pure.

A decoder that reads the robot's state (Method 1 stops closing on finger stalls) normally uses
the newest state it has received. In a lockstep study the source runs ahead of the simulation
and the states come on another subscription than the frames, so which state is the newest when
a frame is decoded depends on how the processes were scheduled, and two runs of one study can
differ. Here each frame instead gets the newest state stamped at least ``delay_s`` before the
frame's own stamp, and waits until it is known: until a state stamped at or after that instant
has come (states come in stamp order). The stall feedback is then ``delay_s`` to
``delay_s`` + one state period old, the same on every run.

The wait ends only as the robot's time moves on, and in lockstep the robot moves on only with
the commands of earlier frames: ``delay_s`` must be at least the bridge's state period plus the
frame period minus the bridge's modelled latency, or a frame waits for a state that comes only
after it is decoded. A frame that waits longer than ``wait_s`` (a bridge that stopped, or a
delay too short) is decoded with the newest state there is, and counted.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator
from typing import Generic, TypeVar

F = TypeVar("F")
STATES_KEPT = 512  # states waiting to be matched: 10 s at the bridge's 50 Hz
FRAMES_KEPT = 4000  # frames waiting for their state before the oldest goes without (2 s at 2 kHz)


class StateAtFrame(Generic[F]):
    """Frames in, each paired with the stall flag of its robot state once that is known."""

    def __init__(self, delay_s: float, wait_s: float) -> None:
        """``delay_s``: how much older (s) than a frame its robot state is; ``wait_s``: how
        long (s, by the caller's clock) a frame waits for that state at most."""
        if delay_s < 0 or wait_s <= 0:
            raise ValueError("the state delay must be >= 0 s and the wait > 0 s")
        self.delay_ns = round(delay_s * 1e9)
        self.wait_s = wait_s
        self.stalled = False  # the flag of the state last matched to a frame
        self._states: deque[tuple[int, bool]] = deque(maxlen=STATES_KEPT)
        self.newest_ns: int | None = None  # the stamp of the newest state received
        self._frames: deque[tuple[F, int, float]] = deque()
        self.cut = 0  # frames decoded without waiting for their state to the end
        self.restarts = 0  # states stamped before the newest one (a restarted robot clock)

    @property
    def waiting(self) -> int:
        """Frames waiting for their state now."""
        return len(self._frames)

    def add_state(self, stamp_ns: int, stalled: bool) -> None:
        """A robot state: its stamp (ns, the frames' time base) and whether enough fingers
        stall. A state stamped before the newest one starts the match afresh."""
        if self.newest_ns is not None and stamp_ns < self.newest_ns:
            self.restarts += 1
            self._states.clear()
        self.newest_ns = stamp_ns
        self._states.append((stamp_ns, stalled))

    def add_frame(self, frame: F, stamp_ns: int, now_s: float) -> None:
        """A frame stamped ``stamp_ns`` (ns) that arrived at ``now_s`` (s, the caller's clock)."""
        self._frames.append((frame, stamp_ns, now_s))

    def ready(self, now_s: float) -> Iterator[tuple[F, bool, bool]]:
        """The frames whose state is known by now, in order, one at a time: (frame, stalled,
        cut), where cut says that the frame waited ``wait_s`` or more (or too many frames
        waited) and got the newest state there was. A frame leaves the queue only as it is
        handed out: those after one whose decoding failed are still there for the next call."""
        states = self._states
        while self._frames:
            frame, stamp_ns, since_s = self._frames[0]
            due_ns = stamp_ns - self.delay_ns
            known = self.newest_ns is not None and self.newest_ns >= due_ns
            cut = not known and (now_s - since_s >= self.wait_s or len(self._frames) > FRAMES_KEPT)
            if not (known or cut):
                return
            while states and states[0][0] <= due_ns:
                self.stalled = states.popleft()[1]
            self._frames.popleft()
            self.cut += cut
            yield frame, self.stalled, cut
