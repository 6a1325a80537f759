"""A run of pick-and-place trials, one per object, on the study rig. Pure simulation.

Each trial loads its object (a stacking cup goes on the cup of the trial before, if that was
a cup), scores it by the paper's rules and ends when the object is placed or four minutes
have passed; then the next object is loaded. With ``practice`` N the run starts with N
practice trials on the first N objects, marked as such in their results.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from services.robot_bridge.sim.objects import ObjectSpec
from services.robot_bridge.sim.pick_place_scene import PickPlaceScene
from services.robot_bridge.sim.trial_scoring import TIMEOUT_S, TrialScorer


@dataclass
class TrialResult:
    trial: int
    object: str
    task: str
    success: bool
    time_s: float
    tries: int
    events: list[tuple[float, str]] = field(default_factory=list)
    practice: bool = False

    def to_json(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class TrialEvent:
    trial: int
    object: str
    kind: str
    t_s: float
    tries: int
    done: bool
    success: bool | None


class PickPlaceTrials:
    def __init__(
        self,
        scene: PickPlaceScene,
        objects: list[ObjectSpec],
        timeout_s: float = TIMEOUT_S,
        practice: int = 0,
    ) -> None:
        if not objects:
            raise ValueError("no objects to pick and place")
        if not 0 <= practice <= len(objects):
            raise ValueError(f"{practice} practice trials: choose 0 to {len(objects)}")
        self.practice = practice
        self.scene, self.objects, self.timeout_s = scene, objects[:practice] + objects, timeout_s
        self.results: list[TrialResult] = []
        self.index = -1
        self.scorer = TrialScorer(timeout_s=timeout_s)
        self.started_s = 0.0

    @property
    def finished(self) -> bool:
        return self.index >= len(self.objects)

    @property
    def current(self) -> ObjectSpec | None:
        return None if self.finished or self.index < 0 else self.objects[self.index]

    def start_next(self) -> TrialEvent | None:
        """Load the next object (None when all are done)."""
        self.index += 1
        if self.finished:
            return None
        spec = self.objects[self.index]
        before = self.objects[self.index - 1] if self.index > self.practice else None
        base = (
            before
            if spec.task == "stack" and before is not None and before.task == "stack"
            else None
        )
        self.scene.load(spec, base)
        self.scorer = TrialScorer(timeout_s=self.timeout_s)
        self.started_s = self.scene.time_s
        return TrialEvent(self.index, spec.name, "trial_start", 0.0, 0, False, None)

    def tick(self) -> list[TrialEvent]:
        """Score the scene as it is now; start the next trial when this one is over."""
        if self.index < 0:
            first = self.start_next()
            return [first] if first else []
        spec = self.current
        if spec is None:
            return []
        t = self.scene.time_s - self.started_s
        out = [
            TrialEvent(self.index, spec.name, e.kind, e.t_s, self.scorer.tries, self.scorer.done,
                       self.scorer.success if self.scorer.done else None)
            for e in self.scorer.update(self.scene.observe(t))
        ]  # fmt: skip
        if self.scorer.reset_object:
            self.scene.reset_object()
        if self.scorer.done:
            self.results.append(
                TrialResult(
                    self.index,
                    spec.name,
                    spec.task,
                    self.scorer.success,
                    float(self.scorer.time_s),
                    self.scorer.tries,
                    [(e.t_s, e.kind) for e in self.scorer.events],
                    practice=self.index < self.practice,
                )
            )
            nxt = self.start_next()
            if nxt is not None:
                out.append(nxt)
        return out
