"""The SDH's joints inside a pybullet body, wherever the hand is mounted (gantry or arm):
position targets within the joint limits, the gear that mirrors the second knuckle, per-finger
stall flags (docs/architecture.md, pybullet) and which fingers touch a body. The joints and
fingers are the SDH's hand model (common/hands/schunk_sdh.json); the URDF names its joints
the same."""

from __future__ import annotations

import numpy as np

from common.hand_model import load_hand
from services.robot_bridge.stall import StallDetector, StallRule

SDH = load_hand("schunk_sdh")
HAND_JOINTS = SDH.joint_names
FINGERS = SDH.fingers


def closure(positions_rad: dict[str, float]) -> float:
    """How closed the hand looks: the proximal joints' mean flexion over 90 degrees, 0..1."""
    flex = [positions_rad[fingers[0]] for fingers in FINGERS.values()]
    return float(np.clip(np.mean(flex) / (np.pi / 2), 0.0, 1.0))


def finger_spread(positions_rad: dict[str, float]) -> float:
    """How far the fingers look turned apart: the knuckle's angle over its range, 0..1."""
    lo, hi = SDH.lower_rad[0], SDH.upper_rad[0]
    return float(np.clip((positions_rad[SDH.joint_names[0]] - lo) / (hi - lo), 0.0, 1.0))


class SdhHand:
    """Drives the hand joints of ``body`` (found by name) in the pybullet client ``p``."""

    def __init__(self, p, body: int, friction: float, finger_velocity_rad_s: float) -> None:
        self.p, self.body, self.finger_velocity_rad_s = p, body, finger_velocity_rad_s
        self.joint_index = {
            p.getJointInfo(body, i)[1].decode(): i for i in range(p.getNumJoints(body))
        }
        self.link_finger, self.tip_finger = {}, {}
        for i in range(p.getNumJoints(body)):
            link = p.getJointInfo(body, i)[12].decode()
            for finger in FINGERS:
                if link.startswith(finger + "_"):
                    self.link_finger[i] = finger
                    if link.endswith("_distal"):
                        self.tip_finger[i] = finger
            p.changeDynamics(body, i, lateralFriction=friction, frictionAnchor=1)
        self._idx = [self.joint_index[n] for n in HAND_JOINTS]
        self.force_limits = np.array([p.getJointInfo(body, i)[10] for i in self._idx])
        self.lower = np.array([p.getJointInfo(body, i)[8] for i in self._idx])
        self.upper = np.array([p.getJointInfo(body, i)[9] for i in self._idx])
        self._gear()
        self.targets = np.zeros(len(HAND_JOINTS))
        self.set_targets(dict(zip(HAND_JOINTS, self.targets, strict=True)))
        fingers = {f: [HAND_JOINTS.index(j) for j in js] for f, js in FINGERS.items()}
        self.stall = StallDetector(self.force_limits, fingers, StallRule())
        self.stalled = {f: False for f in FINGERS}

    def _gear(self) -> None:
        p = self.p
        k1, k2 = self.joint_index["knuckle"], self.joint_index["f2_knuckle"]
        p.setJointMotorControl2(self.body, k2, p.VELOCITY_CONTROL, force=0)
        gear = p.createConstraint(
            self.body, k1, self.body, k2, p.JOINT_GEAR, [0, 0, 1], [0, 0, 0], [0, 0, 0]
        )
        p.changeConstraint(gear, gearRatio=-1, maxForce=50, erp=0.2)

    def set_targets(self, targets: dict[str, float]) -> None:
        """Position targets (rad) by joint name; clipped to the joint limits."""
        unknown = set(targets) - set(HAND_JOINTS)
        if unknown:
            raise ValueError(f"unknown hand joints {sorted(unknown)}; known: {HAND_JOINTS}")
        for name, value in targets.items():
            k = HAND_JOINTS.index(name)
            self.targets[k] = np.clip(value, self.lower[k], self.upper[k])
        p = self.p
        for k, i in enumerate(self._idx):
            p.setJointMotorControl2(
                self.body,
                i,
                p.POSITION_CONTROL,
                targetPosition=float(self.targets[k]),
                force=float(self.force_limits[k]),
                maxVelocity=self.finger_velocity_rad_s,
            )

    def joint_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions (rad), velocities (rad/s), applied motor torques (N m) of HAND_JOINTS."""
        states = self.p.getJointStates(self.body, self._idx)
        return (
            np.array([s[0] for s in states]),
            np.array([s[1] for s in states]),
            np.array([s[3] for s in states]),
        )

    def update_stall(self, before_rad: np.ndarray, dt_s: float) -> None:
        """Stall flags from the mean joint velocity since ``before_rad`` (positions dt_s ago)."""
        pos, _, eff = self.joint_state()
        self.stalled = self.stall.update(pos, (pos - before_rad) / dt_s, eff, self.targets, dt_s)

    def finger_gaps_m(self, other: int, reach_m: float = 0.15) -> list[float]:
        """Per finger (FINGERS order), the smallest distance between its distal phalanx and
        body ``other`` (m, 0 when touching; ``reach_m`` when further): an onlooker judges a
        grip by the fingertips (a tall object may touch the knuckles before any closing)."""
        gaps = dict.fromkeys(FINGERS, reach_m)
        for c in self.p.getClosestPoints(self.body, other, reach_m):
            finger = self.tip_finger.get(c[3])
            if finger is not None:
                gaps[finger] = min(gaps[finger], max(float(c[8]), 0.0))
        return [gaps[f] for f in FINGERS]

    def opening_m(self) -> float:
        """The largest distance between two fingertips (m): how wide the hand looks open."""
        tips = [max(i for i, f in self.link_finger.items() if f == finger) for finger in FINGERS]
        pos = np.array([s[0] for s in self.p.getLinkStates(self.body, tips)])
        return float(np.max(np.linalg.norm(pos[:, None] - pos[None], axis=-1)))

    def fingers_touching(self, other: int) -> set[str]:
        contacts = self.p.getContactPoints(self.body, other)
        return {self.link_finger[c[3]] for c in contacts if c[3] in self.link_finger}
