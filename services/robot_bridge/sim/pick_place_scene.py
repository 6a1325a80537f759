"""The rig of the paper's user study in pybullet: a table with a line across it, the SDH on the
7-DOF arm, and one object of the study set at its start. Pure simulation, no zenoh.

Objects start on the near side of the line (y < ``line_y_m``) and are carried across it; a
stacking cup is carried onto the cup before it, which stands on the far side. ``observe``
turns the scene into the trial scorer's observation (services/robot_bridge/sim/trial_scoring.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from common import grasp_scene as scene
from services.robot_bridge.sim.arm import ArmConfig, ArmWithHand, CartesianController
from services.robot_bridge.sim.objects import ObjectSpec, build, tilt_rad
from services.robot_bridge.sim.physics_client import bullet_client
from services.robot_bridge.sim.sdh_hand import SdhHand
from services.robot_bridge.sim.simulation import urdf_path
from services.robot_bridge.sim.trial_scoring import Observation

PALM_DOWN_XYZW = scene.PALM_DOWN_XYZW  # the wrist frame is the palm frame turned by this
RESTING_SPEED_M_S = 0.02
RESTING_TURN_RAD_S = 0.5


@dataclass(frozen=True)
class Layout:
    table_top_z_m: float = scene.TABLE_TOP_Z_M
    start_xy_m: tuple[float, float] = (0.05, -0.15)
    line_y_m: float = 0.0
    stack_base_xy_m: tuple[float, float] = (0.05, 0.15)  # also where other objects go
    timestep_s: float = 1.0 / 500.0
    solver_iterations: int = 50
    friction: float = 1.0
    finger_velocity_rad_s: float = 1.0


class PickPlaceScene:
    """Call :meth:`load` for each trial's object, then :meth:`step` and :meth:`observe`."""

    def __init__(self, layout: Layout | None = None, arm: ArmConfig | None = None, gui=False):
        self.layout = c = layout or Layout()
        self.p = bullet_client(gui)
        p = self.p
        p.setGravity(0, 0, -9.81)
        p.setPhysicsEngineParameter(
            fixedTimeStep=c.timestep_s, numSolverIterations=c.solver_iterations
        )
        half = [0.45, 0.45, c.table_top_z_m / 2]
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[0.6, 0.45, 0.3, 1])
        self.table = p.createMultiBody(0, shape, visual, [0, 0, c.table_top_z_m / 2])
        p.changeDynamics(self.table, -1, lateralFriction=c.friction)
        line = p.createVisualShape(
            p.GEOM_BOX, halfExtents=[0.45, 0.004, 0.0005], rgbaColor=[1, 1, 1, 1]
        )
        p.createMultiBody(0, -1, line, [0, c.line_y_m, c.table_top_z_m + 0.0005])
        self.arm = ArmWithHand(p, urdf_path(), arm)
        self.hand = SdhHand(p, self.arm.body, c.friction, c.finger_velocity_rad_s)
        self.controller = CartesianController(self.arm)
        self.time_s = 0.0
        self.spec: ObjectSpec | None = None
        self.object: int | None = None
        self.base_spec: ObjectSpec | None = None
        self.base: int | None = None
        self._last: tuple[float, Observation] | None = None  # (scene time, observation)

    def load(self, spec: ObjectSpec, base: ObjectSpec | None = None) -> None:
        """Put ``spec`` at the start; for a stacking cup, ``base`` (the cup it goes on) stands
        on the far side."""
        for body in (self.object, self.base):
            if body is not None:
                self.p.removeBody(body)
        self.spec, self.base_spec = spec, base
        self.object = build(self.p, spec, self._start(spec))
        self._last = None
        self.base = None
        if spec.task == "stack" and base is not None:
            x, y = self.layout.stack_base_xy_m
            self.base = build(self.p, base, (x, y, self.layout.table_top_z_m + base.rest_height_m))

    def _start(self, spec: ObjectSpec) -> tuple[float, float, float]:
        x, y = self.layout.start_xy_m
        return (x, y, self.layout.table_top_z_m + spec.rest_height_m)

    def reset_object(self) -> None:
        """Stand the object back at its start (after a knock-over)."""
        assert self.spec is not None and self.object is not None
        orn = self.p.getQuaternionFromEuler([0, np.pi / 2, 0] if self.spec.lying else [0, 0, 0])
        self.p.resetBasePositionAndOrientation(self.object, self._start(self.spec), orn)
        self.p.resetBaseVelocity(self.object, [0, 0, 0], [0, 0, 0])
        self._last = None

    def step(self, n: int = 1) -> None:
        """One control period of n physics steps: the arm's controller moves its setpoint,
        then the physics runs; the hand's stall flags from the mean velocity over the steps."""
        self.controller.update(n * self.layout.timestep_s)
        before, _, _ = self.hand.joint_state()
        for _ in range(n):
            self.p.stepSimulation()
        dt = n * self.layout.timestep_s
        self.time_s += dt
        self.hand.update_stall(before, dt)

    # -- what the bridge service drives (the same calls as the gantry's SdhSimulation) --
    @property
    def config(self) -> Layout:
        return self.layout

    @property
    def stalled(self) -> dict[str, bool]:
        return self.hand.stalled

    def set_hand_targets(self, targets: dict[str, float]) -> None:
        self.hand.set_targets(targets)

    def set_wrist_target(self, position_m, palm_xyzw=None) -> None:
        """Wrist position (m) and palm orientation (xyzw, default facing down) for the arm."""
        palm = PALM_DOWN_XYZW if palm_xyzw is None else palm_xyzw
        wrist = self.p.multiplyTransforms([0, 0, 0], palm, [0, 0, 0], PALM_DOWN_XYZW)[1]
        self.controller.set_target(position_m, wrist)

    def hold_arm(self) -> None:
        """Stop the arm: the Cartesian controller's target becomes its setpoint now."""
        c = self.controller
        c.set_target(c.setpoint_pos.copy(), c.setpoint_orn.copy())

    def joint_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.hand.joint_state()

    def fingers_touching_object(self) -> set[str]:
        return self.hand.fingers_touching(self.object) if self.object is not None else set()

    def object_height_m(self) -> float:
        return float(self.object_position_m()[2] - self.layout.table_top_z_m)

    def object_lifted(self) -> bool:
        """Held by the hand now (the last observation when it was made at this instant)."""
        last = self._last
        if last is None or last[0] != self.time_s:
            self.observe(0.0)
            last = self._last
        assert last is not None
        return last[1].held

    def object_position_m(self) -> np.ndarray:
        assert self.object is not None
        return np.array(self.p.getBasePositionAndOrientation(self.object)[0])

    def view(self) -> dict:
        """What an operator watching the rig sees: the object (position, bounding box, whether
        it lies along x), where it should go (x, y, height of the surface), the wrist, each
        finger's distance from the object and how wide the hand is open (m)."""
        assert self.spec is not None and self.object is not None
        lo, hi = self.p.getAABB(self.object)
        x, y = self.layout.stack_base_xy_m
        surface = self.layout.table_top_z_m
        if self.base is not None and self.base_spec is not None:
            surface += self.base_spec.top_height_m
        return {
            "object_position_m": self.object_position_m().tolist(),
            "object_extent_m": (np.array(hi) - np.array(lo)).tolist(),
            "object_lying": self.spec.lying,
            "goal_position_m": [x, y, surface],
            "wrist_position_m": self.arm.wrist_pose()[0].tolist(),
            "finger_gaps_m": self.hand.finger_gaps_m(self.object),
            "hand_opening_m": self.hand.opening_m(),
        }

    def camera_image(self, width: int = 320, height: int = 240) -> np.ndarray:
        """An RGB picture of the rig (height, width, 3) uint8, rendered without a display."""
        p = self.p
        view = p.computeViewMatrix(
            [0.75, -0.75, 1.05], [0.05, 0.0, self.layout.table_top_z_m], [0, 0, 1]
        )
        proj = p.computeProjectionMatrixFOV(50, width / height, 0.05, 5.0)
        img = p.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER)[2]
        return np.asarray(img, np.uint8).reshape(height, width, 4)[:, :, :3]

    def observe(self, t_s: float) -> Observation:
        p, spec, obj = self.p, self.spec, self.object
        assert spec is not None and obj is not None
        supports = [self.table] + ([self.base] if self.base is not None else [])
        on_support = any(p.getContactPoints(obj, s) for s in supports)
        lin, ang = p.getBaseVelocity(obj)
        still = np.linalg.norm(lin) < RESTING_SPEED_M_S and np.linalg.norm(ang) < RESTING_TURN_RAD_S
        held = len(self.hand.fingers_touching(obj)) >= 2 and not on_support
        pos = self.object_position_m()
        if spec.task == "stack" and self.base is not None:
            base_top = self.layout.table_top_z_m + self.base_spec.top_height_m  # type: ignore[union-attr]
            at_goal = bool(p.getContactPoints(obj, self.base)) and pos[2] > base_top
        else:
            at_goal = pos[1] > self.layout.line_y_m + 0.01
        obs = Observation(
            t_s=t_s,
            held=held,
            resting=on_support and still,
            upright=tilt_rad(p, obj, spec) < spec.upright_tolerance_rad,
            at_goal=at_goal,
            off_table=bool(pos[2] < self.layout.table_top_z_m - 0.02),
        )
        self._last = (self.time_s, obs)
        return obs

    def close(self) -> None:
        self.p.disconnect()
