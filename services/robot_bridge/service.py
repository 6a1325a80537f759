"""robot_bridge service: hand commands in, simulated SDH joint state (with stalls) out."""

from __future__ import annotations

import argparse
import sys
import time

from common.messages import HandCommand, RobotState, TaskState
from common.runtime import Rejected, ServiceRuntime, add_service_args, setup_logging
from services.robot_bridge.sim import FINGERS, HAND_JOINTS, SdhSimulation, SimConfig


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="teleop run robot_bridge",
        description=(
            "Drive a Schunk SDH simulated in pybullet (DIRECT mode, a table and one cylinder to "
            "grasp) from hand commands, in real time. The wrist follows the command's arm "
            "position through an x-y-z gantry. Publishes joint state with per-finger stall "
            "flags and the task state (object height, contacts, lifted)."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    ap.add_argument("--sim", choices=["pybullet"], default="pybullet", help="robot backend")
    ap.add_argument("--gui", action="store_true", help="open the pybullet window (needs a display)")
    ap.add_argument("--control-rate-hz", type=float, default=100.0, help="command/step rate")
    ap.add_argument("--state-rate-hz", type=float, default=50.0, help="state publishing rate")
    ap.add_argument("--timestep", type=float, default=1 / 500, metavar="S", help="physics step")
    add_service_args(ap)
    return ap


class BridgeNode:
    def __init__(self, rt: ServiceRuntime, sim: SdhSimulation, args: argparse.Namespace):
        self.rt, self.sim = rt, sim
        self.substeps = max(1, round(1.0 / args.control_rate_hz / sim.config.timestep_s))
        self.state_every = max(1, round(args.control_rate_hz / args.state_rate_hz))
        self.out = rt.publisher(rt.keys.state, RobotState)
        self.pending: HandCommand | None = None
        self.last: HandCommand | None = None
        self.applied = 0
        self.ticks = 0
        self.seq = 0
        self.hop = rt.recorder("mapper_to_bridge")
        self.end_to_end = rt.recorder("source_to_applied")
        rt.subscribe(rt.keys.command, HandCommand, self.on_command)

    def on_command(self, msg: HandCommand) -> None:
        self.hop.add_ns(time.time_ns() - msg.published_ns)
        unknown = set(msg.joint_names) - set(HAND_JOINTS)
        if unknown:
            raise Rejected(
                f"command for hand {msg.hand!r} names joints {sorted(unknown)} this SDH lacks"
            )
        if self.pending is not None:
            self.rt.counters["superseded"] += 1
        self.pending = msg

    def tick(self) -> None:
        if self.pending is not None:
            cmd, self.pending = self.pending, None
            self.sim.set_hand_targets(dict(zip(cmd.joint_names, cmd.positions_rad, strict=True)))
            if cmd.arm_position_m is not None:
                self.sim.set_wrist_target(cmd.arm_position_m)
            self.applied += 1
            self.rt.counters["applied"] += 1
            self.end_to_end.add_ns(time.time_ns() - cmd.source_stamp_ns)
            self.last = cmd
        self.sim.step(self.substeps)
        self.ticks += 1
        if self.ticks % self.state_every == 0:
            self.publish()

    def publish(self) -> None:
        pos, vel, eff = self.sim.joint_state()
        now = time.time_ns()
        task = TaskState(
            object_height_m=self.sim.object_height_m(),
            fingers_in_contact=len(self.sim.fingers_touching_object()),
            lifted=self.sim.object_lifted(),
        )
        self.out.put(
            RobotState(
                seq=self.seq,
                stamp_ns=now,
                joint_names=list(HAND_JOINTS),
                positions_rad=pos.tolist(),
                velocities_rad_s=vel.tolist(),
                efforts_nm=eff.tolist(),
                finger_names=list(FINGERS),
                stalled=[self.sim.stalled[f] for f in FINGERS],
                task=task,
                commands_applied=self.applied,
                last_command_seq=self.last.seq if self.last else None,
                last_command_source_stamp_ns=self.last.source_stamp_ns if self.last else None,
                published_ns=now,
            )
        )
        self.seq += 1
        self.rt.info["lifted"] = task.lifted
        self.rt.info["sim_time_s"] = round(self.sim.time_s, 2)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    setup_logging(args.log_level, "robot_bridge")
    if args.control_rate_hz <= 0 or args.state_rate_hz <= 0 or args.timestep <= 0:
        raise SystemExit("error: rates and --timestep must be positive")
    sim = SdhSimulation(SimConfig(timestep_s=args.timestep, gui=args.gui))
    rt = ServiceRuntime("robot_bridge", args, {"sim": args.sim, "hand": "schunk_sdh"})
    node = BridgeNode(rt, sim, args)
    rt.every(1.0 / args.control_rate_hz, node.tick)
    try:
        rt.run()
    finally:
        sim.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
