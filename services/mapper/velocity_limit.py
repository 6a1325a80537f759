"""A limit on how fast consecutive joint targets may move (pure; no network)."""

from __future__ import annotations

import numpy as np

# three times the simulated SDH's joint speed: it bounds a jump (after a gap in the stream) without
# slowing what the hand can follow (at 1 or 2 rad/s the glove's grasps took 3 % longer)
DEFAULT_MAX_VELOCITY_RAD_S = 3.0


class VelocityLimit:
    """Moves each joint target at most ``max_velocity_rad_s`` times the time between the
    commands' source stamps (s), that time taken within [0, ``max_step_s``]: a gap in the stream
    (a decoder restarted, a link cut) ramps the hand to the new target instead of jumping, and a
    stamp from the past (a source restarted, a replay looping) moves nothing and becomes the new
    reference."""

    def __init__(self, max_velocity_rad_s: float, max_step_s: float = 0.05) -> None:
        if max_velocity_rad_s <= 0 or max_step_s <= 0:
            raise ValueError("the velocity limit and its step must be positive")
        self.max_velocity_rad_s = max_velocity_rad_s
        self.max_step_s = max_step_s
        self._q: np.ndarray | None = None
        self._stamp_s = 0.0

    def __call__(self, q_rad: np.ndarray, stamp_s: float) -> np.ndarray:
        """The target to command (rad, shape of ``q_rad``) for ``q_rad`` stamped ``stamp_s``."""
        q = np.asarray(q_rad, float)
        if self._q is None or self._q.shape != q.shape:
            self._q, self._stamp_s = q.copy(), stamp_s
            return q
        dt = min(max(stamp_s - self._stamp_s, 0.0), self.max_step_s)
        self._stamp_s = stamp_s
        step = self.max_velocity_rad_s * dt
        self._q = self._q + np.minimum(np.maximum(q - self._q, -step), step)
        return self._q.copy()
