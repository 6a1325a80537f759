"""How our hand model's joints are called on a robot that names them otherwise (a ROS 2 robot's
``/joint_states``), and their effort limits for the stall rule: a file, not code.

A joint map is JSON (or TOML)::

    {"joints": {"knuckle": "sdh_knuckle_joint", "f1_prox": "sdh_finger_22_joint", ...},
     "effort_limits_nm": {"knuckle": 5.0, "f1_prox": 2.1, ...}}

Without a file: the hand model's ``ros_joint_names`` and the effort limits of the simulated
hand's URDF (the same numbers the simulation's stall rule uses)."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from common.hand_model import HandModel

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib


@dataclass(frozen=True)
class JointMap:
    ours_to_theirs: dict[str, str]
    effort_limits_nm: dict[str, float]

    def theirs(self, ours: str) -> str:
        return self.ours_to_theirs[ours]


class JointMapError(ValueError):
    """A joint map file that cannot be used; the message says why."""


def urdf_effort_limits(urdf: Path) -> dict[str, float]:
    """Joint name -> the URDF's ``<limit effort=...>`` (N m)."""
    root = ET.parse(urdf).getroot()
    out = {}
    for joint in root.iter("joint"):
        limit = joint.find("limit")
        if limit is not None and "effort" in limit.attrib:
            out[joint.attrib["name"]] = float(limit.attrib["effort"])
    return out


def load_joint_map(hand: HandModel, path: Path | None, urdf: Path | None = None) -> JointMap:
    data: dict = {}
    if path is not None:
        if not path.is_file():
            raise JointMapError(f"joint map file {path} does not exist")
        try:
            text = path.read_text()
            data = tomllib.loads(text) if path.suffix == ".toml" else json.loads(text)
        except (ValueError, tomllib.TOMLDecodeError) as exc:
            raise JointMapError(f"joint map file {path} is not valid JSON/TOML: {exc}") from exc
        unknown = set(data) - {"joints", "effort_limits_nm"}
        if unknown:
            raise JointMapError(f"joint map {path}: unknown keys {sorted(unknown)}")
    joints = {n: hand.ros_joint_names.get(n, n) for n in hand.joint_names}
    joints.update(data.get("joints", {}))
    efforts = urdf_effort_limits(urdf) if urdf is not None else {}
    limits = {n: efforts.get(n, math.inf) for n in hand.joint_names}
    limits.update({k: float(v) for k, v in data.get("effort_limits_nm", {}).items()})
    where = f"joint map {path}" if path else f"hand model {hand.name}"
    for table in ("joints", "effort_limits_nm"):
        unknown = set(data.get(table, {})) - set(hand.joint_names)
        if unknown:
            known = ", ".join(hand.joint_names)
            raise JointMapError(
                f"{where}: {table} names joints {sorted(unknown)} that hand model {hand.name} "
                f"lacks ({known})"
            )
    if len(set(joints.values())) != len(joints):
        raise JointMapError(f"{where}: two of our joints map to one robot joint: {joints}")
    return JointMap(joints, limits)
