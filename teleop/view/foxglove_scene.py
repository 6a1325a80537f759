"""The 3D scene of the live view as Foxglove scene entities: the hand's links (their URDF
shapes, each in its link's frame, which ``/tf`` moves), the simulator's table, and the object
and its goal from the task state. Metres, in the ``world`` frame unless a link's."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from foxglove.messages import (
    Color,
    CubePrimitive,
    CylinderPrimitive,
    Pose,
    Quaternion,
    SceneEntity,
    SpherePrimitive,
    Timestamp,
    Vector3,
)

from common import grasp_scene as scene
from common.messages import TaskState
from services.robot_bridge.sim.simulation import SimConfig
from teleop.view.hand import PosedHand, Visual

SIM = SimConfig()  # robot_bridge's default scene: the table and the object when no trial runs
TABLE_HALF_M = 0.4  # the simulator's table: 0.8 m square
IDENTITY = (0.0, 0.0, 0.0, 1.0)
# where robot_bridge puts the wrist when nothing says otherwise: above the object, m
DEFAULT_WRIST_M = (*scene.OBJECT_XY_M, SIM.table_top_z_m + scene.APPROACH_HEIGHT_M)


def pose(position: tuple[float, ...], xyzw: tuple[float, ...] = IDENTITY) -> Pose:
    x, y, z = position
    qx, qy, qz, qw = xyzw
    return Pose(position=Vector3(x=x, y=y, z=z), orientation=Quaternion(x=qx, y=qy, z=qz, w=qw))


def colour(rgba: tuple[float, ...]) -> Color:
    r, g, b, a = rgba
    return Color(r=r, g=g, b=b, a=a)


def _primitive(v: Visual) -> tuple[str, Any]:
    where, paint = pose(v.position_m, v.orientation_xyzw), colour(v.rgba)
    size = Vector3(x=v.size_m[0], y=v.size_m[1], z=v.size_m[2])
    if v.kind == "box":
        return "cubes", CubePrimitive(pose=where, size=size, color=paint)
    if v.kind == "cylinder":
        return "cylinders", CylinderPrimitive(
            pose=where, size=size, bottom_scale=1.0, top_scale=1.0, color=paint
        )
    return "spheres", SpherePrimitive(pose=where, size=size, color=paint)


def hand_entities(
    visuals: list[Visual], frame: Callable[[str], str], stamp: Timestamp
) -> list[SceneEntity]:
    """One entity per link (id ``hand/<link>``) in the frame ``frame(link)``, locked to it."""
    by_link: dict[str, dict[str, list]] = {}
    for v in visuals:
        field, prim = _primitive(v)
        by_link.setdefault(v.link, {}).setdefault(field, []).append(prim)
    return [
        SceneEntity(
            timestamp=stamp, frame_id=frame(link), id=f"hand/{link}", frame_locked=True, **prims
        )
        for link, prims in by_link.items()
    ]


def table_entity(stamp: Timestamp) -> SceneEntity:
    table = CubePrimitive(
        pose=pose((0.0, 0.0, SIM.table_top_z_m / 2)),
        size=Vector3(x=2 * TABLE_HALF_M, y=2 * TABLE_HALF_M, z=SIM.table_top_z_m),
        color=colour((0.6, 0.45, 0.3, 1.0)),
    )
    return SceneEntity(timestamp=stamp, frame_id=PosedHand.BASE, id="table", cubes=[table])


def object_position_m(task: TaskState) -> tuple[float, float, float]:
    """The object's centre: the task's, or robot_bridge's default cylinder at its height."""
    if task.object_position_m is not None:
        x, y, z = task.object_position_m
        return (x, y, z)
    x, y = scene.OBJECT_XY_M
    return (x, y, SIM.table_top_z_m + task.object_height_m)


def object_entity(task: TaskState, stamp: Timestamp) -> SceneEntity:
    """The object (a box of the task's extent, else the default cylinder; green once lifted)
    and, on the pick-and-place rig, a sphere at its goal."""
    paint = colour((0.2, 0.8, 0.3, 1.0) if task.lifted else (0.2, 0.5, 0.9, 1.0))
    where = pose(object_position_m(task))
    cubes, cylinders, spheres = [], [], []
    if task.object_extent_m is not None:
        ex, ey, ez = task.object_extent_m
        cubes.append(CubePrimitive(pose=where, size=Vector3(x=ex, y=ey, z=ez), color=paint))
    else:
        d = 2 * SIM.object_radius_m
        size = Vector3(x=d, y=d, z=SIM.object_height_m)
        cylinders.append(
            CylinderPrimitive(pose=where, size=size, bottom_scale=1.0, top_scale=1.0, color=paint)
        )
    if task.goal_position_m is not None:
        spheres.append(
            SpherePrimitive(
                pose=pose(tuple(task.goal_position_m)),
                size=Vector3(x=0.03, y=0.03, z=0.03),
                color=colour((0.9, 0.2, 0.2, 0.6)),
            )
        )
    return SceneEntity(
        timestamp=stamp,
        frame_id=PosedHand.BASE,
        id="object",
        cubes=cubes,
        cylinders=cylinders,
        spheres=spheres,
    )
