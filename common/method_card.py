"""What a decoding method tells everyone who is not the decoder: the CLI, the demo and the
synthetic operator read a method's card, never its internals (docs/architecture.md, "Methods").

A card names the stream the method decodes, what its training needs, the synthetic sessions it
is trained on and demonstrated with (emg_source scenarios), and the instructions a person gets
for using it: which gestures open the robot hand, close it on an object, release it, and the
wrong gesture a novice may make instead of closing. Gestures are words of :data:`GESTURES`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

INPUTS = ("emg", "glove")
TARGETS = {
    "subspace": "psi per sample (the glove projected into T) and gesture labels",
    "joints": "glove angles per sample",
    "labels": "labelled holds",
    "none": "nothing (no model to train)",
}
GESTURES = {
    "hand open": "the hand relaxed and open",
    "hand half closed": "fingers half closed, carefully",
    "hand firm grip": "fingers closed past the object's surface",
    "spread": "the spread gesture: fingers spread wide",
    "contract": "an isometric contraction of the whole hand",
    "wrist flexion": "the wrist flexed hard, hand open",
    "wrist extension": "the wrist extended, hand open",
    "wrist abduction": "the wrist bent to the thumb side",
    "pose relaxed": "the grasp pose that suits the object, relaxed",
    "pose contracted": "the grasp pose that suits the object, contracted hard",
    "other pose relaxed": "another grasp pose than the suitable one, relaxed",
}
Step = tuple[str, float]  # (gesture, seconds before the next step; the last lasts until told)


@dataclass(frozen=True)
class Instructions:
    """How an operator is told to work the robot hand with a method, as gesture sequences."""

    open: tuple[Step, ...]
    close: tuple[Step, ...]
    release: tuple[Step, ...]
    wrong_close: tuple[Step, ...]

    def __post_init__(self) -> None:
        for action in ("open", "close", "release", "wrong_close"):
            steps = getattr(self, action)
            if not steps:
                raise ValueError(f"instructions to {action} are empty")
            for gesture, seconds in steps:
                if gesture not in GESTURES:
                    raise ValueError(
                        f"unknown gesture {gesture!r} in the instructions to {action}; "
                        f"known: {', '.join(GESTURES)}"
                    )
                if seconds < 0:
                    raise ValueError(f"a step of {action} lasts {seconds} s")


@dataclass(frozen=True)
class MethodCard:
    """The public description of a decoding method."""

    name: str
    title: str  # e.g. "Method 1 (hybrid)"
    summary: str  # one line for --help
    input: Literal["emg", "glove"] = "emg"
    targets: Literal["subspace", "joints", "labels", "none"] = "subspace"
    training_scenario: str | None = None  # emg_source scenario of its synthetic training
    demo_scenario: str = "natural_grasp"  # emg_source scenario of `teleop demo`
    instructions: Instructions | None = None  # None: no simulated operator can use it

    def __post_init__(self) -> None:
        if self.input not in INPUTS:
            raise ValueError(f"method {self.name}: input {self.input!r} is not one of {INPUTS}")
        if self.targets not in TARGETS:
            raise ValueError(
                f"method {self.name}: targets {self.targets!r} not in {', '.join(TARGETS)}"
            )
