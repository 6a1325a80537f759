"""Dataglove fingertip mapping, the other earlier teleoperation mapping the paper's dataglove
figures compare with (Meeker et al. 2018: 56.7-62.3 s against the subspace's 27.5 s), after
Rohling et al. 1993's optimised fingertip mapping.

Each robot finger follows one human finger (the robot hand model's ``human_fingers``; the SDH's
thumb the thumb, fingers 1 and 2 the index and middle fingers). The fingertips' positions in
the palm frame come from the hand models' ``fingertips`` chains (common/hand_kinematics.py).
One affine map takes the human fingertips together (their positions side by side, so that how
far the index and middle tips spread shows too) to targets for the robot fingertips, and the
posture is the one whose fingertips come nearest those targets within the joint limits: a few
damped least-squares steps (Wampler 1986) per reading from the posture before, as
teleoperation IK runs at the stream's rate. The affine map is fitted once, by least squares, on
pairs of postures the two hands take at the same points of a grid over T (their workspaces
made to correspond, as Rohling's optimisation does); between those points the mapping follows
the fingertips, not T. It learns nothing from the operator.
"""

from __future__ import annotations

import itertools

import numpy as np

from common.hand_kinematics import fingertip_positions
from common.hand_model import HandModel
from common.method_card import MethodCard
from common.subspace import SubspaceMap
from services.decoder.methods.glove_mapping import GloveToRobotMapping
from services.decoder.methods.pca import NATURAL_HAND

CARD = MethodCard(
    name="fingertip_map",
    title="dataglove fingertip",
    summary="dataglove fingertip mapping: robot fingertips follow the glove's fingertips, "
    "joints by inverse kinematics (Meeker 2018's baseline; no model to train)",
    input="glove",
    targets="none",
    demo_scenario="natural_grasp",
    instructions=NATURAL_HAND,
)
GRID = np.linspace(-1.0, 1.0, 5)  # psi values per axis of the postures the maps are fitted on
STEP_RAD = 1e-6  # of the forward differences of the Jacobian
DAMPING_M = 0.01  # damping of the least-squares steps: small steps near a singular posture
ITERATIONS = 3  # least-squares steps per glove reading


def finger_pairs(human: HandModel, robot: HandModel) -> dict[str, str]:
    """Robot finger -> the human finger it follows; both need fingertip chains."""
    pairs = robot.human_fingers.get(human.name)
    if not pairs:
        raise ValueError(
            f"hand model {robot.name} names no human finger of {human.name} for its fingers "
            f"(its human_fingers: {sorted(robot.human_fingers)})"
        )
    missing = set(pairs.values()) - set(human.fingertips)
    if missing:
        raise ValueError(f"{human.name} has no fingertip chain for {sorted(missing)}")
    return pairs


def fit_tip_map(human: HandModel, robot: HandModel, pairs: dict[str, str]) -> np.ndarray:
    """The affine map (3H + 1, 3F) from the human fingertips of ``pairs`` (their positions
    side by side and 1, m) to the robot fingertips (m), least squares over the postures both
    hands take on a grid over T."""
    psi = np.array(list(itertools.product(GRID, repeat=3)))
    tips_h = fingertip_positions(human.fingertips, SubspaceMap.for_hand(human).from_subspace(psi))
    tips_r = fingertip_positions(robot.fingertips, SubspaceMap.for_hand(robot).from_subspace(psi))
    x = np.hstack([*(tips_h[h] for h in pairs.values()), np.ones((len(psi), 1))])
    return np.linalg.lstsq(x, np.hstack([tips_r[f] for f in pairs]), rcond=None)[0]


class FingertipMapMethod(GloveToRobotMapping):
    """Fingertip mapping. Fitted: ``pairs_``, ``map_`` (the affine map of fit_tip_map),
    ``probe_`` (the postures' offsets of one Jacobian, rad)."""

    card = CARD

    def build(self) -> None:
        self.pairs_ = finger_pairs(self.human_, self.robot_)
        self.map_ = fit_tip_map(self.human_, self.robot_, self.pairs_)
        self.probe_ = np.vstack([np.zeros(self.robot_.dof), STEP_RAD * np.eye(self.robot_.dof)])

    def tip_targets(self, angles_rad: np.ndarray) -> np.ndarray:
        """Where the robot fingertips should be, side by side in ``pairs_`` order (3F,) m,
        for one glove reading (J,) rad."""
        tips = fingertip_positions(self.human_.fingertips, np.reshape(angles_rad, -1))
        return np.append(np.concatenate([tips[h] for h in self.pairs_.values()]), 1.0) @ self.map_

    def joints(self, angles_rad: np.ndarray, previous_rad: np.ndarray | None = None) -> np.ndarray:
        want, fingers, r = self.tip_targets(angles_rad), list(self.pairs_), self.robot_
        q = r.origin_rad if previous_rad is None else np.asarray(previous_rad, float)
        for _ in range(ITERATIONS):
            tips = fingertip_positions(r.fingertips, q + self.probe_)
            at = np.concatenate([tips[f] for f in fingers], axis=-1)  # (1 + N, 3F) m
            jac = ((at[1:] - at[0]) / STEP_RAD).T  # (3F, N) m/rad
            gram = jac @ jac.T + DAMPING_M**2 * np.eye(len(want))
            q = r.clip(q + jac.T @ np.linalg.solve(gram, want - at[0]))
        return q
