"""Scoring one pick-and-place trial by the paper's rules. Pure: observations in, events out.

The operator has ``timeout_s`` (four minutes) per object. A try is a completed pick and place,
a drop, or a knock-over. The trial succeeds when the object, released, comes to rest upright
at its goal (past the line, or on the cup it is stacked on); an object not placed in time
counts as failed with the full four minutes. After a knock-over, or when the object fell off the
table, it is put back at its start (the experimenter's job in the study):
:attr:`TrialScorer.reset_object` says when.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

TIMEOUT_S = 240.0
EventKind = Literal["picked", "placed", "dropped", "knocked_over", "timeout"]


@dataclass(frozen=True)
class Observation:
    """The object at one instant of the trial (time since the trial began, s)."""

    t_s: float
    held: bool  # lifted off its support and touched by the hand
    resting: bool  # on a support (table or cup), nearly still
    upright: bool  # tilted less than the object's tolerance
    at_goal: bool  # past the line / on the target cup
    off_table: bool = False  # fell off the table (put back at its start, like a knock-over)


@dataclass(frozen=True)
class Event:
    t_s: float
    kind: EventKind
    counts_as_try: bool


@dataclass
class TrialScorer:
    timeout_s: float = TIMEOUT_S
    settle_s: float = 0.5  # released object must rest this long before its outcome is judged
    events: list[Event] = field(default_factory=list)
    done: bool = False
    success: bool = False
    time_s: float | None = None
    reset_object: bool = False
    _held: bool = False
    _released_at: float | None = None
    _resting_since: float | None = None
    _tipped: bool = False  # lying since the last try counted, waiting to be put back

    @property
    def tries(self) -> int:
        return sum(e.counts_as_try for e in self.events)

    def _emit(self, t: float, kind: EventKind, counts: bool) -> Event:
        event = Event(t, kind, counts)
        self.events.append(event)
        return event

    def update(self, obs: Observation) -> list[Event]:
        """Feed observations in time order; returns the events they caused."""
        if self.done:
            return []
        out: list[Event] = []
        self.reset_object = False
        t = obs.t_s
        if obs.resting:
            self._resting_since = t if self._resting_since is None else self._resting_since
        else:
            self._resting_since = None
        if obs.held and not self._held:
            self._held, self._released_at = True, None
            out.append(self._emit(t, "picked", False))
        elif not obs.held and self._held:
            self._held, self._released_at = False, t
        settled = self._resting_since is not None and t - self._resting_since >= self.settle_s
        if obs.off_table and not obs.held:
            kind: EventKind = "dropped" if self._released_at is not None else "knocked_over"
            out.append(self._emit(t, kind, True))
            self._released_at, self.reset_object = None, True
        elif self._released_at is not None and settled:
            self._released_at = None
            if obs.at_goal and obs.upright:
                out.append(self._emit(t, "placed", True))
                self.done, self.success, self.time_s = True, True, t
            else:
                out.append(self._emit(t, "dropped", True))
                self.reset_object = self._tipped = not obs.upright
        elif (
            settled
            and self._released_at is None
            and not (self._held or obs.upright or self._tipped)
        ):
            out.append(self._emit(t, "knocked_over", True))
            self.reset_object = self._tipped = True
        if not self.done and t >= self.timeout_s:
            out.append(self._emit(t, "timeout", False))
            self.done, self.success, self.time_s = True, False, self.timeout_s
        if obs.upright:
            self._tipped = False  # standing again: put back, or never fell
        return out
