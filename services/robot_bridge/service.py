"""robot_bridge service: hand commands in, simulated SDH joint state (with stalls) out; on the
pick-and-place rig also the trials' events."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from common.messages import HandCommand, RobotState, TaskEvent, TaskState
from common.runtime import Rejected, ServiceRuntime, add_service_args, setup_logging
from services.robot_bridge.frames import FrameSaver
from services.robot_bridge.lockstep import CommandTimeline
from services.robot_bridge.objects import select
from services.robot_bridge.pick_place_scene import Layout, PickPlaceScene
from services.robot_bridge.pick_place_trials import PickPlaceTrials
from services.robot_bridge.sdh_hand import closure
from services.robot_bridge.sim import FINGERS, HAND_JOINTS, SdhSimulation, SimConfig
from services.robot_bridge.trial_scoring import TIMEOUT_S


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="teleop run robot_bridge",
        description=(
            "Drive a Schunk SDH simulated in pybullet (DIRECT mode, a table and one cylinder to "
            "grasp) from hand commands, in real time. The wrist follows the command's arm "
            "position through an x-y-z gantry. Publishes joint state with per-finger stall "
            "flags and the task state (object height, contacts, lifted). --scene pick_place "
            "is the user study's rig instead: the SDH on a 7-DOF arm (KUKA iiwa) whose wrist "
            "follows the command's arm pose through a Cartesian controller, and one object of "
            "the study set after another (--objects), each scored by the paper's rules; trial "
            "events go out on <prefix>/<rig>/task and, with --results, into a JSON-lines file."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    ap.add_argument("--sim", choices=["pybullet"], default="pybullet", help="robot backend")
    ap.add_argument("--gui", action="store_true", help="open the pybullet window (needs a display)")
    ap.add_argument("--control-rate-hz", type=float, default=100.0, help="command/step rate")
    ap.add_argument("--state-rate-hz", type=float, default=50.0, help="state publishing rate")
    ap.add_argument("--timestep", type=float, default=1 / 500, metavar="S", help="physics step")
    ap.add_argument("--scene", choices=["grasp", "pick_place"], default="grasp")
    ap.add_argument(
        "--objects", default="all", help="pick_place: all, a count, or names separated by commas"
    )
    ap.add_argument(
        "--trial-timeout", type=float, default=TIMEOUT_S, metavar="S", help="pick_place: per object"
    )
    ap.add_argument("--results", type=Path, metavar="FILE", help="pick_place: append trial results")
    ap.add_argument(
        "--clock",
        choices=["wall", "sim"],
        default="wall",
        help="wall: step in real time; sim: lockstep, step as far as the commands received "
        "allow, as fast as the machine can (the source must run with --clock sim too; stamps "
        "are then simulation time)",
    )
    ap.add_argument(
        "--latency",
        type=float,
        default=0.015,
        metavar="S",
        help="sim clock: the modelled pipeline latency, EMG sample to applied command",
    )
    ap.add_argument(
        "--stall-timeout",
        type=float,
        default=5.0,
        metavar="S",
        help="sim clock: step on without commands after waiting this long (wall clock)",
    )
    ap.add_argument(
        "--frames", type=Path, metavar="DIR", help="pick_place: save PNG pictures of the rig here"
    )
    ap.add_argument(
        "--frame-period", type=float, default=0.5, metavar="S", help="simulated time between frames"
    )
    ap.add_argument(
        "--frame-trials", type=int, default=1, metavar="N", help="save frames of the first N trials"
    )
    add_service_args(ap)
    return ap


class BridgeNode:
    def __init__(
        self,
        rt: ServiceRuntime,
        sim: SdhSimulation | PickPlaceScene,
        args: argparse.Namespace,
        trials: PickPlaceTrials | None = None,
    ):
        self.rt, self.sim, self.trials, self.results = rt, sim, trials, args.results
        self.sim_clock = args.clock == "sim"
        self.timeline: CommandTimeline[HandCommand] = CommandTimeline(args.latency)
        self.stall_timeout_s = args.stall_timeout
        self.last_progress = self.rt.clock.monotonic()
        self.frames = FrameSaver(args.frames, args.frame_period, args.frame_trials)
        self.events = rt.publisher(rt.keys.task, TaskEvent, block=True) if trials else None
        self.event_seq = 0
        self.substeps = max(1, round(1.0 / args.control_rate_hz / sim.config.timestep_s))
        self.period_s = self.substeps * sim.config.timestep_s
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
        self.hop.add_ns(self.rt.clock.time_ns() - msg.published_ns)
        unknown = set(msg.joint_names) - set(HAND_JOINTS)
        if unknown:
            raise Rejected(
                f"command for hand {msg.hand!r} names joints {sorted(unknown)} this SDH lacks"
            )
        if self.sim_clock:
            self.timeline.add(msg.source_stamp_ns / 1e9, msg)
            self.rt.counters["superseded"] = self.timeline.out_of_order
            self.advance()
            return
        if self.pending is not None:
            self.rt.counters["superseded"] += 1
        self.pending = msg

    def advance(self, max_ticks: int = 50) -> None:
        """Sim clock: step while the commands received allow it (a few ticks per call, so
        that messages and heartbeats are served in between)."""
        for _ in range(max_ticks):
            if not self.timeline.ready(self.sim.time_s + self.period_s):
                return
            self.tick()

    def watchdog(self) -> None:
        """Sim clock: before the first command, repeat the state for late subscribers; when no
        command has come for --stall-timeout, step on (counted as clock_timeouts)."""
        self.advance()  # what the last command allowed beyond advance's per-call limit
        waited = self.rt.clock.monotonic() - self.last_progress
        if self.timeline.newest_s is None:
            if waited > 0.5:
                self.publish()
                self.last_progress = self.rt.clock.monotonic()
        elif waited > self.stall_timeout_s:
            self.rt.counters["clock_timeouts"] += 1
            self.tick()

    def apply(self, cmd: HandCommand) -> None:
        self.sim.set_hand_targets(dict(zip(cmd.joint_names, cmd.positions_rad, strict=True)))
        if cmd.arm_position_m is not None:
            self.sim.set_wrist_target(cmd.arm_position_m, cmd.arm_orientation_xyzw)
        self.applied += 1
        self.rt.counters["applied"] += 1
        if self.sim_clock:
            self.end_to_end.add_ns(round(self.sim.time_s * 1e9) - cmd.source_stamp_ns)
        else:
            self.end_to_end.add_ns(self.rt.clock.time_ns() - cmd.source_stamp_ns)
        self.last = cmd

    def tick(self) -> None:
        if self.sim_clock:
            cmd = self.timeline.due(self.sim.time_s + self.period_s)
            self.last_progress = self.rt.clock.monotonic()
        else:
            cmd, self.pending = self.pending, None
        if cmd is not None:
            self.apply(cmd)
        self.sim.step(self.substeps)
        self.ticks += 1
        if self.trials is not None:
            self.score()
            if self.trials.current is not None:
                self.frames.maybe_save(self.sim, self.trials.index)  # type: ignore[arg-type]
        if self.ticks % self.state_every == 0:
            self.publish()

    def score(self) -> None:
        assert self.trials is not None and self.events is not None
        done_before = len(self.trials.results)
        for e in self.trials.tick():
            now = self.stamp_ns()
            self.events.put(
                TaskEvent(
                    seq=self.event_seq,
                    stamp_ns=now,
                    trial=e.trial,
                    object=e.object,
                    kind=e.kind,
                    t_s=round(e.t_s, 3),
                    tries=e.tries,
                    done=e.done,
                    success=e.success,
                    published_ns=now,
                )
            )
            self.event_seq += 1
        for result in self.trials.results[done_before:]:
            self.rt.info["trials_done"] = len(self.trials.results)
            if self.results is not None:
                with self.results.open("a") as f:
                    f.write(json.dumps(result.to_json()) + "\n")
        if self.trials.current is not None:
            self.rt.info["object"] = self.trials.current.name
        if self.trials.finished:
            self.rt.stop()

    def stamp_ns(self) -> int:
        return round(self.sim.time_s * 1e9) if self.sim_clock else self.rt.clock.time_ns()

    def publish(self) -> None:
        pos, vel, eff = self.sim.joint_state()
        now = self.stamp_ns()
        view = {}
        if self.trials is not None and self.trials.current is not None:
            view = {"trial": self.trials.index, "object": self.trials.current.name}
            view.update(self.sim.view())  # type: ignore[union-attr]
        task = TaskState(
            object_height_m=self.sim.object_height_m(),
            fingers_in_contact=len(self.sim.fingers_touching_object()),
            lifted=self.sim.object_lifted(),
            hand_closure=closure(dict(zip(HAND_JOINTS, pos.tolist(), strict=True))),
            **view,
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
                published_ns=self.rt.clock.time_ns(),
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
    if args.latency < 0 or args.stall_timeout <= 0 or args.frame_period <= 0:
        raise SystemExit("error: --latency must be >= 0, --stall-timeout, --frame-period > 0")
    if args.gui and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise SystemExit(
            "error: --gui needs a display (DISPLAY is not set); on a headless machine save "
            "pictures of the rig with --frames DIR instead"
        )
    if args.frames is not None and args.scene != "pick_place":
        raise SystemExit("error: --frames needs --scene pick_place")
    trials = None
    if args.scene == "pick_place":
        try:
            objects = select(args.objects)
        except ValueError as exc:
            raise SystemExit(f"error: {exc}") from exc
        sim: SdhSimulation | PickPlaceScene = PickPlaceScene(
            Layout(timestep_s=args.timestep), gui=args.gui
        )
        trials = PickPlaceTrials(sim, objects, args.trial_timeout)
    else:
        sim = SdhSimulation(SimConfig(timestep_s=args.timestep, gui=args.gui))
    info = {"sim": args.sim, "hand": "schunk_sdh", "scene": args.scene}
    rt = ServiceRuntime.from_args("robot_bridge", args, info)
    node = BridgeNode(rt, sim, args, trials)
    if node.sim_clock:
        if trials is not None:
            node.score()  # loads the first object
        node.publish()
        rt.every(0.05, node.watchdog)
    else:
        rt.every(1.0 / args.control_rate_hz, node.tick)
    try:
        rt.run()
    finally:
        sim.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
