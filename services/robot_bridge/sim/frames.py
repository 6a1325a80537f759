"""PNG pictures of the pick-and-place rig at a fixed simulated-time period, rendered headless
(pybullet's TinyRenderer), for the first trials of a run."""

from __future__ import annotations

from pathlib import Path
from typing import Protocol

import numpy as np


class Camera(Protocol):
    time_s: float

    def camera_image(self) -> np.ndarray: ...


class FrameSaver:
    """Saves ``DIR/trial<k>_<t>s.png`` every ``period_s`` of simulated time, first trials."""

    def __init__(self, folder: Path | None, period_s: float, trials: int) -> None:
        self.folder, self.period_s, self.trials = folder, period_s, trials
        self.next_s = 0.0
        self.saved = 0
        if folder is not None:
            folder.mkdir(parents=True, exist_ok=True)

    def maybe_save(self, scene: Camera, trial: int) -> Path | None:
        if self.folder is None or trial >= self.trials or scene.time_s < self.next_s:
            return None
        import matplotlib.image

        self.next_s = scene.time_s + self.period_s
        path = self.folder / f"trial{trial:02d}_{scene.time_s:08.2f}s.png"
        matplotlib.image.imsave(path, scene.camera_image())
        self.saved += 1
        return path
