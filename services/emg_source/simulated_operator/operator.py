"""Synthetic operator: a scripted or free-moving hand, its glove angles and its forearm EMG.

A script is a list of segments (scripts: scenarios.py). ``free`` explores
the hand's range at a moderate pace; ``hold`` keeps a latent pose (with tremor); ``spread``
spreads and opens the fingers with a strong extensor pattern; ``contraction`` is an isometric
co-contraction: the pose stays frozen; ``wrist`` performs a wrist motion (flexion, extension,
abduction, adduction) at ``effort`` with the hand held; ``grip`` shapes the hand into a grasp
pose (power, precision, pinch) and grips isometrically at ``effort`` (0 relaxed, 1 maximal).
Each segment may move the wrist linearly to a target position (m). Labels index LABEL_NAMES:
normal, spread, contraction, then the wrist motion or grasp pose performed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from common import grasp_scene as scene
from common.hand_model import HandModel
from services.emg_source.simulated_operator.forward_model import (
    AMPLIFIERS,
    GRASPS,
    WRIST_MOTIONS,
    Amplifier,
    EmgGenerator,
    Physiology,
    activations,
)
from services.emg_source.simulated_operator.hand_motion import (
    PoseModel,
    SmoothNoise,
    operator_poses,
)

LABEL_NAMES = ("normal", "spread", "contraction", *WRIST_MOTIONS, *GRASPS)
GESTURES = ("spread", "contraction", *WRIST_MOTIONS, *GRASPS)
SegmentKind = Literal["free", "hold", "spread", "contraction", "wrist", "grip"]
_SPREAD_POSE = np.array([1.0, 1.0, 0.0])
# the hand's latent (spread, size, curl) in each grasp pose, typically (HandDynamics)
GRASP_SHAPES = {
    "power": (0.2, 0.35, 0.45),
    "precision": (0.6, 0.45, 0.6),
    "pinch": (0.1, 0.3, 0.75),
}
# wrist angle (rad) per unit effort of each motion: WristPitch (+ flexion), WristYaw (+ radial)
_WRIST_ANGLES_RAD = np.array([[1.0, 0.0], [-0.9, 0.0], [0.0, 0.35], [0.0, -0.5]])


@dataclass(frozen=True)
class Segment:
    """``duration_s`` of one behaviour; ``latent`` for hold (and the hand during ``wrist``);
    ``wrist_to_m`` moves the wrist; ``wrist``/``grasp`` name the motion or pose performed at
    ``effort`` in [0, 1]."""

    kind: SegmentKind
    duration_s: float
    latent: tuple[float, float, float] | None = None
    wrist_to_m: tuple[float, float, float] | None = None
    wrist: str | None = None
    grasp: str | None = None
    effort: float = 1.0

    def __post_init__(self) -> None:
        if self.kind == "wrist" and self.wrist not in WRIST_MOTIONS:
            raise ValueError(f"a wrist segment needs wrist= one of {WRIST_MOTIONS}")
        if self.kind == "grip" and self.grasp not in GRASPS:
            raise ValueError(f"a grip segment needs grasp= one of {GRASPS}")
        if not 0.0 <= self.effort <= 1.0:
            raise ValueError(f"effort {self.effort} is outside [0, 1]")

    @property
    def label(self) -> str:
        if self.kind in ("free", "hold"):
            return "normal"
        return {"wrist": self.wrist, "grip": self.grasp}.get(self.kind, self.kind)  # type: ignore[return-value]


@dataclass
class Chunk:
    """n consecutive samples at the EMG rate."""

    emg: np.ndarray  # (n, channels) as the amplifier delivers it (a Myo: int8)
    glove_rad: np.ndarray  # (n, joints)
    latent: np.ndarray  # (n, 3)
    labels: np.ndarray  # (n,) int8
    wrist_m: np.ndarray  # (n, 3)


@dataclass(frozen=True)
class HandDynamics:
    """How the operator's own hand follows what it means, and how the glove reads it: the
    wobble of a held shape (sd in latent units, low-passed at ``tremor_hz``), the time
    constants of the hand shape and of a gesture's effort (s), the glove's sensor noise (sd,
    rad), and its latent (spread, size, curl) in each grasp pose of GRASPS (Method 4's
    gestures). The study's novice takes them from its traits (operator_constants.py)."""

    hold_tremor: float = 0.02
    tremor_hz: float = 2.0
    pose_lag_s: float = 0.12
    gesture_lag_s: float = 0.10
    glove_noise_rad: float = float(np.radians(0.5))
    grasp_shapes: tuple[tuple[float, float, float], ...] = tuple(GRASP_SHAPES[g] for g in GRASPS)

    def __post_init__(self) -> None:
        if min(self.tremor_hz, self.pose_lag_s, self.gesture_lag_s) <= 0:
            raise ValueError(f"{self}: tremor_hz and the lags must be positive")
        if min(self.hold_tremor, self.glove_noise_rad) < 0:
            raise ValueError(f"{self}: the tremor and the glove's noise cannot be negative")
        shapes = np.asarray(self.grasp_shapes, float)
        if shapes.shape != (len(GRASPS), 3) or shapes.min() < 0 or shapes.max() > 1:
            raise ValueError(f"{self}: grasp_shapes needs one latent in 0..1 for each of {GRASPS}")

    def grasp_shape(self, grasp: str) -> np.ndarray:
        """The latent (spread, size, curl) of the grasp pose ``grasp`` (one of GRASPS)."""
        return np.asarray(self.grasp_shapes[GRASPS.index(grasp)], float)


TYPICAL_HAND = HandDynamics()  # the scripted sessions' hand, the constants' typical values


def start_wrist(segments: list[Segment] | None) -> np.ndarray:
    for seg in segments or []:
        if seg.wrist_to_m is not None:
            return np.asarray(seg.wrist_to_m, float)
    x, y = scene.OBJECT_XY_M
    return np.array([x, y, scene.TABLE_TOP_Z_M + scene.APPROACH_HEIGHT_M])


class SyntheticOperator:
    """Generates EMG, glove angles and wrist positions chunk by chunk at ``fs_hz``.

    ``operator`` fixes the physiology (muscle-to-electrode gains); ``seed`` the session's
    motion and noise; ``redon_seed`` (optional) models taking the band off and on again
    between sessions (electrode contact varies). With ``segments=None`` the operator moves
    freely forever. ``dynamics``: its hand's tremor, lags and grasp poses and the glove's
    noise. ``motion_cutoff_hz`` sets the pace of free motion. ``amplifier``
    (forward_model.AMPLIFIERS) sets the electrodes, sample type and units of the EMG.
    """

    def __init__(
        self,
        hand: HandModel,
        segments: list[Segment] | None = None,
        operator: int = 0,
        seed: int = 0,
        fs_hz: float = 200.0,
        dynamics: HandDynamics = TYPICAL_HAND,
        motion_cutoff_hz: float = 0.1,
        redon_seed: int | None = None,
        amplifier: Amplifier = AMPLIFIERS["myo"],
        band_turn: int = 0,
    ) -> None:
        """``redon_seed``: the band put on again (contact varies); ``band_turn``: and turned
        by that many electrodes (channel c then sees what c - band_turn saw)."""
        self.fs_hz, self.amplifier = fs_hz, amplifier
        # one stream per purpose: the output does not depend on how it is chunked
        motion_rng, tremor_rng, emg_rng, glove_rng = (
            np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(4)
        )
        self.rng = glove_rng
        self.pose = PoseModel(hand, operator_poses(hand, operator))
        phys = Physiology.for_operator(operator, amplifier.channels)
        if redon_seed is not None:
            phys = phys.donned(np.random.default_rng(redon_seed))
        if band_turn:
            phys = Physiology(np.roll(phys.gains, band_turn, axis=0), phys.full_scale_counts)
        self.emg = EmgGenerator(phys, fs_hz, emg_rng, amplifier)
        self.motion = SmoothNoise(3, motion_cutoff_hz, fs_hz, motion_rng)
        self.tremor = SmoothNoise(3, dynamics.tremor_hz, fs_hz, tremor_rng)
        self.dynamics = dynamics
        self.segments = segments
        self.sample = 0
        self._bounds = np.cumsum([0] + [round(s.duration_s * fs_hz) for s in segments or []])
        self._latent = np.array([0.3, 0.6, 0.3])
        self._efforts = np.zeros(len(GESTURES))
        self._frozen = self._latent.copy()
        self._wrist = start_wrist(segments)
        self._wrist_from = self._wrist.copy()
        self._seg_index = -1
        self._pose_target: np.ndarray | None = None
        self._live: Segment | None = None
        self._glove_state: np.ndarray | None = None

    def perform(self, gesture: str | None) -> None:
        """Start a gesture of GESTURES at full effort (a wrist motion, a grasp grip) or end it
        (None) now, whatever the script."""
        if gesture is not None and gesture not in GESTURES:
            raise ValueError(f"unknown gesture {gesture!r}: use one of {', '.join(GESTURES)}")
        self.act(None if gesture is None else _live_segment(gesture))

    def act(self, segment: Segment | None) -> None:
        """Behave as ``segment`` from now on, whatever the script (None: back to the script).
        Its duration is ignored; a contraction holds the pose the hand has when it starts."""
        starts = segment is not None and segment.kind == "contraction"
        if starts and (self._live is None or self._live.kind != "contraction"):
            self._frozen = self._latent.copy()
        self._live = segment

    def hold_pose(self, name: str | None) -> None:
        """Move the hand to one of the operator's calibration poses (None: back to the script)."""
        self._pose_target = None if name is None else self.pose.poses[name]

    @property
    def total_samples(self) -> int | None:
        return None if self.segments is None else int(self._bounds[-1])

    @property
    def done(self) -> bool:
        return self.segments is not None and self.sample >= self._bounds[-1]

    def _segment_at(self, i: int) -> tuple[int, Segment]:
        if self.segments is None:
            return 0, Segment("free", np.inf)
        k = int(np.searchsorted(self._bounds, i, side="right") - 1)
        k = min(k, len(self.segments) - 1)
        return k, self.segments[k]

    def generate(self, n: int, wrist_m: np.ndarray | None = None) -> Chunk:
        """The next ``n`` samples; ``wrist_m`` (n, 3) sets the wrist's path instead of the
        script."""
        free_z = self.motion.draw(n)
        dyn = self.dynamics
        tremor = dyn.hold_tremor * self.tremor.draw(n)
        free = np.stack(
            [
                0.3 + 0.2 * np.tanh(free_z[:, 0]),
                0.5 + 0.5 * np.tanh(1.2 * free_z[:, 1]),
                0.5 + 0.5 * np.tanh(-0.6 * free_z[:, 1] + 0.9 * free_z[:, 2]),
            ],
            axis=1,
        )
        k_pose = 1.0 - np.exp(-1.0 / (dyn.pose_lag_s * self.fs_hz))
        k_gest = 1.0 - np.exp(-1.0 / (dyn.gesture_lag_s * self.fs_hz))
        latent = np.empty((n, 3))
        gest = np.empty((n, len(GESTURES)))
        wrist = np.empty((n, 3))
        labels = np.empty(n, np.int8)
        for j in range(n):
            i = self.sample + j
            k, seg = self._segment_at(i)
            if self._live is not None:
                seg = self._live
            if k != self._seg_index:
                self._seg_index = k
                self._frozen = self._latent.copy()
                self._wrist_from = self._wrist.copy()
            labels[j] = LABEL_NAMES.index(seg.label)
            if seg.kind == "free":
                target = free[j]
            elif seg.kind == "hold":
                target = np.asarray(seg.latent if seg.latent else self._frozen) + tremor[j]
            elif seg.kind == "spread":
                target = _SPREAD_POSE
            elif seg.kind == "grip":
                target = dyn.grasp_shape(seg.grasp) + tremor[j]  # type: ignore[arg-type]
            elif seg.kind == "wrist" and seg.latent:
                target = np.asarray(seg.latent) + tremor[j]
            else:
                target = self._frozen
            self._latent += k_pose * (np.clip(target, 0, 1) - self._latent)
            want = np.zeros(len(GESTURES))
            if seg.label != "normal":
                want[GESTURES.index(seg.label)] = seg.effort
            self._efforts += k_gest * (want - self._efforts)
            if seg.wrist_to_m is not None and self.segments is not None:
                start, stop = self._bounds[k], self._bounds[k + 1]
                f = (i + 1 - start) / max(stop - start, 1)
                self._wrist = self._wrist_from + f * (np.asarray(seg.wrist_to_m) - self._wrist_from)
            if wrist_m is not None:
                self._wrist = wrist_m[j]
            latent[j] = self._latent
            gest[j] = self._efforts
            wrist[j] = self._wrist
        self.sample += n
        act = activations(latent, gest[:, 0], gest[:, 1], gest[:, 2:6], gest[:, 6:])
        glove = self._with_wrist(self.pose.angles(latent), gest[:, 2:6])
        if self._pose_target is not None:
            start = glove[0] if self._glove_state is None else self._glove_state
            decay = (1.0 - k_pose) ** np.arange(1, n + 1)[:, None]
            glove = self._pose_target + (start - self._pose_target) * decay
        if n:
            self._glove_state = glove[-1].copy()
        glove = glove + dyn.glove_noise_rad * self.rng.standard_normal(glove.shape)
        return Chunk(self.emg.generate(act), glove, latent, labels, wrist)

    def _with_wrist(self, glove: np.ndarray, wrist_efforts: np.ndarray) -> np.ndarray:
        """Glove angles with the wrist joints (if the hand model has them) bent by the motions."""
        names = self.pose.model.joint_names
        if "WristPitch" not in names or "WristYaw" not in names:
            return glove
        cols = [names.index("WristPitch"), names.index("WristYaw")]
        glove = glove.copy()
        glove[:, cols] += wrist_efforts @ _WRIST_ANGLES_RAD
        return self.pose.model.clip(glove)


def _live_segment(gesture: str) -> Segment:
    if gesture in WRIST_MOTIONS:
        return Segment("wrist", np.inf, wrist=gesture)
    if gesture in GRASPS:
        return Segment("grip", np.inf, grasp=gesture)
    return Segment(gesture, np.inf)  # type: ignore[arg-type]
