"""mapper service: psi in T (and the wrist pose) in, robot hand joint targets out."""

from __future__ import annotations

import argparse
import sys

from common.hand_model import HandModelError, available_hands, load_hand
from common.messages import HandCommand, SubspacePoint, TrackerPose
from common.runtime import Rejected, ServiceRuntime, add_service_args, setup_logging
from services.mapper.core import HandMapper, PsiOutOfRange


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="teleop run mapper",
        description=(
            "Map each point psi of the teleoperation subspace onto the joints of a robot hand "
            "(q = (psi * R) A^T + o, clipped to the joint limits) and pass the latest wrist "
            "pose on as the arm target. One command per psi."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    bundled = ", ".join(sorted({p.stem for p in available_hands().values()}))
    ap.add_argument(
        "--hand",
        default="schunk_sdh",
        help=f"robot hand model: a bundled name ({bundled}) or a model file; see `teleop hands`",
    )
    add_service_args(ap)
    return ap


class MapperNode:
    def __init__(self, rt: ServiceRuntime, mapper: HandMapper, hand_name: str):
        self.rt, self.mapper, self.hand = rt, mapper, hand_name
        self.out = rt.publisher(rt.keys.command, HandCommand)
        self.pose: TrackerPose | None = None
        self.seq = 0
        self.hop = rt.recorder("decoder_to_mapper")
        rt.subscribe(rt.keys.subspace, SubspacePoint, self.on_psi)
        rt.subscribe(rt.keys.tracker, TrackerPose, self.on_pose)

    def on_pose(self, msg: TrackerPose) -> None:
        self.pose = msg

    def on_psi(self, msg: SubspacePoint) -> None:
        self.hop.add_ns(self.rt.clock.time_ns() - msg.published_ns)
        try:
            q = self.mapper.joints_for(msg.psi)
        except PsiOutOfRange as exc:
            raise Rejected(str(exc)) from exc
        self.out.put(
            HandCommand(
                seq=self.seq,
                hand=self.hand,
                joint_names=list(self.mapper.joint_names),
                positions_rad=[float(v) for v in q],
                arm_position_m=self.pose.position_m if self.pose else None,
                arm_orientation_xyzw=self.pose.orientation_xyzw if self.pose else None,
                source_seq=msg.source_seq,
                source_stamp_ns=msg.source_stamp_ns,
                subspace_published_ns=msg.published_ns,
                published_ns=self.rt.clock.time_ns(),
            )
        )
        self.seq += 1


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    setup_logging(args.log_level, "mapper")
    try:
        hand = load_hand(args.hand)
        if hand.kind != "robot":
            raise SystemExit(f"error: {hand.name} is a {hand.kind} hand model, not a robot hand")
        mapper = HandMapper(hand)
    except (HandModelError, ValueError) as exc:
        raise SystemExit(f"error: {exc}") from exc
    rt = ServiceRuntime.from_args("mapper", args, {"hand": hand.name})
    MapperNode(rt, mapper, hand.name)
    rt.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
