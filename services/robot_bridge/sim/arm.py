"""The SDH on a 7-DOF arm (the KUKA LBR iiwa that pybullet_data ships, or Rethink's Sawyer
from its published URDF: :class:`ArmModel`) and a Cartesian controller that makes the hand's
wrist follow a pose, as the paper's arm followed the operator's wrist tracker.

The controller moves a setpoint towards the target at no more than ``max_speed_m_s`` and
``max_turn_rad_s``, solves the arm's inverse kinematics for the setpoint (pybullet, with the
elbow kept near a rest posture) and drives the joints there with velocity and torque limits.
"""

from __future__ import annotations

import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet_data

from common import grasp_scene as scene

IIWA_URDF = "kuka_iiwa/model.urdf"
ADAPTER_M = 0.02  # flange to wrist along the flange's z
# the flange's z axis points along the fingers: the hand's wrist frame is the flange turned
# half a turn about y (the wrist frame's z points back up the arm, as on the gantry)
FLANGE_TO_WRIST_RPY = (0.0, np.pi, 0.0)


@dataclass(frozen=True)
class ArmModel:
    """An arm's URDF, the link the hand is mounted on, its seven joints, a rest posture for
    work over the table (rad) and where its base stands by default (scene frame, m)."""

    name: str
    urdf: Path
    flange_link: str
    joints: tuple[str, ...]
    rest_pose_rad: tuple[float, ...]
    base_m: tuple[float, float, float]


IIWA = ArmModel(
    "iiwa",
    Path(pybullet_data.getDataPath()) / IIWA_URDF,
    "lbr_iiwa_link_7",
    tuple(f"lbr_iiwa_joint_{i}" for i in range(1, 8)),
    (0.0, 0.5, 0.0, -1.4, 0.0, 1.25, 0.0),
    (-0.45, 0.0, scene.TABLE_TOP_Z_M),
)


def arm_with_hand_urdf(gantry_urdf: Path, model: ArmModel = IIWA) -> str:
    """One URDF: the arm with the SDH of the gantry model fixed to its flange (the gantry's
    links and joints removed; the arm's meshes referred to by absolute paths)."""
    arm = ET.parse(model.urdf).getroot()
    for mesh in arm.iter("mesh"):
        mesh.set("filename", str(model.urdf.parent / mesh.get("filename", "")))
    hand = ET.parse(gantry_urdf).getroot()
    for el in hand:
        gantry = (
            el.tag == "link" and el.get("name") in {"world", "gantry_x_link", "gantry_y_link"}
        ) or (el.tag == "joint" and el.get("name", "").startswith("gantry_"))
        if not gantry and el.tag in ("link", "joint", "material"):
            arm.append(el)
    mount = ET.SubElement(arm, "joint", name="flange_to_wrist", type="fixed")
    ET.SubElement(mount, "parent", link=model.flange_link)
    ET.SubElement(mount, "child", link="wrist")
    ET.SubElement(
        mount,
        "origin",
        xyz=f"0 0 {ADAPTER_M}",
        rpy=" ".join(f"{a:.6f}" for a in FLANGE_TO_WRIST_RPY),
    )
    arm.set("name", f"{model.name}_schunk_sdh")
    return ET.tostring(arm, encoding="unicode")


@dataclass(frozen=True)
class ArmConfig:
    """``base_m``: None for the model's own place."""

    model: ArmModel = IIWA
    base_m: tuple[float, float, float] | None = None
    max_speed_m_s: float = 0.3
    max_turn_rad_s: float = 1.5
    joint_velocity_rad_s: float = 1.7
    joint_torque_nm: float = 300.0


def slerp_towards(q0: np.ndarray, q1: np.ndarray, max_angle: float) -> np.ndarray:
    """Rotate unit quaternion q0 (xyzw) towards q1 by at most ``max_angle`` rad."""
    dot = float(np.dot(q0, q1))
    if dot < 0:
        q1, dot = -q1, -dot
    angle = 2 * np.arccos(min(1.0, dot))
    if angle <= max_angle or angle < 1e-9:
        return q1
    f = max_angle / angle
    half = angle / 2
    out = (np.sin((1 - f) * half) * q0 + np.sin(f * half) * q1) / np.sin(half)
    return out / np.linalg.norm(out)


def quat_angle(q0: np.ndarray, q1: np.ndarray) -> float:
    """Angle between two orientations (xyzw), rad."""
    return float(2 * np.arccos(min(1.0, abs(float(np.dot(q0, q1))))))


class ArmWithHand:
    """The arm with the hand on its flange, one multibody in the pybullet client ``p``. The
    hand's joints are driven by their own code; this class drives the arm's seven."""

    def __init__(self, p, gantry_urdf: Path, config: ArmConfig | None = None) -> None:
        self.p, self.config = p, config or ArmConfig()
        c = self.config
        model = c.model
        with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as f:
            f.write(arm_with_hand_urdf(gantry_urdf, model))
        flags = p.URDF_USE_INERTIA_FROM_FILE | p.URDF_USE_IMPLICIT_CYLINDER
        try:
            base = c.base_m or model.base_m
            self.body = p.loadURDF(f.name, base, useFixedBase=True, flags=flags)
        finally:
            Path(f.name).unlink()
        self.joint_index = {
            p.getJointInfo(self.body, j)[1].decode(): j for j in range(p.getNumJoints(self.body))
        }
        self.wrist_link = self.joint_index["flange_to_wrist"]
        self.arm_joints = [self.joint_index[n] for n in model.joints]
        self.movable = [
            j
            for j in range(p.getNumJoints(self.body))
            if p.getJointInfo(self.body, j)[2] != p.JOINT_FIXED
        ]
        self.arm_columns = [self.movable.index(j) for j in self.arm_joints]  # in IK answers
        info = [p.getJointInfo(self.body, j) for j in self.movable]
        self.lower = np.array([i[8] for i in info])
        self.upper = np.array([i[9] for i in info])
        self.rest = np.array(model.rest_pose_rad)
        for j, q in zip(self.arm_joints, self.rest, strict=True):
            p.resetJointState(self.body, j, q)
        self._hold_others({j.get("name") for j in ET.parse(gantry_urdf).getroot().iter("joint")})
        self.drive(self.rest)

    def _hold_others(self, hand_joints: set[str]) -> None:
        """Movable joints that are neither the arm's seven nor the hand's (the Sawyer's head)
        held at zero."""
        for name, j in self.joint_index.items():
            if j in self.movable and j not in self.arm_joints and name not in hand_joints:
                force = self.config.joint_torque_nm
                self.p.setJointMotorControl2(
                    self.body, j, self.p.POSITION_CONTROL, targetPosition=0.0, force=force
                )

    def wrist_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Where the hand's wrist is: position (m), orientation (xyzw)."""
        state = self.p.getLinkState(self.body, self.wrist_link, computeForwardKinematics=True)
        return np.array(state[4]), np.array(state[5])

    def solve(self, wrist_pos: np.ndarray, wrist_orn: np.ndarray) -> np.ndarray:
        """Arm joint angles (rad) that put the wrist at the pose, near the rest posture."""
        rest = np.array([s[0] for s in self.p.getJointStates(self.body, self.movable)])
        rest[self.arm_columns] = self.rest
        q = self.p.calculateInverseKinematics(
            self.body,
            self.wrist_link,
            np.asarray(wrist_pos).tolist(),
            np.asarray(wrist_orn).tolist(),
            lowerLimits=self.lower.tolist(),
            upperLimits=self.upper.tolist(),
            jointRanges=(self.upper - self.lower).tolist(),
            restPoses=rest.tolist(),
            maxNumIterations=20,
            residualThreshold=1e-4,
        )
        cols = self.arm_columns
        return np.clip(np.array(q)[cols], self.lower[cols], self.upper[cols])

    def drive(self, q_rad: np.ndarray) -> None:
        c = self.config
        for j, q in zip(self.arm_joints, q_rad, strict=True):
            self.p.setJointMotorControl2(
                self.body,
                j,
                self.p.POSITION_CONTROL,
                targetPosition=float(q),
                force=c.joint_torque_nm,
                maxVelocity=c.joint_velocity_rad_s,
            )


class CartesianController:
    """Makes the wrist follow ``set_target`` poses within the speed limits; call ``update``
    once per control period of ``dt_s`` seconds."""

    def __init__(self, arm: ArmWithHand) -> None:
        self.arm = arm
        self.setpoint_pos, self.setpoint_orn = arm.wrist_pose()
        self.target_pos, self.target_orn = self.setpoint_pos.copy(), self.setpoint_orn.copy()
        self._driven: tuple[np.ndarray, np.ndarray] | None = None  # setpoint of the last IK

    def set_target(self, position_m, orientation_xyzw) -> None:
        q = np.asarray(orientation_xyzw, float)
        self.target_pos = np.asarray(position_m, float)
        self.target_orn = q / np.linalg.norm(q)

    def update(self, dt_s: float) -> None:
        c = self.arm.config
        step = self.target_pos - self.setpoint_pos
        dist = float(np.linalg.norm(step))
        if dist > c.max_speed_m_s * dt_s:
            step *= c.max_speed_m_s * dt_s / dist
        self.setpoint_pos = self.setpoint_pos + step
        self.setpoint_orn = slerp_towards(
            self.setpoint_orn, self.target_orn, c.max_turn_rad_s * dt_s
        )
        last = self._driven
        still = last is not None and (last[0] == self.setpoint_pos).all()
        if still and (last[1] == self.setpoint_orn).all():  # type: ignore[index]
            return  # the setpoint holds still: the joint targets stand
        self._driven = (self.setpoint_pos.copy(), self.setpoint_orn.copy())
        self.arm.drive(self.arm.solve(self.setpoint_pos, self.setpoint_orn))

    def tracking_error(self) -> tuple[float, float]:
        """Distance (m) and angle (rad) from the wrist to the target."""
        pos, orn = self.arm.wrist_pose()
        return float(np.linalg.norm(pos - self.target_pos)), quat_angle(orn, self.target_orn)
