"""What a decoding method tells everyone who is not the decoder: the CLI, the demo and the
synthetic operator read a method's card, never its internals (docs/architecture.md, "Methods").

A card names the stream the method decodes, what its training needs, the synthetic sessions it
is trained on and demonstrated with (emg_source scenarios), and the instructions a person gets
for using it: which gestures open the robot hand, close it on an object and release it, each
held until the person sees a condition. Gestures are words of :data:`GESTURES`, conditions of
:data:`UNTIL`; the simulated study operator
(services/emg_source/simulated_operator/novice.py) knows a method only by these.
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
    "hand open": "open your hand, relaxed",
    "hand close": "close your hand, carefully",
    "relax": "relax your hand as it is",
    "spread": "the spread gesture: fingers spread wide",
    "contract": "an isometric contraction of the whole hand",
    "wrist flexion": "flex your wrist, harder and harder",
    "wrist extension": "extend your wrist, harder and harder",
    "pose contract": "make the grasp pose that suits the object and contract, harder and harder",
    "pose relax": "keep the grasp pose that suits the object and relax",
}
UNTIL = {
    "open": "until the robot hand is open wider than the object",
    "spread": "until the robot's fingers are turned apart as the object needs",
    "touch": "until the robot's fingers touch the object",
    "firm": "until the robot's fingers touch the object and stop moving (or a moment)",
    "free": "until no robot finger is near the object",
    "moment": "for a moment",
}
Step = tuple[str, str]  # (a gesture of GESTURES, until a condition of UNTIL)


@dataclass(frozen=True)
class Instructions:
    """How a person is told to work the robot hand with a method: for each action, gestures
    each held until the person sees a condition (a person is told what to watch for, never
    for how long). After the last step the person holds what it reached."""

    open: tuple[Step, ...]
    close: tuple[Step, ...]
    release: tuple[Step, ...]

    def __post_init__(self) -> None:
        for action in ("open", "close", "release"):
            steps = getattr(self, action)
            if not steps:
                raise ValueError(f"instructions to {action} are empty")
            for step in steps:
                if len(step) != 2 or step[0] not in GESTURES or step[1] not in UNTIL:
                    raise ValueError(
                        f"a step of the instructions to {action}, {step!r}, is not (gesture, "
                        f"until) of gestures {', '.join(GESTURES)} and conditions "
                        f"{', '.join(UNTIL)}"
                    )

    def gestures(self) -> list[str]:
        """Every gesture the instructions use, in order of first use."""
        steps = self.open + self.close + self.release
        return list(dict.fromkeys(gesture for gesture, _ in steps))

    def text(self, action: str) -> str:
        """One action's steps in words, e.g. 'spread until ..., then contract until ...'."""
        return ", then ".join(f"{g} {UNTIL[u]}" for g, u in getattr(self, action))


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
