"""Message schemas (pydantic). Angles in radians, positions in metres, stamps in ns since epoch.

Every message names its schema and version in ``SCHEMA`` / ``VERSION``; the codec puts both in
the zenoh encoding (``application/msgpack;EmgFrame/1``). Everything that arrives is bounded:
a payload's size (``MAX_BYTES``, checked before decoding), every list, string and map, stamps
and sequence numbers (0 .. 2**63-1), and an EMG frame's length (at most
``MAX_EMG_FRAME_S`` of signal).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from itertools import chain
from typing import Annotated, ClassVar, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

DecoderMode = Literal["normal", "spread", "closing", "holding"]
INT64_MAX = 2**63 - 1
Seq = Annotated[int, Field(ge=0, le=INT64_MAX)]
StampNs = Annotated[int, Field(ge=0, le=INT64_MAX)]
Name = Annotated[str, Field(max_length=128)]
MAX_JOINTS = 64
MAX_FINGERS = 16
MAX_ENTRIES = 256  # of a status map


class Message(BaseModel):
    """Base of every wire message."""

    model_config = ConfigDict(extra="forbid")
    SCHEMA: ClassVar[str] = ""
    VERSION: ClassVar[int] = 1
    MIN_VERSION: ClassVar[int] = 1  # the oldest version a decoder still accepts
    MAX_BYTES: ClassVar[int] = 16_384  # the largest payload accepted, refused before decoding
    KEEP: ClassVar[str] = "all"  # a subscriber keeps "all" (in order) or only the "latest"


def _finite(values: Iterable[float], what: str) -> None:
    if not all(map(math.isfinite, values)):
        raise ValueError(f"{what} holds NaN or infinite values")


SampleType = Literal["int8", "int16", "int32", "float32", "float64"]
EmgUnits = Literal["counts", "V", "mV", "uV"]
EmgSignal = Literal["raw", "amplitude"]
INT_RANGES = {"int8": (-128, 127), "int16": (-32768, 32767), "int32": (-(2**31), 2**31 - 1)}
MAX_EMG_SAMPLES = 1000  # per frame and channel: a frame of 1000 samples is 0.5 s at 2 kHz
MAX_EMG_VALUES = 32_768  # samples x channels of one frame
MAX_EMG_FRAME_S = 0.5  # the longest stretch of signal one frame may carry, s
MAX_EMG_CHANNELS = 256


def _emg_rows(value: type) -> object:
    """k rows of ``value``s, each list refused at its first bad item or past its bound: a junk
    list of 100,000 items costs one error, not one per item and union branch (a second of CPU)."""
    row = Annotated[list[value], Field(max_length=MAX_EMG_CHANNELS, fail_fast=True)]
    return Annotated[list[row], Field(min_length=1, max_length=MAX_EMG_SAMPLES, fail_fast=True)]


IntSamples = _emg_rows(int)
FloatSamples = _emg_rows(float)


class EmgFrame(Message):
    """k consecutive EMG samples of ``channels`` values (a Myo sends k = 2 int8 samples).

    Version 2 names the amplifier's ``sample_type`` and ``units`` (version 1 frames, from older
    recordings, are Myo int8 counts and load as such); version 3 says whether the samples are
    the raw EMG or an amplitude the amplifier computed (``signal``; older frames are raw).
    """

    SCHEMA: ClassVar[str] = "EmgFrame"
    VERSION: ClassVar[int] = 3
    MIN_VERSION: ClassVar[int] = 1
    MAX_BYTES: ClassVar[int] = 64 + MAX_EMG_VALUES * 9  # float64 values in msgpack
    seq: Seq = Field(description="frame sequence number, +1 per frame")
    stamp_ns: StampNs = Field(description="source clock time of the first sample, ns")
    rate_hz: float = Field(gt=0, le=100_000, description="sample rate, Hz")
    channels: int = Field(ge=1, le=MAX_EMG_CHANNELS)
    samples: IntSamples | FloatSamples = Field(
        description="k x channels, in the range of sample_type"
    )
    sample_type: SampleType = Field(
        default="int8", description="what the amplifier delivers: int8 (Myo), int16, float32 ..."
    )
    units: EmgUnits = Field(
        default="counts", description="counts (raw ADC values, device scale) or volts: V, mV, uV"
    )
    signal: EmgSignal = Field(
        default="raw",
        description="raw: the EMG itself; amplitude: an envelope the amplifier already computed "
        "(an RMS electrode such as NinaPro DB1's Otto Bock), never rectified again",
    )
    published_ns: StampNs = Field(description="wall clock when published, ns")

    @model_validator(mode="after")
    def _shape(self) -> EmgFrame:
        k = len(self.samples)
        if k * self.channels > MAX_EMG_VALUES:
            raise ValueError(f"{k} x {self.channels} values: more than {MAX_EMG_VALUES} a frame")
        if k / self.rate_hz > MAX_EMG_FRAME_S:
            raise ValueError(
                f"{k} samples at {self.rate_hz:g} Hz are {k / self.rate_hz:.2f} s of signal, "
                f"more than a frame may carry ({MAX_EMG_FRAME_S:g} s)"
            )
        for row in self.samples:
            if len(row) != self.channels:
                raise ValueError(f"a sample has {len(row)} values, expected {self.channels}")
        bounds = INT_RANGES.get(self.sample_type)
        if bounds is None:
            _finite(chain.from_iterable(self.samples), "samples")
            return self
        # validated samples are all int or all float (the union converts a mix to floats)
        if type(self.samples[0][0]) is not int:
            raise ValueError(f"{self.sample_type} samples must be integers")
        lo, hi = bounds
        if min(map(min, self.samples)) < lo or max(map(max, self.samples)) > hi:
            raise ValueError(f"EMG sample outside the {self.sample_type} range [{lo}, {hi}]")
        return self


class GloveFrame(Message):
    """Data-glove joint angles in the order of the ``layout`` hand model."""

    SCHEMA: ClassVar[str] = "GloveFrame"
    seq: Seq
    stamp_ns: StampNs
    layout: Name = "cyberglove22"
    angles_rad: list[float] = Field(min_length=1, max_length=MAX_JOINTS)
    published_ns: StampNs

    @model_validator(mode="after")
    def _check(self) -> GloveFrame:
        _finite(self.angles_rad, "angles_rad")
        return self


class TrackerPose(Message):
    """Wrist pose in the robot's world frame: position (m) and quaternion (x, y, z, w)."""

    SCHEMA: ClassVar[str] = "TrackerPose"
    KEEP: ClassVar[str] = "latest"
    seq: Seq
    stamp_ns: StampNs
    position_m: list[float] = Field(min_length=3, max_length=3)
    orientation_xyzw: list[float] = Field(min_length=4, max_length=4)
    published_ns: StampNs

    @model_validator(mode="after")
    def _check(self) -> TrackerPose:
        _finite(self.position_m + self.orientation_xyzw, "pose")
        if abs(math.sqrt(sum(q * q for q in self.orientation_xyzw)) - 1.0) > 1e-3:
            raise ValueError("orientation_xyzw is not a unit quaternion")
        return self


class SubspacePoint(Message):
    """A point psi = (alpha, sigma, epsilon) in the normalised teleoperation subspace T."""

    SCHEMA: ClassVar[str] = "SubspacePoint"
    VERSION: ClassVar[int] = 2  # 2: robot_hand, joints_rad
    MIN_VERSION: ClassVar[int] = 1
    seq: Seq
    psi: list[float] = Field(min_length=3, max_length=3, description="alpha, sigma, epsilon")
    mode: DecoderMode
    gesture: Name = Field(description="classifier output for this frame")
    method: Name
    source_seq: Seq = Field(description="seq of the EMG frame this was decoded from")
    source_stamp_ns: StampNs = Field(description="stamp of that EMG frame, carried through")
    published_ns: StampNs
    robot_hand: Name | None = Field(
        default=None, description="the robot hand model whose joints joints_rad holds"
    )
    joints_rad: list[float] | None = Field(
        default=None,
        max_length=MAX_JOINTS,
        description="a posture of robot_hand (its model's joint order), rad, from a method that "
        "maps into the robot's joints directly (the dataglove baselines); the mapper commands it "
        "instead of mapping psi, which then holds that posture seen in T",
    )

    @model_validator(mode="after")
    def _check(self) -> SubspacePoint:
        _finite(self.psi, "psi")
        if (self.robot_hand is None) != (self.joints_rad is None):
            raise ValueError("robot_hand and joints_rad come together")
        if self.joints_rad is not None:
            _finite(self.joints_rad, "joints_rad")
        return self


class HandCommand(Message):
    """Joint targets for the robot hand (rad) and, when known, the arm's target pose."""

    SCHEMA: ClassVar[str] = "HandCommand"
    KEEP: ClassVar[str] = "latest"
    seq: Seq
    hand: Name
    joint_names: list[Name] = Field(min_length=1, max_length=MAX_JOINTS)
    positions_rad: list[float] = Field(min_length=1, max_length=MAX_JOINTS)
    arm_position_m: list[float] | None = Field(default=None, min_length=3, max_length=3)
    arm_orientation_xyzw: list[float] | None = Field(default=None, min_length=4, max_length=4)
    source_seq: Seq
    source_stamp_ns: StampNs
    subspace_published_ns: StampNs = Field(description="published_ns of the SubspacePoint used")
    published_ns: StampNs

    @model_validator(mode="after")
    def _check(self) -> HandCommand:
        if len(self.joint_names) != len(self.positions_rad):
            raise ValueError("joint_names and positions_rad differ in length")
        _finite(self.positions_rad, "positions_rad")
        _finite((self.arm_position_m or []) + (self.arm_orientation_xyzw or []), "arm pose")
        return self


class TaskState(Message):
    """What the simulated task looks like: the graspable object's height and contacts; on the
    pick-and-place rig also what an operator watching the robot sees (world frame, m)."""

    SCHEMA: ClassVar[str] = "TaskState"
    object_height_m: float = Field(
        allow_inf_nan=False, description="object centre height above the table top, m"
    )
    fingers_in_contact: int = Field(ge=0, le=MAX_FINGERS)
    lifted: bool = Field(description="object off the table and touching the hand")
    trial: int | None = Field(
        default=None, ge=0, le=INT64_MAX, description="index of the trial's object in the run"
    )
    object: Name | None = Field(default=None, description="name of the trial's object")
    object_position_m: list[float] | None = Field(default=None, min_length=3, max_length=3)
    object_extent_m: list[float] | None = Field(
        default=None, min_length=3, max_length=3, description="its bounding box now (x, y, z)"
    )
    object_lying: bool | None = Field(default=None, description="a long object lying along x")
    goal_position_m: list[float] | None = Field(
        default=None,
        min_length=3,
        max_length=3,
        description="where to put it: x, y and the height of the surface it goes on",
    )
    wrist_position_m: list[float] | None = Field(default=None, min_length=3, max_length=3)
    hand_closure: float | None = Field(
        default=None, ge=0.0, le=1.0, description="how closed the hand looks: 0 open, 1 closed"
    )
    finger_gaps_m: list[float] | None = Field(
        default=None,
        max_length=MAX_FINGERS,
        description="per finger (the hand's finger order), its tip's distance from the object, m",
    )
    hand_opening_m: float | None = Field(
        default=None, ge=0.0, le=2.0, description="the largest distance between fingertips, m"
    )
    finger_spread: float | None = Field(
        default=None, ge=0.0, le=1.0, description="how far the fingers are turned apart, 0..1"
    )


class RobotState(Message):
    """Measured joint state (the hand's, and an arm's after them) with per-finger stall flags,
    and the hand's wrist pose in the scene where an arm reports it."""

    SCHEMA: ClassVar[str] = "RobotState"
    KEEP: ClassVar[str] = "latest"
    VERSION: ClassVar[int] = 3  # 2: the task's finger gaps, opening, spread; 3: the wrist pose
    MIN_VERSION: ClassVar[int] = 1
    seq: Seq
    stamp_ns: StampNs = Field(
        description="wall clock, ns; under --clock sim the simulation time since its start, ns"
    )
    joint_names: list[Name] = Field(max_length=MAX_JOINTS)
    positions_rad: list[float] = Field(max_length=MAX_JOINTS)
    velocities_rad_s: list[float] = Field(max_length=MAX_JOINTS)
    efforts_nm: list[float] = Field(max_length=MAX_JOINTS)
    finger_names: list[Name] = Field(max_length=MAX_FINGERS)
    stalled: list[bool] = Field(max_length=MAX_FINGERS)
    task: TaskState | None = None
    wrist_position_m: list[float] | None = Field(default=None, min_length=3, max_length=3)
    wrist_orientation_xyzw: list[float] | None = Field(default=None, min_length=4, max_length=4)
    commands_applied: int = Field(ge=0, le=INT64_MAX)
    last_command_seq: Seq | None = None
    last_command_source_stamp_ns: StampNs | None = None
    published_ns: StampNs

    @model_validator(mode="after")
    def _check(self) -> RobotState:
        n = len(self.joint_names)
        if not (len(self.positions_rad) == len(self.velocities_rad_s) == len(self.efforts_nm) == n):
            raise ValueError("joint arrays differ in length")
        if len(self.finger_names) != len(self.stalled):
            raise ValueError("finger_names and stalled differ in length")
        _finite(self.positions_rad + self.velocities_rad_s + self.efforts_nm, "joint state")
        _finite((self.wrist_position_m or []) + (self.wrist_orientation_xyzw or []), "wrist pose")
        return self


class GestureLabel(Message):
    """A gesture prompt or label event: ``start`` .. ``stop`` brackets one gesture."""

    SCHEMA: ClassVar[str] = "GestureLabel"
    seq: Seq
    stamp_ns: StampNs = Field(description="when the gesture starts or stops (source clock), ns")
    label: Name
    phase: Literal["cue", "start", "stop", "done"]
    published_ns: StampNs


class TaskEvent(Message):
    """An event of a pick-and-place trial (services/robot_bridge/sim/trial_scoring.py): a trial
    starts, the object is picked, placed, dropped or knocked over, or time runs out."""

    SCHEMA: ClassVar[str] = "TaskEvent"
    seq: Seq
    stamp_ns: StampNs
    trial: int = Field(ge=0, le=INT64_MAX, description="index of the object in the run")
    object: Name
    kind: Literal["trial_start", "picked", "placed", "dropped", "knocked_over", "timeout"]
    t_s: float = Field(
        ge=0.0, allow_inf_nan=False, description="time since the trial started (simulation time), s"
    )
    tries: int = Field(ge=0, le=INT64_MAX, description="tries so far in this trial")
    done: bool
    success: bool | None = None
    published_ns: StampNs


class CalibrationPrompt(Message):
    """What `teleop calibrate` asks the operator to do now (so a simulated operator can follow)."""

    SCHEMA: ClassVar[str] = "CalibrationPrompt"
    seq: Seq
    pose: Name
    index: int = Field(ge=0, le=INT64_MAX, description="0-based place of the pose in the sequence")
    total: int = Field(ge=1, le=INT64_MAX)
    phase: Literal["move", "hold", "done"]
    instruction: str = Field(max_length=2048)
    published_ns: StampNs


class LatencyFigures(Message):
    """Percentiles of a latency, ms, over the last ``count`` values."""

    SCHEMA: ClassVar[str] = "LatencyFigures"
    p50_ms: float = Field(allow_inf_nan=False)  # may be < 0 across hosts with skewed clocks
    p99_ms: float = Field(allow_inf_nan=False)
    count: int = Field(ge=0, le=INT64_MAX)


class Status(Message):
    """1 Hz heartbeat of a service."""

    SCHEMA: ClassVar[str] = "Status"
    KEEP: ClassVar[str] = "latest"
    MAX_BYTES: ClassVar[int] = 65_536
    service: Name
    instance: Name
    host: Name
    pid: int = Field(ge=0, le=INT64_MAX)
    uptime_s: float = Field(ge=0.0, allow_inf_nan=False)
    counters: dict[Name, int] = Field(max_length=MAX_ENTRIES)
    rates_hz: dict[Name, float] = Field(max_length=MAX_ENTRIES)
    latency: dict[Name, LatencyFigures] = Field(max_length=MAX_ENTRIES)
    info: dict[Name, Annotated[str, Field(max_length=4096)] | float | int | bool] = Field(
        max_length=MAX_ENTRIES
    )
    published_ns: StampNs


WIRE_TYPES: tuple[type[Message], ...] = (
    EmgFrame,
    GloveFrame,
    TrackerPose,
    SubspacePoint,
    HandCommand,
    RobotState,
    Status,
    CalibrationPrompt,
    GestureLabel,
    TaskEvent,
)
