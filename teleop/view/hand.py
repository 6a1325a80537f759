"""The SDH of `robot_bridge` (its gantry URDF) posed from a robot state, for a viewer: the
links' visual shapes as read from the URDF, and each link's pose in the world by forward
kinematics in a private pybullet DIRECT client (no physics is stepped). Metres, radians."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient

from services.robot_bridge.sim.simulation import GANTRY, SimConfig, urdf_path

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]  # x, y, z, w


@dataclass(frozen=True)
class Visual:
    """One visual shape of a link, in the link's frame: ``kind`` "box" (``size_m`` = x, y, z),
    "cylinder" (diameter, diameter, length along z) or "sphere" (diameter x 3)."""

    link: str
    kind: str
    size_m: Vec3
    position_m: Vec3
    orientation_xyzw: Quat
    rgba: tuple[float, float, float, float]


def _floats(text: str | None, n: int, default: float = 0.0) -> tuple[float, ...]:
    values = [float(v) for v in (text or "").split()]
    return tuple(values) if len(values) == n else (default,) * n


def read_visuals(urdf: str) -> list[Visual]:
    """The box, cylinder and sphere visuals of every link of a URDF document."""
    root = ET.fromstring(urdf)
    colours = {
        m.get("name"): _floats(m.find("color").get("rgba"), 4, 0.7)
        for m in root.iter("material")
        if m.find("color") is not None
    }
    out = []
    for link in root.iter("link"):
        for vis in link.iter("visual"):
            origin = vis.find("origin")
            xyz = _floats(origin.get("xyz") if origin is not None else None, 3)
            rpy = _floats(origin.get("rpy") if origin is not None else None, 3)
            material = vis.find("material")
            rgba = (0.7, 0.7, 0.7, 1.0)
            if material is not None:
                colour = material.find("color")
                rgba = (
                    _floats(colour.get("rgba"), 4, 0.7)
                    if colour is not None
                    else colours.get(material.get("name"), rgba)
                )
            geometry = vis.find("geometry")
            shape = geometry[0] if geometry is not None and len(geometry) else None
            if shape is None or shape.tag not in ("box", "cylinder", "sphere"):
                continue
            if shape.tag == "box":
                size = _floats(shape.get("size"), 3)
            elif shape.tag == "cylinder":
                d = 2 * float(shape.get("radius", 0))
                size = (d, d, float(shape.get("length", 0)))
            else:
                d = 2 * float(shape.get("radius", 0))
                size = (d, d, d)
            out.append(
                Visual(
                    link.get("name"),
                    shape.tag,
                    size,
                    xyz,
                    tuple(pybullet.getQuaternionFromEuler(rpy)),
                    rgba,
                )
            )
    return out


class PosedHand:
    """The gantry-mounted SDH: ``link_poses`` for joint angles (rad, by name) and a wrist
    position (m, world frame; the gantry's three prismatic joints)."""

    BASE = "world"

    def __init__(self) -> None:
        path = urdf_path()
        self.visuals = read_visuals(path.read_text())
        self.p = BulletClient(connection_mode=pybullet.DIRECT)
        self.body = self.p.loadURDF(str(path), useFixedBase=True)
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {}
        for i in range(self.p.getNumJoints(self.body)):
            info = self.p.getJointInfo(self.body, i)
            self.joint_index[info[1].decode()] = i
            self.link_index[info[12].decode()] = i
        self.links = [self.BASE, *self.link_index]
        self._scene: tuple[int, int] | None = None

    def link_poses(
        self, positions_rad: Mapping[str, float], wrist_m: Sequence[float]
    ) -> dict[str, tuple[Vec3, Quat]]:
        """World pose (position m, orientation xyzw) of every link frame; joints the robot
        state does not name keep their last angle."""
        for name, value in zip(GANTRY, wrist_m, strict=True):
            self.p.resetJointState(self.body, self.joint_index[name], float(value))
        for name, value in positions_rad.items():
            if name in self.joint_index:
                self.p.resetJointState(self.body, self.joint_index[name], float(value))
        poses: dict[str, tuple[Vec3, Quat]] = {self.BASE: ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))}
        for link, i in self.link_index.items():
            state = self.p.getLinkState(self.body, i, computeForwardKinematics=True)
            poses[link] = (tuple(state[4]), tuple(state[5]))
        return poses

    def render(
        self,
        object_m: Sequence[float] | None = None,
        width_px: int = 480,
        height_px: int = 480,
    ) -> np.ndarray:
        """An RGB image (height, width, 3) uint8 of the hand as last posed, the table and, if
        given, the object (robot_bridge's cylinder) centred at ``object_m``; pybullet's CPU
        renderer (headless). The camera looks at the palm from the front and above."""
        if self._scene is None:
            self._scene = self._build_scene()
        table, obj = self._scene
        far = (0.0, 0.0, -10.0)
        self.p.resetBasePositionAndOrientation(obj, object_m or far, (0, 0, 0, 1))
        palm = self.p.getLinkState(
            self.body, self.link_index["palm"], computeForwardKinematics=True
        )
        target = np.asarray(palm[4]) - (0.0, 0.0, 0.08)
        view = self.p.computeViewMatrixFromYawPitchRoll(target, 0.55, 35.0, -25.0, 0.0, 2)
        proj = self.p.computeProjectionMatrixFOV(50.0, width_px / height_px, 0.05, 5.0)
        _, _, rgba, _, _ = self.p.getCameraImage(
            width_px, height_px, view, proj, renderer=pybullet.ER_TINY_RENDERER
        )
        return np.asarray(rgba, np.uint8).reshape(height_px, width_px, 4)[:, :, :3]

    def _build_scene(self) -> tuple[int, int]:
        sim = SimConfig()
        half = (0.4, 0.4, sim.table_top_z_m / 2)
        table_shape = self.p.createVisualShape(
            pybullet.GEOM_BOX, halfExtents=half, rgbaColor=(0.6, 0.45, 0.3, 1)
        )
        table = self.p.createMultiBody(0, -1, table_shape, (0, 0, half[2]))
        obj_shape = self.p.createVisualShape(
            pybullet.GEOM_CYLINDER,
            radius=sim.object_radius_m,
            length=sim.object_height_m,
            rgbaColor=(0.2, 0.5, 0.9, 1),
        )
        return table, self.p.createMultiBody(0, -1, obj_shape, (0, 0, -10))

    def close(self) -> None:
        self.p.disconnect()
