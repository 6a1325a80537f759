"""Scripts for the synthetic operator, one per way a decoding method is trained or used.

Each builder returns a list of operator segments (operator.py). The grasp
scenarios reach the object of the default scene (common/grasp_scene.py), grasp it the way their
method needs, lift it and hold it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from common import grasp_scene as scene
from common.training_protocol import recalibration_schedule, training_schedule
from services.emg_source.simulated_operator.forward_model import GRASPS, WRIST_MOTIONS
from services.emg_source.simulated_operator.operator import Segment

OPEN_HAND = (0.3, 0.85, 0.2)
CLOSED_HAND = (0.3, 0.2, 0.35)
Wrist = tuple[float, float, float]


def training_protocol(
    minutes: float = 2.0, interval_s: float = 30.0, hold_s: float = 3.0, repeats: int = 2
) -> list[Segment]:
    """The paper's protocol (common/training_protocol.py) as segments: free motion between the
    holds."""
    segments: list[Segment] = []
    t = 0.0
    for start, end, gesture in training_schedule(minutes, interval_s, hold_s, repeats):
        segments.append(Segment("free", start - t))
        segments.append(Segment(gesture, end - start))  # type: ignore[arg-type]
        t = end
    segments.append(Segment("free", minutes * 60.0 - t))
    return segments


def recalibration_protocol() -> list[Segment]:
    """`teleop collect --recalibrate`'s defaults as segments: free motion, each Method 1
    gesture held 3 s with 3 s of free motion after it (15 s)."""
    holds, length_s = recalibration_schedule()
    segments: list[Segment] = []
    t = 0.0
    for start, end, gesture in holds:
        segments.append(Segment("free", start - t))
        segments.append(Segment(gesture, end - start))  # type: ignore[arg-type]
        t = end
    segments.append(Segment("free", length_s - t))
    return segments


def pose_training(hold_s: float = 3.0, repeats: int = 2) -> list[Segment]:
    """Method 4's training and force calibration: free motion, then each grasp pose held
    relaxed, at maximum contraction, relaxed again and at half effort; ``repeats`` rounds
    (86 s with the defaults). Every hold is labelled with its pose."""
    segments: list[Segment] = []
    for _ in range(repeats):
        for grasp in GRASPS:
            segments += [
                Segment("free", 4.0),
                Segment("grip", hold_s, grasp=grasp, effort=0.05),
                Segment("grip", hold_s, grasp=grasp, effort=1.0),
                Segment("grip", hold_s * 2 / 3, grasp=grasp, effort=0.05),
                Segment("grip", hold_s * 2 / 3, grasp=grasp, effort=0.5),
            ]
    return segments + [Segment("free", 2.0)]


def wrist_protocol(hold_s: float = 3.0, repeats: int = 2, sweep_s: float = 10.0) -> list[Segment]:
    """Method 3's calibration and its variance check (77 s with the defaults): the hand
    still; each wrist motion (flexion, extension, abduction, adduction) held at maximum
    voluntary contraction with rests between, ``repeats`` rounds; then ``sweep_s`` of
    alternating flexion/extension and of alternating abduction/adduction, one second each."""
    segments = [Segment("hold", hold_s, OPEN_HAND)]
    for _ in range(repeats):
        for motion in WRIST_MOTIONS:
            segments += [
                Segment("wrist", hold_s, wrist=motion),
                Segment("hold", hold_s, OPEN_HAND),
            ]
    for pair in (WRIST_MOTIONS[:2], WRIST_MOTIONS[2:]):
        for k in range(int(sweep_s)):
            segments.append(Segment("wrist", 1.0, wrist=pair[k % 2], effort=0.8))
        segments.append(Segment("hold", hold_s, OPEN_HAND))
    return segments


def _approach(object_xy_m: tuple[float, float], table_top_z_m: float) -> Callable[[float], Wrist]:
    x, y = object_xy_m
    return lambda h: (x, y, table_top_z_m + h)


def _reach_close_lift(
    at: Callable[[float], Wrist], opened: Segment, closed: Segment
) -> list[Segment]:
    """The 13 s timetable of the grasps without gestures: reach (2 s) and descend (2.5 s) in
    ``opened``, close (3 s), lift (2.5 s) and hold (3 s) in ``closed``."""
    return [
        replace(opened, duration_s=2.0, wrist_to_m=at(scene.APPROACH_HEIGHT_M)),
        replace(opened, duration_s=2.5, wrist_to_m=at(scene.GRASP_HEIGHT_M)),
        replace(closed, duration_s=3.0),
        replace(closed, duration_s=2.5, wrist_to_m=at(scene.LIFT_HEIGHT_M)),
        replace(closed, duration_s=3.0),
    ]


def grasp_scenario(
    object_xy_m: tuple[float, float] = scene.OBJECT_XY_M,
    table_top_z_m: float = scene.TABLE_TOP_Z_M,
) -> list[Segment]:
    """Method 1: reach, spread to a three-finger shape, contract to close, lift, hold (17.5 s)."""
    at = _approach(object_xy_m, table_top_z_m)
    return [
        Segment("hold", 2.0, OPEN_HAND, at(scene.APPROACH_HEIGHT_M)),
        Segment("hold", 2.5, OPEN_HAND, at(scene.GRASP_HEIGHT_M)),
        Segment("spread", 1.4),
        Segment("hold", 1.5, OPEN_HAND),
        Segment("contraction", 1.2),
        Segment("hold", 3.0, OPEN_HAND),
        Segment("hold", 2.5, OPEN_HAND, at(scene.LIFT_HEIGHT_M)),
        Segment("hold", 3.0, OPEN_HAND),
    ]


def natural_grasp_scenario(
    object_xy_m: tuple[float, float] = scene.OBJECT_XY_M,
    table_top_z_m: float = scene.TABLE_TOP_Z_M,
) -> list[Segment]:
    """Reach, close the hand around the object as one would, lift and hold (13 s): for methods
    that follow the hand's shape (glove, pca) rather than gestures."""
    return _reach_close_lift(
        _approach(object_xy_m, table_top_z_m),
        Segment("hold", 0.0, OPEN_HAND),
        Segment("hold", 0.0, CLOSED_HAND),
    )


def pose_grasp_scenario(
    object_xy_m: tuple[float, float] = scene.OBJECT_XY_M,
    table_top_z_m: float = scene.TABLE_TOP_Z_M,
    grasp: str = "power",
) -> list[Segment]:
    """Method 4: in the ``grasp`` pose, contract hard to keep the robot hand open while reaching,
    relax to close it on the object, lift and hold relaxed (13 s)."""
    return _reach_close_lift(
        _approach(object_xy_m, table_top_z_m),
        Segment("grip", 0.0, grasp=grasp, effort=0.9),
        Segment("grip", 0.0, grasp=grasp, effort=0.05),
    )


def wrist_grasp_scenario(
    object_xy_m: tuple[float, float] = scene.OBJECT_XY_M,
    table_top_z_m: float = scene.TABLE_TOP_Z_M,
) -> list[Segment]:
    """Method 3: extend the wrist to open the robot hand while reaching, flex it to close the
    hand on the object, keep flexing while lifting and holding (13 s)."""
    return _reach_close_lift(
        _approach(object_xy_m, table_top_z_m),
        Segment("wrist", 0.0, OPEN_HAND, wrist="extension"),
        Segment("wrist", 0.0, OPEN_HAND, wrist="flexion", effort=0.9),
    )


def close_scenario() -> list[Segment]:
    """Hand open for 3 s, then closing into a fist and holding it (7 s): for glove control."""
    return [Segment("hold", 3.0, (0.3, 0.9, 0.1)), Segment("hold", 4.0, (0.3, 0.0, 0.9))]


# name -> (builder taking the session length in minutes where that applies, description)
SCENARIOS: dict[str, tuple[Callable[[float], list[Segment]], str]] = {
    "training": (
        lambda minutes: training_protocol(minutes=minutes),
        "the paper's protocol: free motion, a prompted gesture every 30 s (--minutes long)",
    ),
    "recalibration": (
        lambda _: recalibration_protocol(),
        "Method 1 after the band was put on again: each gesture held once, free motion "
        "around (15 s; what teleop collect --recalibrate prompts)",
    ),
    "pose_training": (
        lambda _: pose_training(),
        "Method 4: each grasp pose held relaxed and contracted, twice (86 s)",
    ),
    "wrist": (
        lambda _: wrist_protocol(),
        "Method 3: the four wrist MVC holds twice, then wrist sweeps (77 s)",
    ),
    "grasp": (
        lambda _: grasp_scenario(),
        "Method 1: reach, spread, contract to close, lift and hold (17.5 s)",
    ),
    "natural_grasp": (
        lambda _: natural_grasp_scenario(),
        "reach, close the hand on the object, lift and hold (13 s)",
    ),
    "pose_grasp": (
        lambda _: pose_grasp_scenario(),
        "Method 4: power pose, contract to open while reaching, relax to close, lift (13 s)",
    ),
    "wrist_grasp": (
        lambda _: wrist_grasp_scenario(),
        "Method 3: extend the wrist to open, flex to close, lift (13 s)",
    ),
    "close": (lambda _: close_scenario(), "opens the hand, then closes it into a fist (7 s)"),
}
