"""robot_bridge service: hand commands in, joint state (with stalls) out, for a Schunk SDH
simulated in pybullet (and, on the pick-and-place rig, the trials' events), a real SDH2 on its
serial or Ethernet port, or a ROS 2 robot over zenoh."""

from __future__ import annotations

import argparse
import logging
import os
import sys
from pathlib import Path

from common.arguments import ArgumentParser
from common.runtime import ServiceRuntime, add_service_args, setup_logging
from common.session import session_from_args
from services.robot_bridge.device_service import add_device_args, attach_mirror, run_device
from services.robot_bridge.sim.node import SCENES, BridgeSettings, SimRig, build_bridge
from services.robot_bridge.sim.sdh_hand import SDH
from services.robot_bridge.sim.trial_scoring import TIMEOUT_S


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop run robot_bridge",
        description=(
            "--backend pybullet (the default): drive a Schunk SDH simulated in pybullet "
            "(DIRECT mode, a table and one cylinder to "
            "grasp) from hand commands, in real time. The wrist follows the command's arm "
            "position through an x-y-z gantry. Publishes joint state with per-finger stall "
            "flags and the task state (object height, contacts, lifted). --scene pick_place "
            "is the user study's rig instead: the SDH on a 7-DOF arm (KUKA iiwa) whose wrist "
            "follows the command's arm pose through a Cartesian controller, and one object of "
            "the study set after another (--objects), each scored by the paper's rules; trial "
            "events go out on <prefix>/<rig>/task and, with --results, into a JSON-lines file. "
            "--backend sdh2: a real SDH2 hand at --device (serial:///dev/ttyUSB0 or "
            "tcp://192.168.1.42:23); --backend ros2: a ROS 2 robot over zenoh (see the ROS 2 "
            "options). A real robot holds where it is when no command came for "
            "--command-timeout and when its link drops (the bridge reconnects by itself); "
            "the status says so (info.robot)."
        ),
    )
    ap.add_argument(
        "--backend",
        "--sim",
        choices=["pybullet", "sdh2", "ros2"],
        default="pybullet",
        help="pybullet: the simulated SDH; sdh2: a real SDH2 at --device; ros2: a ROS 2 robot",
    )
    ap.add_argument(
        "--command-timeout",
        type=float,
        default=0.2,
        metavar="S",
        help="deadman (every backend, wall clock): when no command came for this long the arm "
        "stops where it is and the hand keeps its grip; status info.robot says 'holding: no "
        "commands' until the next command",
    )
    add_device_args(ap)
    ap.add_argument("--gui", action="store_true", help="open the pybullet window (needs a display)")
    ap.add_argument(
        "--control-rate-hz",
        type=float,
        help="command/step rate (default: 100 for pybullet, 25 for a real robot)",
    )
    ap.add_argument(
        "--state-rate-hz",
        type=float,
        help="state publishing rate (default: 50 for pybullet, 25 for a real robot)",
    )
    ap.add_argument("--timestep", type=float, default=1 / 500, metavar="S", help="physics step")
    ap.add_argument(
        "--scene",
        choices=SCENES,
        default="grasp",
        help="grasp: one cylinder under the hand; pick_place: the study's objects (Table III)",
    )
    ap.add_argument(
        "--objects", default="all", help="pick_place: all, a count, or names separated by commas"
    )
    ap.add_argument(
        "--trial-timeout", type=float, default=TIMEOUT_S, metavar="S", help="pick_place: per object"
    )
    ap.add_argument(
        "--practice",
        type=int,
        default=0,
        metavar="N",
        help="pick_place: first N practice trials on the first N objects (marked in the results)",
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


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    setup_logging(args.log_level, "robot_bridge")
    if args.backend != "pybullet":
        return run_device(args)
    if args.device:
        raise SystemExit("error: --device is for --backend sdh2")
    if args.arm != "none" and args.scene != "pick_place":
        raise SystemExit("error: --arm is for a real hand (--backend sdh2 or ros2) or the "
                         "simulated rig of --scene pick_place")  # fmt: skip
    args.control_rate_hz = args.control_rate_hz or 100.0
    args.state_rate_hz = args.state_rate_hz or 50.0
    if args.control_rate_hz <= 0 or args.state_rate_hz <= 0 or args.timestep <= 0:
        raise SystemExit("error: rates and --timestep must be positive")
    if args.latency < 0 or args.stall_timeout <= 0 or args.frame_period <= 0:
        raise SystemExit("error: --latency must be >= 0, --stall-timeout, --frame-period > 0")
    if args.command_timeout <= 0:
        raise SystemExit("error: --command-timeout must be positive")
    if args.gui and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise SystemExit(
            "error: --gui needs a display (DISPLAY is not set); on a headless machine save "
            "pictures of the rig with --frames DIR instead"
        )
    if args.frames is not None and args.scene != "pick_place":
        raise SystemExit("error: --frames needs --scene pick_place")
    rig = SimRig(
        args.scene, args.objects, args.trial_timeout, args.practice, args.timestep, args.gui,
        "iiwa" if args.arm == "none" else args.arm,
    )  # fmt: skip
    try:
        sim, trials = rig.build()
    except ValueError as exc:
        raise SystemExit(
            f"error: --{exc}" if str(exc).startswith("practice") else f"error: {exc}"
        ) from exc
    settings = BridgeSettings(
        control_rate_hz=args.control_rate_hz,
        state_rate_hz=args.state_rate_hz,
        sim_clock=args.clock == "sim",
        latency_s=args.latency,
        stall_timeout_s=args.stall_timeout,
        command_timeout_s=args.command_timeout,
        results=args.results,
        frames=args.frames,
        frame_period_s=args.frame_period,
        frame_trials=args.frame_trials,
    )
    info = {"sim": args.backend, "hand": SDH.name, "scene": args.scene}
    if args.scene == "pick_place":
        info["arm"] = rig.arm
        logging.getLogger(__name__).info("the pick-and-place rig: the SDH on the %s", rig.arm)
    session = session_from_args(args)
    rt = ServiceRuntime.on_session("robot_bridge", session, args, info)
    if args.ros2_mirror:
        attach_mirror(rt, session, args)
    build_bridge(rt, sim, trials, settings)
    try:
        rt.run()
    finally:
        sim.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
