"""How the synthetic operator carries out a method's instructions: each gesture word of a
method's card (common/method_card.py) becomes an operator segment
(services/emg_source/operator.py). The card says what a person is told ("spread, then contract
to close"); this module is the operator's body doing it. The operator picks Method 4's grasp
pose from the object's size, as a person would.
"""

from __future__ import annotations

from dataclasses import dataclass

from common.method_card import Instructions, Step
from common.method_registry import method_card, method_names
from services.emg_source.operator import Segment
from services.emg_source.scenarios import OPEN_HAND

FIRM_GRIP = (0.3, 0.0, 0.35)  # the fingers squeeze past the object's surface
HALF_CLOSED = (0.3, 0.55, 0.3)
Action = tuple[Segment, float]  # a behaviour and how long (s) before the next one


@dataclass(frozen=True)
class Technique:
    """Sequences of (segment, seconds); the last segment of each lasts until the next action."""

    name: str
    open: list[Action]
    close: list[Action]
    release: list[Action]
    wrong_close: list[Action]


def pose_for(width_m: float, height_m: float) -> str:
    """Method 4's pose for an object ``width_m`` wide and ``height_m`` high (m, as it lies):
    power for a wide one, pinch for a thin upright one, precision otherwise."""
    if width_m >= 0.055:
        return "power"
    return "pinch" if height_m > 2.5 * width_m else "precision"


def techniques() -> list[str]:
    """The installed methods a simulated operator can use (their cards have instructions)."""
    return [m for m in method_names() if _instructions(m) is not None]


def _instructions(name: str) -> Instructions | None:
    try:
        return method_card(name).instructions
    except ValueError:
        return None


def segment_for(gesture: str, pose: str) -> Segment:
    """The operator segment that performs a card's ``gesture``; ``pose``: the grasp pose the
    operator chose for the object."""
    other = "pinch" if pose == "power" else "power"
    segments = {
        "hand open": Segment("hold", 0.0, OPEN_HAND),
        "hand half closed": Segment("hold", 0.0, HALF_CLOSED),
        "hand firm grip": Segment("hold", 0.0, FIRM_GRIP),
        "spread": Segment("spread", 0.0),
        "contract": Segment("contraction", 0.0),
        "wrist flexion": Segment("wrist", 0.0, OPEN_HAND, wrist="flexion", effort=0.9),
        "wrist extension": Segment("wrist", 0.0, OPEN_HAND, wrist="extension", effort=0.8),
        "wrist abduction": Segment("wrist", 0.0, OPEN_HAND, wrist="abduction"),
        "pose relaxed": Segment("grip", 0.0, grasp=pose, effort=0.05),
        "pose contracted": Segment("grip", 0.0, grasp=pose, effort=0.9),
        "other pose relaxed": Segment("grip", 0.0, grasp=other, effort=0.05),
    }
    return segments[gesture]


def technique(name: str, object_width_m: float = 0.06, object_height_m: float = 0.1) -> Technique:
    """How the operator works method ``name`` for an object of this size (m, as it lies)."""
    instructions = _instructions(name)
    if instructions is None:
        raise ValueError(
            f"no instructions for method {name!r}: its card has none; known: "
            f"{', '.join(techniques())}"
        )
    pose = pose_for(object_width_m, object_height_m)

    def steps(seq: tuple[Step, ...]) -> list[Action]:
        return [(segment_for(gesture, pose), seconds) for gesture, seconds in seq]

    return Technique(
        name,
        open=steps(instructions.open),
        close=steps(instructions.close),
        release=steps(instructions.release),
        wrong_close=steps(instructions.wrong_close),
    )
