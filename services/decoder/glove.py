"""Dataglove control (Meeker et al. 2018): glove angles -> psi through the calibrated human
model. Pure."""

from __future__ import annotations

import numpy as np

from common.subspace import SubspaceMap


class GloveDecoder:
    """Projects each glove reading (N,) rad of ``human`` into normalised T."""

    def __init__(self, human: SubspaceMap) -> None:
        if human.model.kind != "human":
            raise ValueError(f"{human.model.name} is not a human hand model")
        self.human = human

    @property
    def layout(self) -> str:
        return self.human.model.name

    def decode(self, angles_rad: np.ndarray) -> np.ndarray:
        angles = np.asarray(angles_rad, float)
        if angles.shape != (self.human.model.dof,):
            raise ValueError(
                f"glove reading has {angles.size} angles, {self.layout} has {self.human.model.dof}"
            )
        return self.human.to_subspace(angles)
