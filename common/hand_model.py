"""Hand models as data files (JSON), validated on load; radians inside the code.

A file names the joints with their limits, the origin ``o``, and for each axis of T (spread,
size, curl) the joints that drive it with sign +1 or -1. The matrix A is built from that by the
rule in docs/architecture.md (the subspace). A human model may carry the five calibration poses
instead of an origin; its origin is then the ``distal_extended`` pose. A robot model may name
the joints of each finger (the bridge's stall flags), its joints in a firmware's axis order
(``firmware_axes``, e.g. the SDH2's) and their names in ROS (``ros_joint_names``). Any model
may give each finger's kinematic chain to its fingertip (``fingertips``, hand_kinematics.py).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from common.hand_kinematics import ChainStep

AXES = ("spread", "size", "curl")
CALIBRATION_POSES = ("l_shape", "spread", "fist", "curl", "distal_extended")


class JointSpec(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str
    min: float
    max: float

    @model_validator(mode="after")
    def _order(self) -> JointSpec:
        if not self.min < self.max:
            raise ValueError(f"joint {self.name}: min {self.min} is not below max {self.max}")
        return self


class CalibrationSpec(BaseModel):
    model_config = ConfigDict(extra="forbid")
    poses: dict[Literal[CALIBRATION_POSES], list[float]]  # type: ignore[valid-type]


class ChainStepSpec(BaseModel):
    """One step of a finger chain: a move (m), or a turn about a local axis by ``angle`` (the
    file's units) plus ``sign`` times ``joint``."""

    model_config = ConfigDict(extra="forbid")
    move_m: list[float] | None = Field(default=None, min_length=3, max_length=3)
    axis: Literal["x", "y", "z"] = "z"
    angle: float = 0.0
    joint: str | None = None
    sign: Literal[-1, 1] = 1


class HandFile(BaseModel):
    """Schema of a hand model file."""

    model_config = ConfigDict(extra="forbid")
    name: str
    aliases: list[str] = Field(default_factory=list)
    description: str = ""
    kind: Literal["human", "robot"]
    units: Literal["deg", "rad"]
    joints: list[JointSpec] = Field(min_length=1)
    origin: list[float] | None = None
    axes: dict[Literal["spread", "size", "curl"], dict[str, Literal[-1, 1]]]
    calibration: CalibrationSpec | None = None
    fingers: dict[str, list[str]] = Field(
        default_factory=dict,
        description="robot: the joints of each finger, proximal first (for stall flags)",
    )
    firmware_axes: dict[str, list[str]] = Field(
        default_factory=dict,
        description="robot: per firmware (e.g. sdh2), our joint names in its axis order",
    )
    ros_joint_names: dict[str, str] = Field(
        default_factory=dict,
        description="robot: our joint name -> the joint's name in the robot's ROS description",
    )
    human_joints: dict[str, dict[str, str]] = Field(
        default_factory=dict,
        description="robot: per human hand model, the human joint each robot joint follows in "
        "a joint-to-joint mapping (a dataglove baseline)",
    )
    fingertips: dict[str, list[ChainStepSpec]] = Field(
        default_factory=dict,
        description="per finger, the chain from the palm frame to its fingertip (kinematics)",
    )
    human_fingers: dict[str, dict[str, str]] = Field(
        default_factory=dict,
        description="robot: per human hand model, the human finger each robot finger follows "
        "in a fingertip mapping (a dataglove baseline)",
    )

    @model_validator(mode="after")
    def _consistent(self) -> HandFile:
        names = [j.name for j in self.joints]
        if len(set(names)) != len(names):
            raise ValueError("joint names are not unique")
        for finger, members in self.fingers.items():
            unknown = set(members) - set(names)
            if unknown or not members:
                raise ValueError(f"finger {finger} names unknown joints {sorted(unknown)}")
        for firmware, axes in self.firmware_axes.items():
            if sorted(axes) != sorted(names):
                raise ValueError(f"firmware_axes {firmware} must name every joint once, got {axes}")
        unknown = set(self.ros_joint_names) - set(names)
        if unknown:
            raise ValueError(f"ros_joint_names names unknown joints {sorted(unknown)}")
        for human, pairs in self.human_joints.items():
            unknown = set(pairs) - set(names)
            if unknown:
                raise ValueError(f"human_joints {human} names unknown joints {sorted(unknown)}")
        for finger, steps in self.fingertips.items():
            unknown = {st.joint for st in steps if st.joint is not None} - set(names)
            if unknown:
                raise ValueError(f"fingertips {finger} names unknown joints {sorted(unknown)}")
        for human, fingers in self.human_fingers.items():
            unknown = set(fingers) - set(self.fingertips)
            if unknown:
                raise ValueError(f"human_fingers {human} names fingers without a chain {unknown}")
        n = len(names)
        for axis, members in self.axes.items():
            unknown = set(members) - set(names)
            if unknown:
                raise ValueError(f"axis {axis} names unknown joints {sorted(unknown)}")
        if self.calibration is not None:
            missing = set(CALIBRATION_POSES) - set(self.calibration.poses)
            if missing:
                raise ValueError(f"calibration lacks poses {sorted(missing)}")
            for pose, values in self.calibration.poses.items():
                if len(values) != n:
                    raise ValueError(f"calibration pose {pose} has {len(values)} values, not {n}")
        if self.origin is None and self.calibration is None:
            raise ValueError("give an origin (or, for a human model, the calibration poses)")
        if self.origin is not None:
            if len(self.origin) != n:
                raise ValueError(f"origin has {len(self.origin)} values for {n} joints")
            for j, o in zip(self.joints, self.origin, strict=True):
                if not j.min <= o <= j.max:
                    raise ValueError(f"origin {o} of joint {j.name} is outside [{j.min}, {j.max}]")
        return self


@dataclass(frozen=True)
class HandModel:
    """A hand in radians: joint limits, origin ``o`` (N,), mapping matrix ``A`` (N, 3)."""

    name: str
    kind: str
    joint_names: tuple[str, ...]
    lower_rad: np.ndarray
    upper_rad: np.ndarray
    origin_rad: np.ndarray
    A: np.ndarray
    description: str = ""
    calibration_rad: dict[str, np.ndarray] = field(default_factory=dict)
    fingers: dict[str, tuple[str, ...]] = field(default_factory=dict)  # finger -> its joints
    firmware_axes: dict[str, tuple[str, ...]] = field(default_factory=dict)  # firmware -> order
    ros_joint_names: dict[str, str] = field(default_factory=dict)  # ours -> the ROS name
    human_joints: dict[str, dict[str, str]] = field(default_factory=dict)  # human -> ours -> its
    fingertips: dict[str, tuple[ChainStep, ...]] = field(default_factory=dict)  # finger -> chain
    human_fingers: dict[str, dict[str, str]] = field(default_factory=dict)  # human -> ours -> its

    @property
    def dof(self) -> int:
        return len(self.joint_names)

    def clip(self, q_rad: np.ndarray) -> np.ndarray:
        """Joint angles (..., N) rad within the joint limits."""
        return np.minimum(np.maximum(q_rad, self.lower_rad), self.upper_rad)

    def outside_limits(self, q_rad: dict[str, float], tolerance_rad: float = 1e-6) -> str:
        """Which of the named joint values (rad) lie outside this hand's limits by more than
        ``tolerance_rad``, as text ("" when none); names the hand lacks are not checked."""
        index = {n: i for i, n in enumerate(self.joint_names)}
        bad = [
            f"{name}={q:.3f} not in [{self.lower_rad[i]:.3f}, {self.upper_rad[i]:.3f}]"
            for name, q in q_rad.items()
            if (i := index.get(name)) is not None
            and not self.lower_rad[i] - tolerance_rad <= q <= self.upper_rad[i] + tolerance_rad
        ]
        return ", ".join(bad)


def build_a(joint_names: list[str], axes: dict[str, dict[str, int]]) -> np.ndarray:
    """A (N, 3): per axis +-1/sqrt(k) on its k joints, 0 elsewhere; an unused axis is all 0."""
    a = np.zeros((len(joint_names), 3))
    index = {n: i for i, n in enumerate(joint_names)}
    for col, axis in enumerate(AXES):
        members = axes.get(axis, {})
        for joint, sign in members.items():
            a[index[joint], col] = sign / math.sqrt(len(members))
    return a


class HandModelError(ValueError):
    """A hand model file that cannot be used; the message says why."""


def _hands_dir() -> Path:
    return Path(str(resources.files("common") / "hands"))


def available_hands() -> dict[str, Path]:
    """Name (and alias) -> file of the bundled hand models."""
    out: dict[str, Path] = {}
    for path in sorted(_hands_dir().glob("*.json")):
        data = json.loads(path.read_text())
        for n in [data.get("name", path.stem), path.stem, *data.get("aliases", [])]:
            out[n] = path
    return out


def load_hand(name_or_path: str | Path) -> HandModel:
    """Load a bundled model by name or alias, or any model file by path."""
    path = Path(name_or_path)
    if not path.suffix:
        hands = available_hands()
        if str(name_or_path) not in hands:
            raise HandModelError(
                f"no hand model named {name_or_path!r}; available: {', '.join(sorted(hands))}"
            )
        path = hands[str(name_or_path)]
    if not path.is_file():
        raise HandModelError(f"hand model file {path} does not exist")
    try:
        spec = HandFile.model_validate_json(path.read_text())
    except ValidationError as exc:
        raise HandModelError(f"hand model file {path} is invalid: {exc}") from exc
    return model_from_spec(spec)


def model_from_spec(spec: HandFile) -> HandModel:
    scale = math.pi / 180.0 if spec.units == "deg" else 1.0
    names = [j.name for j in spec.joints]
    poses = {}
    if spec.calibration is not None:
        poses = {k: np.asarray(v, float) * scale for k, v in spec.calibration.poses.items()}
    origin = poses["distal_extended"] if spec.origin is None else np.asarray(spec.origin) * scale
    return HandModel(
        name=spec.name,
        kind=spec.kind,
        joint_names=tuple(names),
        lower_rad=np.array([j.min for j in spec.joints]) * scale,
        upper_rad=np.array([j.max for j in spec.joints]) * scale,
        origin_rad=np.asarray(origin, float),
        A=build_a(names, spec.axes),
        description=spec.description,
        calibration_rad=poses,
        fingers={f: tuple(js) for f, js in spec.fingers.items()},
        firmware_axes={k: tuple(v) for k, v in spec.firmware_axes.items()},
        ros_joint_names=dict(spec.ros_joint_names),
        human_joints={h: dict(p) for h, p in spec.human_joints.items()},
        fingertips={
            f: tuple(_chain_step(st, names, scale) for st in steps)
            for f, steps in spec.fingertips.items()
        },
        human_fingers={h: dict(p) for h, p in spec.human_fingers.items()},
    )


def _chain_step(spec: ChainStepSpec, names: list[str], scale: float) -> ChainStep:
    if spec.move_m is not None:
        return ChainStep(move_m=(spec.move_m[0], spec.move_m[1], spec.move_m[2]))
    joint = names.index(spec.joint) if spec.joint is not None else -1
    return ChainStep(axis=spec.axis, angle_rad=spec.angle * scale, joint=joint, sign=spec.sign)
