"""pybullet simulation of the Schunk SDH on an x-y-z gantry, a table and one object.

Settings from docs/architecture.md (pybullet): 1/500 s steps, 50 solver iterations, friction
anchors, lateral friction 1.0 on fingers and object, explicit motor velocity and force limits, a
gear constraint that mirrors the second knuckle. Runs in DIRECT mode unless ``gui`` is set.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from common import grasp_scene as scene
from services.robot_bridge.sim.physics_client import bullet_client
from services.robot_bridge.sim.sdh_hand import FINGERS, HAND_JOINTS, SdhHand

__all__ = ["FINGERS", "HAND_JOINTS", "SdhSimulation", "SimConfig", "urdf_path"]
GANTRY = ("gantry_x", "gantry_y", "gantry_z")


def urdf_path() -> Path:
    return Path(str(resources.files("services.robot_bridge.sim") / "models" / "sdh_gantry.urdf"))


@dataclass(frozen=True)
class SimConfig:
    timestep_s: float = 1.0 / 500.0
    solver_iterations: int = 50
    finger_velocity_rad_s: float = 1.0
    gantry_velocity_m_s: float = 0.25
    gantry_force_n: float = 500.0
    friction: float = 1.0
    table_top_z_m: float = scene.TABLE_TOP_Z_M
    object_xy_m: tuple[float, float] = scene.OBJECT_XY_M
    object_radius_m: float = 0.022
    object_height_m: float = 0.12
    object_mass_kg: float = 0.1
    gui: bool = False


class SdhSimulation:
    """Position-controlled SDH. Joint angles in rad, positions in m."""

    def __init__(
        self, config: SimConfig | None = None, wrist_m: tuple[float, float, float] | None = None
    ):
        self.config = c = config or SimConfig()
        self.p = bullet_client(c.gui)
        p = self.p
        p.setGravity(0, 0, -9.81)
        p.setPhysicsEngineParameter(
            fixedTimeStep=c.timestep_s, numSolverIterations=c.solver_iterations
        )
        self.time_s = 0.0
        self._build_table()
        if wrist_m is None:
            x, y = c.object_xy_m
            wrist_m = (x, y, c.table_top_z_m + scene.APPROACH_HEIGHT_M)
        flags = p.URDF_USE_INERTIA_FROM_FILE | p.URDF_USE_IMPLICIT_CYLINDER
        self.hand = p.loadURDF(str(urdf_path()), useFixedBase=True, flags=flags)
        self.fingers = SdhHand(p, self.hand, c.friction, c.finger_velocity_rad_s)
        self.joint_index = self.fingers.joint_index
        for name, value in zip(GANTRY, wrist_m, strict=True):
            p.resetJointState(self.hand, self.joint_index[name], value)
        self.wrist_target = np.asarray(wrist_m, float)
        self.set_wrist_target(self.wrist_target)
        self.object = self._build_object()

    def _build_table(self) -> None:
        p, c = self.p, self.config
        half = [0.4, 0.4, c.table_top_z_m / 2]
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[0.6, 0.45, 0.3, 1])
        self.table = p.createMultiBody(0, shape, visual, [0, 0, c.table_top_z_m / 2])
        p.changeDynamics(self.table, -1, lateralFriction=c.friction)

    def _build_object(self) -> int:
        p, c = self.p, self.config
        shape = p.createCollisionShape(
            p.GEOM_CYLINDER, radius=c.object_radius_m, height=c.object_height_m
        )
        visual = p.createVisualShape(
            p.GEOM_CYLINDER,
            radius=c.object_radius_m,
            length=c.object_height_m,
            rgbaColor=[0.2, 0.5, 0.9, 1],
        )
        x, y = c.object_xy_m
        body = p.createMultiBody(
            c.object_mass_kg, shape, visual, [x, y, c.table_top_z_m + c.object_height_m / 2]
        )
        p.changeDynamics(
            body,
            -1,
            lateralFriction=c.friction,
            spinningFriction=0.001,
            rollingFriction=0.001,
            frictionAnchor=1,
        )
        return body

    def set_hand_targets(self, targets: dict[str, float]) -> None:
        """Position targets (rad) by joint name; clipped to the joint limits."""
        self.fingers.set_targets(targets)

    @property
    def stalled(self) -> dict[str, bool]:
        return self.fingers.stalled

    def set_wrist_target(self, position_m: np.ndarray, palm_xyzw=None) -> None:
        """Wrist (palm base) target position in the world frame, m; the palm faces down (the
        gantry cannot turn it: ``palm_xyzw`` is ignored)."""
        self.wrist_target = np.asarray(position_m, float)
        for name, value in zip(GANTRY, self.wrist_target, strict=True):
            self.p.setJointMotorControl2(
                self.hand,
                self.joint_index[name],
                self.p.POSITION_CONTROL,
                targetPosition=float(value),
                force=self.config.gantry_force_n,
                maxVelocity=self.config.gantry_velocity_m_s,
            )

    def hold_arm(self) -> None:
        """Stop the wrist where it is now (the gantry's measured position becomes its target)."""
        here = [self.p.getJointState(self.hand, self.joint_index[n])[0] for n in GANTRY]
        self.set_wrist_target(np.array(here))

    def step(self, n: int = 1) -> None:
        """Advance n physics steps, then update the stall flags with the mean joint velocity
        over those steps (contact jitter within a step does not reset a stall)."""
        before, _, _ = self.joint_state()
        for _ in range(n):
            self.p.stepSimulation()
        dt = n * self.config.timestep_s
        self.time_s += dt
        self.fingers.update_stall(before, dt)

    def joint_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions (rad), velocities (rad/s), applied motor torques (N m) of HAND_JOINTS."""
        return self.fingers.joint_state()

    def fingers_touching_object(self) -> set[str]:
        return self.fingers.fingers_touching(self.object)

    def object_height_m(self) -> float:
        """Height of the object's centre above the table top, m."""
        pos, _ = self.p.getBasePositionAndOrientation(self.object)
        return float(pos[2] - self.config.table_top_z_m)

    def object_lifted(self) -> bool:
        resting = self.config.object_height_m / 2
        touching = self.p.getContactPoints(self.table, self.object)
        return (
            self.object_height_m() > resting + 0.01
            and not touching
            and len(self.fingers_touching_object()) >= 2
        )

    def close(self) -> None:
        self.p.disconnect()
