"""psi -> robot joint targets through a hand model (pure; no network)."""

from __future__ import annotations

import math

import numpy as np

from common.hand_model import HandModel
from common.subspace import SubspaceMap

PSI_BOUND = 2.0


class PsiOutOfRange(ValueError):
    """A psi the mapper refuses to turn into a command."""


class HandMapper:
    """Maps normalised psi (3,) to joint angles (N,) rad of ``hand``, within its limits."""

    def __init__(self, hand: HandModel, psi_bound: float = PSI_BOUND) -> None:
        self.map = SubspaceMap.for_hand(hand)
        self.psi_bound = psi_bound

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.map.model.joint_names

    def joints_for(self, psi: np.ndarray) -> np.ndarray:
        psi = np.asarray(psi, float)
        values = psi.tolist()  # three floats: checked without numpy's per-call cost
        if psi.shape != (3,) or not all(map(math.isfinite, values)):
            raise PsiOutOfRange(f"psi must be 3 finite numbers, got {psi}")
        if max(map(abs, values)) > self.psi_bound:
            raise PsiOutOfRange(
                f"psi {np.array2string(psi, precision=3)} lies outside +-{self.psi_bound}: refused"
            )
        return self.map.from_subspace(psi)

    def joints_given(self, hand: str, q_rad: np.ndarray) -> np.ndarray:
        """A posture another stage mapped for hand model ``hand`` (rad), within the limits."""
        q = np.asarray(q_rad, float)
        if hand != self.map.model.name:
            raise PsiOutOfRange(
                f"joints for hand {hand!r}, this mapper drives {self.map.model.name!r}"
            )
        if q.shape != (self.map.model.dof,) or not np.all(np.isfinite(q)):
            raise PsiOutOfRange(f"{q.size} joint angles for {hand}, which has {self.map.model.dof}")
        return self.map.model.clip(q)
