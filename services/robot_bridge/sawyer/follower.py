"""Wrist poses to Sawyer joint targets that are safe to send at the control rate: the pose
clipped into a workspace box around the table, a setpoint moved towards it at a bounded
Cartesian speed (as the simulated arm's controller does), inverse kinematics for the setpoint
from the last answer (so it stays on one branch), a setpoint the arm cannot reach held where it
was (never a jump to a far solution), each joint's step bounded by a velocity limit, and the
joint limits. Pure: no zenoh."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from common import grasp_scene as scene
from services.robot_bridge.sawyer.kinematics import SawyerKinematics
from services.robot_bridge.sim.arm import slerp_towards

STEP_FRACTIONS = (1.0, 0.5, 0.25, 0.1)  # of a control step's setpoint motion, tried in turn


@dataclass(frozen=True)
class Workspace:
    """A box in the scene's frame (m) that the wrist never leaves."""

    low_m: tuple[float, float, float] = (-0.45, -0.45, scene.TABLE_TOP_Z_M + 0.15)
    high_m: tuple[float, float, float] = (0.45, 0.45, scene.TABLE_TOP_Z_M + 0.65)

    def __post_init__(self) -> None:
        if not all(lo < hi for lo, hi in zip(self.low_m, self.high_m, strict=True)):
            raise ValueError(f"an empty box: low {self.low_m} is not below high {self.high_m}")

    def clip(self, position_m) -> np.ndarray:
        return np.clip(np.asarray(position_m, float), self.low_m, self.high_m)


@dataclass(frozen=True)
class FollowStep:
    """One control step: the joint targets (7, rad) and what was done to the asked pose."""

    q_rad: np.ndarray
    clipped: bool  # the pose was outside the workspace: its nearest point in it was used
    unreachable: bool  # no joints put the wrist there: the last targets were kept


class WristFollower:
    """``speed_scale``: the fraction of the URDF's joint velocity limits a step may use;
    ``max_speed_m_s`` / ``max_turn_rad_s``: how fast the setpoint moves; ``tolerance_m`` /
    ``tolerance_rad``: how far the IK answer may leave the wrist from the setpoint before the
    setpoint counts as unreachable."""

    def __init__(
        self,
        kinematics: SawyerKinematics,
        workspace: Workspace | None = None,
        speed_scale: float = 0.3,
        max_speed_m_s: float = 0.3,
        max_turn_rad_s: float = 1.5,
        tolerance_m: float = 0.005,
        tolerance_rad: float = 0.05,
    ) -> None:
        if not 0 < speed_scale <= 1:
            raise ValueError(f"speed_scale is a fraction of the joint limits, not {speed_scale}")
        self.kin, self.workspace = kinematics, workspace or Workspace()
        self.max_step_rad_s = speed_scale * kinematics.max_velocity_rad_s
        self.max_speed_m_s, self.max_turn_rad_s = max_speed_m_s, max_turn_rad_s
        self.tolerance_m, self.tolerance_rad = tolerance_m, tolerance_rad
        self.last_rad: np.ndarray | None = None
        self.goal_rad: np.ndarray | None = None
        self.setpoint: tuple[np.ndarray, np.ndarray] | None = None

    def reset(self, q_rad: np.ndarray) -> None:
        """Start again from where the arm is (after a hold or a reconnect)."""
        self.last_rad = np.clip(np.asarray(q_rad, float), self.kin.lower_rad, self.kin.upper_rad)
        self.goal_rad = self.last_rad.copy()
        self.setpoint = self.kin.wrist_pose(self.last_rad)

    def step(self, position_m, orientation_xyzw, dt_s: float) -> FollowStep:
        """Targets for the next ``dt_s`` s towards the pose (scene frame, m and xyzw)."""
        if self.last_rad is None or self.goal_rad is None or self.setpoint is None:
            raise RuntimeError("reset() the follower to the arm's joints first")
        dt_s = max(0.0, dt_s)
        asked = np.asarray(position_m, float)
        target = self.workspace.clip(asked)
        clipped = bool(np.any(target != asked))
        orn = np.asarray(orientation_xyzw, float)
        orn = orn / np.linalg.norm(orn)
        for fraction in STEP_FRACTIONS:  # near a singularity a shorter step still solves
            pos, turned = self._towards(target, orn, fraction * dt_s)
            q, err_m, err_rad = self.kin.solve(pos, turned, self.goal_rad)
            unreachable = err_m > self.tolerance_m or err_rad > self.tolerance_rad
            if not unreachable:
                self.goal_rad, self.setpoint = q, (pos, turned)
                break
        bound = self.max_step_rad_s * dt_s
        step = np.clip(self.goal_rad - self.last_rad, -bound, bound)
        self.last_rad = np.clip(self.last_rad + step, self.kin.lower_rad, self.kin.upper_rad)
        return FollowStep(self.last_rad.copy(), clipped, unreachable)

    def _towards(self, position_m: np.ndarray, orientation_xyzw: np.ndarray, dt_s: float):
        """The setpoint moved towards the pose for ``dt_s`` s at the Cartesian limits."""
        pos0, orn0 = self.setpoint
        move = position_m - pos0
        distance = float(np.linalg.norm(move))
        reach = self.max_speed_m_s * dt_s
        pos = position_m if distance <= reach else pos0 + move * (reach / distance)
        return pos, slerp_towards(orn0, orientation_xyzw, self.max_turn_rad_s * dt_s)
