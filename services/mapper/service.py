"""mapper service: psi in T (and the wrist pose) in, robot hand joint targets out."""

from __future__ import annotations

import argparse
import sys

from common.arguments import ArgumentParser
from common.hand_model import HandModelError, available_hands
from common.runtime import ServiceRuntime, add_service_args, setup_logging
from services.mapper.node import ARM_POSES, MapperSettings, build_mapper
from services.mapper.velocity_limit import DEFAULT_MAX_VELOCITY_RAD_S


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop run mapper",
        description=(
            "Map each point psi of the teleoperation subspace onto the joints of a robot hand "
            "(q = (psi * R) A^T + o, clipped to the joint limits) and pass the latest wrist "
            "pose on as the arm target. One command per psi, no joint target moving faster "
            "than --max-velocity (by the frames' source stamps). It refuses to run (exit 1) "
            "when the robot bridge of the rig drives other joints than the hand model's."
        ),
    )
    bundled = ", ".join(sorted({p.stem for p in available_hands().values()}))
    ap.add_argument(
        "--hand",
        default="schunk_sdh",
        help=f"robot hand model: a bundled name ({bundled}) or a model file; see `teleop hands`",
    )
    ap.add_argument(
        "--max-velocity",
        type=float,
        default=DEFAULT_MAX_VELOCITY_RAD_S,
        metavar="RAD_S",
        help="fastest a joint target may move, rad/s: bounds jumps after a gap in the stream; "
        "set it to your robot's joint speed limit for commands that never exceed it",
    )
    ap.add_argument(
        "--arm-pose",
        choices=ARM_POSES,
        default="newest",
        help="the wrist pose sent with each command: newest, the latest received (live use: "
        "the least lag); at-frame, the newest stamped at or before the EMG frame the psi was "
        "decoded from (lockstep studies: arm and hand from the same instant, the tracker "
        "stamped on the armband's clock)",
    )
    add_service_args(ap)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    setup_logging(args.log_level, "mapper")
    try:
        settings = MapperSettings(args.hand, args.max_velocity, args.arm_pose)
        hand = settings.hand_model()
    except (HandModelError, ValueError) as exc:
        raise SystemExit(f"error: {exc}") from exc
    rt = ServiceRuntime.from_args("mapper", args, {"hand": hand.name})
    build_mapper(rt, settings)
    rt.run()
    return rt.exit_code


if __name__ == "__main__":
    sys.exit(main())
