"""The 13 objects of the pick-and-place study, as data, and how to build them in pybullet.

They stand for the paper's set (Fig. 5, middle): three stacking cups, marbles, a valve, an
orange peg, a screwdriver and household objects of varied size and shape. Each has a
primitive shape (sizes in m), a mass (kg), a friction coefficient, how far it may tilt and still
count as upright (rad), and its task: carry it across the line, or stack it on the previous cup.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

Shape = Literal["cylinder", "sphere", "box"]
Task = Literal["cross_line", "stack"]


@dataclass(frozen=True)
class ObjectSpec:
    name: str
    shape: Shape
    size_m: tuple[float, ...]  # cylinder (radius, height); sphere (radius,); box (x, y, z)
    mass_kg: float
    friction: float = 1.0
    color: tuple[float, float, float] = (0.2, 0.5, 0.9)
    lying: bool = False  # a cylinder lying on its side (along x)
    upright_tolerance_rad: float = np.radians(30.0)
    task: Task = "cross_line"

    @property
    def rest_height_m(self) -> float:
        """Height of its centre above the surface it stands on."""
        if self.shape == "sphere" or (self.shape == "cylinder" and self.lying):
            return self.size_m[0]
        if self.shape == "cylinder":
            return self.size_m[1] / 2
        return self.size_m[2] / 2

    @property
    def top_height_m(self) -> float:
        return 2 * self.rest_height_m


OBJECTS: tuple[ObjectSpec, ...] = (
    ObjectSpec("cup_large", "cylinder", (0.040, 0.090), 0.06, color=(0.85, 0.2, 0.2), task="stack"),
    ObjectSpec("cup_medium", "cylinder", (0.034, 0.080), 0.05, color=(0.2, 0.7, 0.3), task="stack"),
    ObjectSpec("cup_small", "cylinder", (0.028, 0.070), 0.04, color=(0.2, 0.4, 0.85), task="stack"),
    ObjectSpec("marble", "sphere", (0.012,), 0.020, friction=0.8, color=(0.6, 0.8, 0.95),
               upright_tolerance_rad=np.pi),
    ObjectSpec("valve", "cylinder", (0.040, 0.030), 0.120, color=(0.7, 0.1, 0.1)),
    ObjectSpec("orange_peg", "cylinder", (0.012, 0.090), 0.020, color=(1.0, 0.55, 0.1)),
    ObjectSpec("screwdriver", "cylinder", (0.012, 0.180), 0.080, color=(0.9, 0.8, 0.1), lying=True,
               upright_tolerance_rad=np.pi),
    ObjectSpec("tennis_ball", "sphere", (0.033,), 0.058, color=(0.8, 0.95, 0.2),
               upright_tolerance_rad=np.pi),
    ObjectSpec("wood_block", "box", (0.050, 0.050, 0.050), 0.080, color=(0.75, 0.6, 0.4)),
    ObjectSpec("can", "cylinder", (0.033, 0.120), 0.150, color=(0.8, 0.8, 0.85)),
    ObjectSpec("bottle", "cylinder", (0.030, 0.200), 0.250, color=(0.3, 0.6, 0.3)),
    ObjectSpec("sponge", "box", (0.090, 0.060, 0.040), 0.030, friction=1.3, color=(0.95, 0.9, 0.3)),
    ObjectSpec("marker", "cylinder", (0.009, 0.130), 0.015, color=(0.1, 0.1, 0.1), lying=True,
               upright_tolerance_rad=np.pi),
)  # fmt: skip
BY_NAME = {o.name: o for o in OBJECTS}


def select(spec: str) -> list[ObjectSpec]:
    """``"all"``, a count ``"5"`` (the first five), or names separated by commas."""
    if spec in ("", "all"):
        return list(OBJECTS)
    if spec.isdigit():
        n = int(spec)
        if not 1 <= n <= len(OBJECTS):
            raise ValueError(f"--objects {spec}: choose 1 to {len(OBJECTS)} objects")
        return list(OBJECTS[:n])
    names = [s.strip() for s in spec.split(",") if s.strip()]
    unknown = [n for n in names if n not in BY_NAME]
    if unknown:
        raise ValueError(f"unknown objects {unknown}; known: {', '.join(BY_NAME)}")
    return [BY_NAME[n] for n in names]


def build(p, spec: ObjectSpec, position_m: tuple[float, float, float]) -> int:
    """Create the object in the pybullet client ``p``, its centre at ``position_m``."""
    if spec.shape == "cylinder":
        r, h = spec.size_m
        shape = p.createCollisionShape(p.GEOM_CYLINDER, radius=r, height=h)
        visual = p.createVisualShape(
            p.GEOM_CYLINDER, radius=r, length=h, rgbaColor=[*spec.color, 1]
        )
    elif spec.shape == "sphere":
        shape = p.createCollisionShape(p.GEOM_SPHERE, radius=spec.size_m[0])
        visual = p.createVisualShape(
            p.GEOM_SPHERE, radius=spec.size_m[0], rgbaColor=[*spec.color, 1]
        )
    else:
        half = [s / 2 for s in spec.size_m]
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[*spec.color, 1])
    orientation = p.getQuaternionFromEuler([0, np.pi / 2, 0] if spec.lying else [0, 0, 0])
    body = p.createMultiBody(spec.mass_kg, shape, visual, position_m, orientation)
    rolling = 0.01 if spec.shape == "sphere" else 0.001
    p.changeDynamics(
        body,
        -1,
        lateralFriction=spec.friction,
        spinningFriction=0.001,
        rollingFriction=rolling,
        frictionAnchor=1,
    )
    return body


def tilt_rad(p, body: int, spec: ObjectSpec) -> float:
    """Angle between the object's axis and its resting axis (0 when it stands as built)."""
    _, q = p.getBasePositionAndOrientation(body)
    axis = np.array(p.getMatrixFromQuaternion(q)).reshape(3, 3)[:, 2]
    rest = np.array([1.0, 0.0, 0.0]) if spec.lying else np.array([0.0, 0.0, 1.0])
    return float(np.arccos(np.clip(abs(axis @ rest) if spec.lying else axis @ rest, -1.0, 1.0)))
