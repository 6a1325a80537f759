"""How an operator works the robot hand with each decoding method: the gestures (operator
segments, services/emg_source/operator.py) that open it, close it on an object, keep it closed
while carrying and open it again, and the wrong gesture a novice may make instead.

* hybrid (Method 1): the hand follows the operator's hand shape; to grasp, spread (the robot
  spreads to a three-finger shape), then contract once (it closes until the fingers stall and
  holds); a second contraction releases (back to following the hand, which is open).
* pca (Method 2) and glove: the robot hand follows the operator's hand: open it, close it.
* matrone (Method 3): wrist extension opens the robot hand, flexion closes it.
* pose_force (Method 4): hold the grasp pose that suits the object (power, precision, pinch);
  contracting hard opens the robot hand, relaxing closes it.
"""

from __future__ import annotations

from dataclasses import dataclass

from services.emg_source.operator import Segment
from services.emg_source.scenarios import OPEN_HAND

FIRM_GRIP = (0.3, 0.0, 0.35)  # the fingers squeeze past the object's surface
HALF_CLOSED = (0.3, 0.55, 0.3)
TECHNIQUES = ("hybrid", "pca", "matrone", "pose_force", "glove")
Step = tuple[Segment, float]  # a behaviour and how long (s) before the next one


@dataclass(frozen=True)
class Technique:
    """Sequences of (segment, seconds); the last segment of each lasts until the next action."""

    name: str
    open: list[Step]
    close: list[Step]
    release: list[Step]
    wrong_close: list[Step]


def pose_for(width_m: float, height_m: float) -> str:
    """Method 4's pose for an object ``width_m`` wide and ``height_m`` high (m, as it lies):
    power for a wide one, pinch for a thin upright one, precision otherwise."""
    if width_m >= 0.055:
        return "power"
    return "pinch" if height_m > 2.5 * width_m else "precision"


def technique(name: str, object_width_m: float = 0.06, object_height_m: float = 0.1) -> Technique:
    """The technique of method ``name`` for an object of this size (m, as it lies)."""
    opened = Segment("hold", 0.0, OPEN_HAND)
    if name == "hybrid":
        return Technique(
            name,
            open=[(opened, 0.0)],
            close=[
                (Segment("spread", 0.0), 1.4),
                (opened, 1.0),
                (Segment("contraction", 0.0), 1.2),
                (opened, 0.0),
            ],
            release=[(Segment("contraction", 0.0), 1.2), (opened, 0.0)],
            # a contraction first: it sees the hand close, contracts again to undo it
            wrong_close=[
                (Segment("contraction", 0.0), 1.2),
                (opened, 1.0),
                (Segment("contraction", 0.0), 1.2),
                (opened, 1.0),
            ],
        )
    if name in ("pca", "glove"):
        closed = Segment("hold", 0.0, FIRM_GRIP)
        return Technique(
            name,
            open=[(opened, 0.0)],
            close=[(Segment("hold", 0.0, HALF_CLOSED), 0.8), (closed, 0.0)],  # with care
            release=[(opened, 0.0)],
            wrong_close=[(Segment("hold", 0.0, HALF_CLOSED), 1.5)],
        )
    if name == "matrone":
        flex = Segment("wrist", 0.0, OPEN_HAND, wrist="flexion", effort=0.9)
        extend = Segment("wrist", 0.0, OPEN_HAND, wrist="extension", effort=0.8)
        return Technique(
            name,
            open=[(extend, 0.0)],
            close=[(flex, 0.0)],
            release=[(extend, 0.0)],
            wrong_close=[(Segment("wrist", 0.0, OPEN_HAND, wrist="abduction"), 1.5)],
        )
    if name == "pose_force":
        pose = pose_for(object_width_m, object_height_m)
        other = "pinch" if pose == "power" else "power"
        relaxed = Segment("grip", 0.0, grasp=pose, effort=0.05)
        contracted = Segment("grip", 0.0, grasp=pose, effort=0.9)
        return Technique(
            name,
            open=[(contracted, 0.0)],
            close=[(relaxed, 0.0)],
            release=[(contracted, 0.0)],
            wrong_close=[(Segment("grip", 0.0, grasp=other, effort=0.05), 1.5)],
        )
    raise ValueError(f"no technique for method {name!r}; known: {', '.join(TECHNIQUES)}")
