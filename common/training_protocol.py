"""The paper's training protocol as a timetable, shared by the synthetic operator and
`teleop collect`: free motion, and every ``interval_s`` a prompt to hold a gesture."""

from __future__ import annotations

GAP_S = 2.0  # rest between the holds of one prompt
LEAD_S = 1.0  # free motion after the last hold of a prompt


def training_schedule(
    minutes: float = 2.0,
    interval_s: float = 30.0,
    hold_s: float = 3.0,
    repeats: int = 2,
    gestures: tuple[str, ...] = ("spread", "contraction"),
) -> list[tuple[float, float, str]]:
    """(start_s, end_s, gesture) of every hold; prompts alternate the gestures.

    Each prompt asks for ``repeats`` holds of ``hold_s`` seconds, ``GAP_S`` apart, ending
    ``LEAD_S`` before the end of its interval.
    """
    block = repeats * hold_s + (repeats - 1) * GAP_S
    if min(minutes, interval_s, hold_s) <= 0 or repeats < 1:
        raise ValueError("minutes, interval, hold and repeats must be positive")
    if block + LEAD_S >= interval_s:
        raise ValueError(f"{repeats} holds of {hold_s} s do not fit in a {interval_s} s interval")
    holds = []
    for k in range(int(round(minutes * 60.0 / interval_s))):
        t = k * interval_s + interval_s - LEAD_S - block
        for _ in range(repeats):
            holds.append((t, t + hold_s, gestures[k % len(gestures)]))
            t += hold_s + GAP_S
    return holds


def recalibration_schedule(
    hold_s: float = 3.0,
    gestures: tuple[str, ...] = ("spread", "contraction"),
    repeats: int = 1,
    relax_s: float | None = None,
    lead_s: float = 3.0,
) -> tuple[list[tuple[float, float, str]], float]:
    """The holds (start_s, end_s, gesture) of a short recalibration, and its length s: after
    ``lead_s`` of free motion, each gesture ``repeats`` times for ``hold_s``, each followed by
    ``relax_s`` (default ``hold_s``) of free motion (the "normal" class)."""
    relax_s = hold_s if relax_s is None else relax_s
    if min(hold_s, relax_s) <= 0 or lead_s < 0 or repeats < 1 or not gestures:
        raise ValueError("hold, relax and repeats must be positive, with at least one gesture")
    holds, t = [], lead_s
    for gesture in gestures:
        for _ in range(repeats):
            holds.append((t, t + hold_s, gesture))
            t += hold_s + relax_s
    return holds, t
