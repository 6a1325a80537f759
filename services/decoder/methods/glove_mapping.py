"""The shape shared by the dataglove mappings that drive robot joints directly (the earlier
baselines the paper's dataglove figures compare with: joint_map, fingertip_map). Each maps one
glove reading (J,) rad to a robot posture (N,) rad; the decoder publishes that posture
(``joints_rad``) and, as psi, the posture seen in T. They learn nothing: ``fit`` only builds
the mapping from the two hand models, so a model file holds nothing but their names.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from common.calibration import human_map
from common.hand_model import HandModel, load_hand
from common.subspace import SubspaceMap
from services.decoder.methods.base import Decoded
from services.decoder.methods.glove import GloveInput


class GloveToRobotMapping(GloveInput):
    """A glove -> robot posture mapping. Fitted: ``human_``, ``robot_``, ``robot_map_`` and
    what :meth:`build` adds. Subclasses give ``card``, :meth:`build` and :meth:`joints`."""

    def __init__(self, human="human_cyberglove22", robot="schunk_sdh", calibration=None):
        self.human = human
        self.robot = robot
        self.calibration = calibration

    def fit(self, X=None, y=None, **_: Any) -> GloveToRobotMapping:
        self.human_ = human_map(load_hand(self.human), self.calibration).model
        self.robot_ = load_hand(self.robot)
        self.robot_map_ = SubspaceMap.for_hand(self.robot_)
        self.build()
        return self

    def build(self) -> None:
        """Prepare the mapping from ``human_`` and ``robot_``."""
        raise NotImplementedError

    def joints(self, angles_rad: np.ndarray, previous_rad: np.ndarray | None = None) -> np.ndarray:
        """Robot joint angles (N,) rad for one glove reading (J,) rad; ``previous_rad``: the
        posture it gave for the reading before (None at the start)."""
        raise NotImplementedError

    def glove_model(self) -> HandModel:
        return self.human_

    def stepper(self, **_: Any) -> PostureStepper:
        if not hasattr(self, "robot_map_"):
            self.fit()
        return PostureStepper(self)


class PostureStepper:
    """One glove reading (J,) or (1, J) rad per step -> the robot posture and its psi."""

    def __init__(self, method: GloveToRobotMapping) -> None:
        self.method = method
        self.previous_rad: np.ndarray | None = None

    def step(self, angles: np.ndarray, stalled: bool = False) -> Decoded:
        m = self.method
        q = m.joints(np.asarray(angles, float), self.previous_rad)
        self.previous_rad = q
        psi = m.robot_map_.to_subspace(q)
        return Decoded(psi, "normal", "none", joints_rad=q, robot_hand=m.robot_.name)
