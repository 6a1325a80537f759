"""The five calibration poses: instructions, and the checks on each held pose. Pure."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from common.hand_model import HandModel

INSTRUCTIONS = {
    "l_shape": "Make an 'L': thumb out to the front, fingers straight and together.",
    "spread": "Spread the fingers as wide as you can, hand flat.",
    "fist": "Close the fingers, then close the whole hand into a fist.",
    "curl": "Bend the middle joints so the fingertips touch the finger bases; knuckles straight.",
    "distal_extended": "Knuckles bent 90 degrees, fingers straight and together (a 'tabletop').",
}
# (later pose, earlier pose, axis, sign): along ``axis`` the later pose must lie beyond the
# earlier one in direction ``sign`` by a margin.
ORDER = (
    ("spread", "l_shape", 0, +1, "more spread than"),
    ("fist", "l_shape", 1, -1, "smaller than"),
    ("distal_extended", "curl", 2, -1, "less curled than"),
)


@dataclass(frozen=True)
class HeldPose:
    pose: str
    mean_rad: np.ndarray
    noise_rad: float  # largest per-joint standard deviation over the hold
    samples: int


def hold_summary(pose: str, samples: np.ndarray) -> HeldPose:
    """samples (n, joints) rad collected while the operator held ``pose``."""
    samples = np.asarray(samples, float)
    if len(samples) < 2:
        return HeldPose(
            pose, samples.mean(axis=0) if len(samples) else samples.sum(axis=0), 0.0, len(samples)
        )
    return HeldPose(pose, samples.mean(axis=0), float(samples.std(axis=0).max()), len(samples))


def problem(
    held: HeldPose,
    accepted: dict[str, np.ndarray],
    hand: HandModel,
    nominal_ranges_rad: np.ndarray,
    max_noise_rad: float,
    min_samples: int,
    margin_fraction: float = 0.3,
) -> str | None:
    """Why this held pose must be redone, or None when it is good."""
    if held.samples < min_samples:
        return (
            f"only {held.samples} glove samples during the hold (need {min_samples}): "
            "is the glove publishing?"
        )
    if held.noise_rad > max_noise_rad:
        return (
            f"too noisy: a joint moved {np.degrees(held.noise_rad):.1f} deg (std) during the "
            f"hold, at most {np.degrees(max_noise_rad):.1f} deg is accepted; hold still"
        )
    for later, earlier, axis, sign, words in ORDER:
        if held.pose != later or earlier not in accepted:
            continue
        gap = sign * (held.mean_rad - accepted[earlier]) @ hand.A[:, axis]
        need = margin_fraction * nominal_ranges_rad[axis]
        if gap < need:
            return (
                f"out of order: this pose is not clearly {words} the '{earlier}' pose "
                f"({np.degrees(gap):.0f} deg along the axis, need {np.degrees(need):.0f})"
            )
    return None
