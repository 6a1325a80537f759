"""The mapper's node logic on a :class:`~common.runtime.ServiceRuntime` (zenoh or in-memory),
and :func:`build_mapper`, the one wiring of it from :class:`MapperSettings` that the service's
main, the in-process pipeline and the study use."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from common.hand_model import HandModel, load_hand
from common.inbound import KEEP_ALL
from common.messages import HandCommand, RobotState, SubspacePoint, TrackerPose
from common.runtime import Rejected, ServiceRuntime
from services.mapper.core import HandMapper, PsiOutOfRange
from services.mapper.velocity_limit import DEFAULT_MAX_VELOCITY_RAD_S, VelocityLimit

MISMATCH_S = 1.0  # robot states naming other joints for this long, none right: refuse to run
MISMATCH_STATES = 10  # ... and at least this many of them
ARM_POSES = ("newest", "at-frame")  # which wrist pose rides along with a psi
POSES_KEPT = 512  # at-frame: wrist poses waiting for their psi (10 s at the tracker's 50 Hz)
PSI_WAITING = 100  # at-frame: psi waiting for their pose (1 s at 100 Hz) before going without


class MapperNode:
    """psi in (or a posture of the hand's joints, from a method that maps to them directly), a
    command for the hand model's joints out; the latest wrist pose rides along.
    Checks the robot's joints in every state message against the hand model's: a state that
    lacks some of them is refused (one may name more: an arm's, after the hand's; counted,
    ``info.problem`` says why), and when only such states come for ``MISMATCH_S`` the mapper
    stops (exit 1), since the bridge drives another hand.
    With a ``limit``, no joint target moves faster than it allows. ``arm_pose``: ``newest``
    sends the latest wrist pose received (live use: the least lag, and the tracker's clock
    need not agree with the armband's); ``at-frame`` the newest one stamped at or before the
    EMG frame the psi was decoded from, waiting for it when the psi comes first, so arm and
    hand targets come from the same instant however the messages interleave (lockstep
    studies, where the source runs ahead)."""

    def __init__(
        self,
        rt: ServiceRuntime,
        mapper: HandMapper,
        hand_name: str,
        limit: VelocityLimit | None = None,
        arm_pose: str = "newest",
    ):
        if arm_pose not in ARM_POSES:
            raise ValueError(f"arm_pose {arm_pose!r}: choose one of {', '.join(ARM_POSES)}")
        self.rt, self.mapper, self.hand, self.limit = rt, mapper, hand_name, limit
        self.out = rt.publisher(rt.keys.command, HandCommand)
        self.pose: TrackerPose | None = None
        self.at_frame = arm_pose == "at-frame"
        self.waiting_poses: deque[TrackerPose] = deque(maxlen=POSES_KEPT)
        self.waiting_psi: deque[tuple[SubspacePoint, np.ndarray]] = deque()
        self.robot_checked = False
        self.mismatch_since_s: float | None = None
        self.mismatches = 0
        self.seq = 0
        self.hop = rt.recorder("decoder_to_mapper")
        rt.subscribe(rt.keys.subspace, SubspacePoint, self.on_psi)
        rt.subscribe(rt.keys.tracker, TrackerPose, self.on_pose,
                     keep=KEEP_ALL if self.at_frame else None)  # fmt: skip
        rt.subscribe(rt.keys.state, RobotState, self.on_state)

    def on_state(self, msg: RobotState) -> None:
        if self.rt.stopped:
            return
        ours, theirs = list(self.mapper.joint_names), list(msg.joint_names)
        if set(ours) <= set(theirs):
            self.mismatch_since_s, self.mismatches = None, 0
            if not self.robot_checked:
                self.robot_checked = True
                self.rt.info["robot"] = "joints match"
                self.rt.info.pop("problem", None)
            return
        why = (
            f"hand model {self.hand!r} has joints {ours}, but the robot bridge of rig "
            f"{self.rt.keys.rig!r} drives {theirs}: start the mapper with the robot's hand "
            "model (--hand; see `teleop hands`)"
        )
        now = self.rt.clock.monotonic()
        if self.mismatch_since_s is None:
            self.mismatch_since_s = now
        self.mismatches += 1
        if self.mismatches >= MISMATCH_STATES and now - self.mismatch_since_s >= MISMATCH_S:
            self.rt.fail(why)
            return
        self.rt.info["problem"] = why
        raise Rejected(f"robot state for other joints {theirs}")

    def on_pose(self, msg: TrackerPose) -> None:
        if not self.at_frame:
            self.pose = msg
            return
        self.waiting_poses.append(msg)
        self.send_ready()

    def on_psi(self, msg: SubspacePoint) -> None:
        self.hop.add_ns(self.rt.clock.time_ns() - msg.published_ns)
        try:
            if msg.joints_rad is not None:
                q = self.mapper.joints_given(msg.robot_hand or "", np.asarray(msg.joints_rad))
            else:
                q = self.mapper.joints_for(msg.psi)
        except PsiOutOfRange as exc:
            raise Rejected(str(exc)) from exc
        if not self.at_frame:
            self.send(msg, q)
            return
        self.waiting_psi.append((msg, q))
        self.send_ready()

    def send_ready(self) -> None:
        """at-frame: command each waiting psi once its wrist pose is known, i.e. once a pose
        stamped at or after its frame has come (poses come in stamp order, but on another
        subscription than psi, so either may arrive first), or when PSI_WAITING psi wait (the
        tracker stopped): the command then carries the newest pose there is."""
        waiting, poses = self.waiting_psi, self.waiting_poses
        while waiting:
            msg, q = waiting[0]
            stamp_ns = msg.source_stamp_ns
            if not (poses and poses[-1].stamp_ns >= stamp_ns) and len(waiting) < PSI_WAITING:
                return
            while poses and poses[0].stamp_ns <= stamp_ns:
                self.pose = poses.popleft()
            waiting.popleft()
            self.send(msg, q)

    def send(self, msg: SubspacePoint, q: np.ndarray) -> None:
        """The command for ``msg`` (joint targets ``q``), with the current wrist pose."""
        if self.limit is not None:
            q = self.limit(q, msg.source_stamp_ns / 1e9)
        self.out.put(
            HandCommand(
                seq=self.seq,
                hand=self.hand,
                joint_names=list(self.mapper.joint_names),
                positions_rad=np.asarray(q, float).tolist(),
                arm_position_m=self.pose.position_m if self.pose else None,
                arm_orientation_xyzw=self.pose.orientation_xyzw if self.pose else None,
                source_seq=msg.source_seq,
                source_stamp_ns=msg.source_stamp_ns,
                subspace_published_ns=msg.published_ns,
                published_ns=0,  # stamped by the publisher as it goes out
            )
        )
        self.seq += 1


@dataclass(frozen=True)
class MapperSettings:
    """What a mapper is built from: ``hand``, a bundled robot hand's name or a model file;
    ``max_velocity_rad_s``, the fastest a joint target may move, rad/s; ``arm_pose``, which
    wrist pose rides along with a psi (:data:`ARM_POSES`). ValueError when a value cannot be."""

    hand: str = "schunk_sdh"
    max_velocity_rad_s: float = DEFAULT_MAX_VELOCITY_RAD_S
    arm_pose: str = "newest"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.max_velocity_rad_s) and self.max_velocity_rad_s > 0):
            raise ValueError(f"max velocity {self.max_velocity_rad_s} rad/s: give a positive rate")
        if self.arm_pose not in ARM_POSES:
            raise ValueError(f"arm pose {self.arm_pose!r}: choose one of {', '.join(ARM_POSES)}")

    def hand_model(self) -> HandModel:
        """The robot hand model (HandModelError when it does not load, ValueError when it is
        not a robot's)."""
        hand = load_hand(self.hand)
        if hand.kind != "robot":
            raise ValueError(f"{hand.name} is a {hand.kind} hand model, not a robot hand")
        return hand


def build_mapper(rt: ServiceRuntime, settings: MapperSettings | None = None) -> MapperNode:
    """The mapper's node on ``rt``, subscribed to psi, wrist poses and robot states."""
    settings = settings or MapperSettings()
    hand = settings.hand_model()
    limit = VelocityLimit(settings.max_velocity_rad_s)
    return MapperNode(rt, HandMapper(hand), hand.name, limit, settings.arm_pose)
