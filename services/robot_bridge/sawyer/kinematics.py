"""The Sawyer's kinematics from Rethink's published URDF (``model/sawyer.urdf``), in the scene's
frame: forward kinematics of the hand's wrist and inverse kinematics with the joint limits, on a
private pybullet client (DIRECT, no physics stepped). Pure: no zenoh.

Frames: the scene's world (z up, m); the arm's ``base`` link at ``base_position_m`` turned
``base_yaw_rad`` about z; Intera's endpoint, the ``right_hand`` frame on the flange; the SDH's
wrist frame ``ADAPTER_M`` along the endpoint's z, turned as on the simulated arm. A pose here
is what a command's arm pose is: the wrist's position and the palm's orientation (the wrist
frame is the palm frame turned by ``PALM_DOWN_XYZW``, as in the simulated scene), so
``PALM_DOWN_XYZW`` holds the palm facing the table.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from common import grasp_scene as scene
from services.robot_bridge.sim.arm import ADAPTER_M, FLANGE_TO_WRIST_RPY, ArmModel, quat_angle

SAWYER_URDF = Path(__file__).with_name("model") / "sawyer.urdf"
JOINTS = tuple(f"right_j{i}" for i in range(7))
ENDPOINT_LINK = "right_hand"
NEUTRAL_RAD = (0.0, -1.18, 0.0, 2.18, 0.0, 0.57, 3.3161)  # sawyer_description's named pose
IK_ROUNDS = 8  # pybullet IK solves from the current joints: repeat from each answer
# the wrist palm down 0.35 m above the object from the default base, every joint at least
# 1.49 rad inside its limits (the widest margin of IK answers from 300 random seeds)
TABLE_REST_RAD = (0.206, -0.835, -0.769, 1.554, 0.557, 1.082, 1.044)
SAWYER_ARM = ArmModel(
    "sawyer", SAWYER_URDF, ENDPOINT_LINK, JOINTS, TABLE_REST_RAD, (-0.6, 0.0, scene.TABLE_TOP_Z_M)
)


Pose = tuple[np.ndarray, np.ndarray]  # position (m), orientation (xyzw)


class SawyerKinematics:
    """``base_position_m``, ``base_yaw_rad``: where the arm's base stands in the scene."""

    def __init__(
        self,
        base_position_m: tuple[float, float, float] = (0.0, 0.0, 0.0),
        base_yaw_rad: float = 0.0,
        urdf: Path = SAWYER_URDF,
    ) -> None:
        import pybullet as pb  # here: its import prints a banner (not for --help)
        from pybullet_utils.bullet_client import BulletClient

        self.p = BulletClient(connection_mode=pb.DIRECT)
        base_q = self.p.getQuaternionFromEuler((0.0, 0.0, base_yaw_rad))
        self.body = self.p.loadURDF(str(urdf), base_position_m, base_q, useFixedBase=True)
        self.base: Pose = (np.asarray(base_position_m, float), np.asarray(base_q, float))
        index = {
            self.p.getJointInfo(self.body, j)[1].decode(): j
            for j in range(self.p.getNumJoints(self.body))
        }
        self.joint_index = [index[n] for n in JOINTS]
        self.endpoint_link = index[ENDPOINT_LINK]
        self.movable = [
            j
            for j in range(self.p.getNumJoints(self.body))
            if self.p.getJointInfo(self.body, j)[2] != self.p.JOINT_FIXED
        ]
        info = [self.p.getJointInfo(self.body, j) for j in self.joint_index]
        self.lower_rad = np.array([i[8] for i in info])
        self.upper_rad = np.array([i[9] for i in info])
        self.max_velocity_rad_s = np.array([i[11] for i in info])
        flange_to_wrist = self.p.getQuaternionFromEuler(FLANGE_TO_WRIST_RPY)
        palm_in_wrist = self.p.invertTransform([0, 0, 0], scene.PALM_DOWN_XYZW)
        pos, orn = self.p.multiplyTransforms([0, 0, ADAPTER_M], flange_to_wrist, *palm_in_wrist)
        self.wrist_offset: Pose = (np.array(pos), np.array(orn))  # the endpoint to the pose
        self.offset_inverse = self.p.invertTransform(*self.wrist_offset)
        self.set(np.array(NEUTRAL_RAD))
        self.movable_limits = self._limits_of_movable()  # the IK's, once: the head never moves

    def set(self, q_rad: np.ndarray) -> None:
        for j, q in zip(self.joint_index, q_rad, strict=True):
            self.p.resetJointState(self.body, j, float(q))

    def _endpoint_world(self) -> Pose:
        s = self.p.getLinkState(self.body, self.endpoint_link, computeForwardKinematics=True)
        return np.array(s[4]), np.array(s[5])

    def wrist_pose(self, q_rad: np.ndarray) -> Pose:
        """The SDH's wrist (position, palm orientation) in the scene for joints ``q_rad``
        (7, rad)."""
        self.set(q_rad)
        return self._wrist_of(*self._endpoint_world())

    def _wrist_of(self, position_m, orientation_xyzw) -> Pose:
        pos, orn = self.p.multiplyTransforms(position_m, orientation_xyzw, *self.wrist_offset)
        return np.array(pos), np.array(orn)

    def wrist_from_endpoint(self, position_m, orientation_xyzw) -> Pose:
        """The SDH's wrist in the scene from Intera's endpoint pose (in the arm's base frame)."""
        pos, orn = self.p.multiplyTransforms(*self.base, position_m, orientation_xyzw)
        return self._wrist_of(pos, orn)

    def endpoint_in_base(self, q_rad: np.ndarray) -> Pose:
        """Intera's endpoint pose (the ``right_hand`` frame in the arm's base frame)."""
        self.set(q_rad)
        inv = self.p.invertTransform(*self.base)
        pos, orn = self.p.multiplyTransforms(*inv, *self._endpoint_world())
        return np.array(pos), np.array(orn)

    def solve(
        self, position_m, orientation_xyzw, seed_rad: np.ndarray
    ) -> tuple[np.ndarray, float, float]:
        """Joints (7, rad, within the limits) that put the wrist at the pose, searched from
        ``seed_rad``, and how far the wrist stays from it (m, rad)."""
        target = self.p.multiplyTransforms(position_m, orientation_xyzw, *self.offset_inverse)
        q = np.clip(np.asarray(seed_rad, float), self.lower_rad, self.upper_rad)
        lower, upper = self.movable_limits
        for _ in range(IK_ROUNDS):
            self.set(q)
            solution = self.p.calculateInverseKinematics(
                self.body,
                self.endpoint_link,
                target[0],
                target[1],
                lowerLimits=lower,
                upperLimits=upper,
                jointRanges=[u - lo for lo, u in zip(lower, upper, strict=True)],
                restPoses=self._rest_of_movable(q),
                maxNumIterations=50,
                residualThreshold=1e-5,
            )
            by_joint = dict(zip(self.movable, solution, strict=True))
            q = np.clip([by_joint[j] for j in self.joint_index], self.lower_rad, self.upper_rad)
        pos, orn = self.wrist_pose(q)
        return q, float(np.linalg.norm(pos - position_m)), quat_angle(orn, orientation_xyzw)

    def _limits_of_movable(self) -> tuple[list[float], list[float]]:
        """Every movable joint's limits; the head's pinned where it is (it is not ours)."""
        lower, upper = [], []
        for j in self.movable:
            if j in self.joint_index:
                k = self.joint_index.index(j)
                lower.append(float(self.lower_rad[k]))
                upper.append(float(self.upper_rad[k]))
            else:
                here = self.p.getJointState(self.body, j)[0]
                lower.append(here - 1e-3)
                upper.append(here + 1e-3)
        return lower, upper

    def _rest_of_movable(self, q: np.ndarray) -> list[float]:
        by_joint = dict(zip(self.joint_index, q, strict=True))
        return [float(by_joint.get(j, self.p.getJointState(self.body, j)[0])) for j in self.movable]

    def close(self) -> None:
        self.p.disconnect()
