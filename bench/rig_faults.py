"""How fast the paper's rig holds on each fault: `teleop run robot_bridge --backend sdh2
--arm sawyer` (its own process, on a loopback router) against the SDH2's byte-level fake and the
Sawyer's imitation, commands from this process at 25 Hz. Per fault, repeated: the time from the
fault to the hand's stop at the SDH2 and to the arm's hold (the Sawyer no longer moving).

Run:  .venv/bin/python bench/rig_faults.py [--repeats 10] [--command-timeout 0.2]
Faults: the Sawyer's e-stop (it stops itself; the bridge must stop the hand), its link cut (no
joint states reach the bridge, no commands the robot: Intera's own timeout stops the arm), and
the deadman (commands stop: timed from the last command, so it includes the bridge's 0.2 s
--command-timeout). The median and the largest of the repeats are printed.
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import zenoh

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the checkout, run as a script
from bench.pipeline_latency import _popen, stop, teleop  # noqa: E402
from common import grasp_scene as scene  # noqa: E402
from common.codec import encode, encoding_of  # noqa: E402
from common.messages import HandCommand  # noqa: E402
from common.session import client_config  # noqa: E402
from fakes.sawyer_ros1 import FakeSawyer  # noqa: E402
from fakes.sdh2_firmware import FakeFirmware  # noqa: E402
from fakes.sdh2_server import TcpServer  # noqa: E402
from services.robot_bridge.sim.sdh_hand import SDH  # noqa: E402
from teleop.launch.processes import exit_on_sigterm, free_port, wait_for_port  # noqa: E402

PERIOD_S = 0.04  # commands at 25 Hz, as the pipeline sends them
STILL_RAD_S = 1e-3  # the imitation's joints slower than this: the arm holds


class Commands:
    """HandCommands with a wrist pose circling above the table, at 25 Hz, until paused."""

    def __init__(self, session: zenoh.Session) -> None:
        self.pub = session.declare_publisher(
            "teleop/rig0/command", encoding=encoding_of(HandCommand)
        )
        self.on = threading.Event()
        self.last_s = 0.0
        self.stopping = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        seq, t0 = 0, time.monotonic()
        while not self.stopping.wait(PERIOD_S):
            if not self.on.is_set():
                continue
            t = time.monotonic() - t0
            spread = 0.3 + 0.2 * math.sin(t)
            q = [spread, *([0.2 + 0.2 * math.sin(0.7 * t)] * (len(SDH.joint_names) - 1))]
            wrist = [0.15 * math.cos(0.5 * t), 0.15 * math.sin(0.5 * t), scene.TABLE_TOP_Z_M + 0.3]
            msg = HandCommand(seq=seq, hand="schunk_sdh", joint_names=list(SDH.joint_names),
                              positions_rad=q, arm_position_m=wrist,
                              arm_orientation_xyzw=list(scene.PALM_DOWN_XYZW), source_seq=seq,
                              source_stamp_ns=time.time_ns(), subspace_published_ns=0,
                              published_ns=time.time_ns())  # fmt: skip
            self.pub.put(encode(msg))
            self.last_s = time.monotonic()
            seq += 1

    def close(self) -> None:
        self.stopping.set()
        self.thread.join(5)
        self.pub.undeclare()


def wait(predicate, timeout_s: float, what: str) -> None:
    end = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > end:
            raise SystemExit(f"error: timed out waiting for {what}")
        time.sleep(0.005)


def arm_still_since(sawyer: FakeSawyer, t0_s: float) -> float:
    """Seconds from ``t0_s`` until the imitation's joints stood still."""
    wait(lambda: not sawyer.moving(), 10, "the arm still")
    return time.monotonic() - t0_s


def measure(fw: FakeFirmware, sawyer: FakeSawyer, commands: Commands, fault: str) -> tuple:
    """(hand s, arm s) from the fault to each device holding; then the rig moving again."""
    wait(lambda: sawyer.moving() and commands.on.is_set(), 30, "the rig moving")
    time.sleep(0.5)
    stops = len(fw.stops_s)
    if fault == "deadman":
        commands.on.clear()
        t0 = commands.last_s
    else:
        t0 = time.monotonic()
        if fault == "e-stop":
            sawyer.estop()
        else:
            sawyer.cut()
    wait(lambda: len(fw.stops_s) > stops, 10, f"the hand's stop after the {fault}")
    hand_s = fw.stops_s[stops] - t0
    arm_s = arm_still_since(sawyer, t0)
    if fault == "e-stop":
        sawyer.release()
        sawyer.enable()
    elif fault == "link cut":
        sawyer.restore()
    commands.on.set()
    return hand_s, arm_s


def main() -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--repeats", type=int, default=10, help="of each fault")
    ap.add_argument(
        "--command-timeout", type=float, default=0.2, metavar="S", help="the bridge's deadman"
    )
    args = ap.parse_args()
    if args.repeats < 1 or args.command_timeout <= 0:
        raise SystemExit("error: --repeats must be at least 1, --command-timeout positive")
    exit_on_sigterm()
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    fw = FakeFirmware(crc=False)
    server = TcpServer(fw)
    procs = [_popen(teleop("router", "--listen", endpoint), stdout=subprocess.DEVNULL)]
    session = sawyer = commands = None
    try:
        if not wait_for_port("127.0.0.1", port, 30):
            raise SystemExit("error: the router did not come up")
        session = zenoh.open(client_config([endpoint]))
        sawyer = FakeSawyer(session)
        bridge = ["run", "robot_bridge", "--connect", endpoint, "--backend", "sdh2", "--device",
                  server.url, "--arm", "sawyer", "--reconnect-period", "0.2",
                  "--command-timeout", str(args.command_timeout)]  # fmt: skip
        procs.append(_popen(teleop(*bridge), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL))  # fmt: skip
        commands = Commands(session)
        commands.on.set()
        print(f"fault: from the fault to the hold, median / largest of {args.repeats} (s)")
        for fault in ("e-stop", "link cut", "deadman"):
            got = np.array([measure(fw, sawyer, commands, fault) for _ in range(args.repeats)])
            hand, arm = got[:, 0], got[:, 1]
            print(f"{fault:9s} hand stopped {np.median(hand):.3f} / {hand.max():.3f}, arm still "
                  f"{np.median(arm):.3f} / {arm.max():.3f}", flush=True)  # fmt: skip
    finally:
        if commands is not None:
            commands.close()
        if sawyer is not None:
            sawyer.close()
        stop(list(reversed(procs)))
        if session is not None:
            session.close()
        server.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
