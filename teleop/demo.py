"""`teleop demo`: the whole pipeline on this machine, each service its own process.

1. records a synthetic training session for the method and trains it (--method hybrid, the
   paper's Method 1, by default: the 2-minute protocol; pca, Method 2: the same; matrone,
   Method 3: the wrist MVC holds; pose_force, Method 4: the grasp poses relaxed and contracted;
   glove needs no model);
2. starts `teleop router` on 127.0.0.1 and robot_bridge, mapper and decoder;
3. runs the synthetic operator's grasp live over zenoh, the way the method is used: hybrid
   reaches, spreads, contracts to close, lifts and holds; pca and glove close the hand on the
   object; matrone extends the wrist to open and flexes it to close; pose_force holds the
   power pose, contracting to keep the hand open and relaxing to close it;
4. writes summary.json and timeline.png into --out and exits 0 only if the object was lifted.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import zenoh

from common.keys import KeySpace
from common.session import client_config, open_session
from teleop.demo_report import Capture, summarise, write_timeline
from teleop.method_training import TRAINING
from teleop.processes import Child, port_free, teleop_argv, wait_for_port

SERVICES = ("robot_bridge", "mapper", "decoder")
# how the operator grasps with each method: gestures for hybrid, a natural closing otherwise
SCENARIO = {
    "hybrid": "grasp",
    "pca": "natural_grasp",
    "matrone": "wrist_grasp",
    "pose_force": "pose_grasp",
    "glove": "natural_grasp",
}


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="teleop demo",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--out", type=Path, default=Path("demo_out"), help="output folder")
    ap.add_argument("--port", type=int, default=7447, help="router port on 127.0.0.1")
    ap.add_argument("--seed", type=int, default=1, help="training session seed (the grasp: +1)")
    ap.add_argument("--operator", type=int, default=0, help="synthetic operator id")
    ap.add_argument("--model", type=Path, help="use this model instead of training one")
    ap.add_argument(
        "--method",
        choices=sorted(SCENARIO),
        default="hybrid",
        help="decoder method; the operator grasps the way that method is used",
    )
    ap.add_argument("--rig", default="rig0")
    return ap


def _run(step: str, argv: list[str], log: Path, timeout: float) -> None:
    child = Child(step, argv, log)
    code = child.wait(timeout)
    if code != 0:
        child.stop()
        raise SystemExit(f"error: {step} failed (exit {code}); log {log}:\n{child.tail()}")
    child.stop()


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    out: Path = args.out
    logs = out / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    if not port_free("127.0.0.1", args.port):
        raise SystemExit(
            f"error: port {args.port} on 127.0.0.1 is in use (another router or demo?); "
            "stop it or pass --port"
        )
    endpoint = f"tcp/127.0.0.1:{args.port}"
    common = ["--connect", endpoint, "--rig", args.rig]
    t_start = time.monotonic()

    model = args.model
    if model is None and args.method in TRAINING:
        training = out / "training.mcap"
        model = out / "model.npz"
        print(f"[1/4] recording a synthetic training session -> {training}", flush=True)
        _run(
            "training session",
            teleop_argv(
                "run",
                "emg_source",
                "--scenario",
                TRAINING[args.method],
                "--offline",
                "--save",
                str(training),
                "--seed",
                str(args.seed),
                "--operator",
                str(args.operator),
            ),
            logs / "training.log",
            120,
        )
        print(f"[2/4] training {args.method} -> {model}", flush=True)
        _run(
            "teleop train",
            teleop_argv("train", str(training), "--out", str(model), "--method", args.method),
            logs / "train.log",
            300,
        )

    print(f"[3/4] starting the router on {endpoint} and the services", flush=True)
    children: list[Child] = []
    observer = None
    try:
        router = Child("router", teleop_argv("router", "--listen", endpoint), logs / "router.log")
        children.append(router)
        if not wait_for_port("127.0.0.1", args.port, 15):
            raise SystemExit(f"error: the router did not come up:\n{router.tail()}")
        observer = open_session(client_config([endpoint]), 10)
        keys = KeySpace(rig=args.rig)
        capture = Capture()
        sub = observer.declare_subscriber(keys.everything, capture.on_sample)
        alive: set[str] = set()
        token_sub = observer.liveliness().declare_subscriber(
            f"{keys.root}/alive/**",
            lambda s: (
                alive.add(str(s.key_expr).split("/")[-2])
                if s.kind == zenoh.SampleKind.PUT
                else None
            ),
            history=True,
        )
        decoder = ["--method", args.method] + (["--model", str(model)] if model else [])
        extra = {"decoder": decoder, "mapper": [], "robot_bridge": []}
        for name in SERVICES:
            children.append(
                Child(name, teleop_argv("run", name, *common, *extra[name]), logs / f"{name}.log")
            )
        deadline = time.monotonic() + 60
        while not alive.issuperset(SERVICES):
            dead = [c for c in children if not c.alive()]
            if dead or time.monotonic() > deadline:
                who = dead[0] if dead else children[-1]
                raise SystemExit(f"error: {who.name} did not start:\n{who.tail()}")
            time.sleep(0.1)
        print(f"[4/4] the operator's {SCENARIO[args.method]} scenario, live", flush=True)
        capture.start()
        source = Child(
            "emg_source",
            teleop_argv(
                "run",
                "emg_source",
                "--scenario",
                SCENARIO[args.method],
                "--seed",
                str(args.seed + 1),
                "--operator",
                str(args.operator),
                *common,
            ),
            logs / "emg_source.log",
        )
        children.append(source)
        if source.wait(90) != 0:
            raise SystemExit(f"error: emg_source failed:\n{source.tail()}")
        time.sleep(1.5)
        for child in reversed(children[1:]):
            child.stop()
        time.sleep(0.3)
        capture.stop()
        token_sub.undeclare()
        sub.undeclare()
    finally:
        for child in reversed(children):
            child.stop()
        if observer is not None:
            observer.close()

    summary = summarise(capture, method=args.method)
    summary["demo_wall_time_s"] = round(time.monotonic() - t_start, 1)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    write_timeline(capture, out / "timeline.png")
    lat = summary["latency_ms"]
    print(
        f"{'SUCCESS' if summary['success'] else 'FAILURE'}: method {summary['method']}, "
        f"object lifted {summary['object_lift_m'] * 100:.1f} cm, time to grasp "
        f"{summary['time_to_grasp_s']} s, source->applied p50 "
        f"{lat['source_to_applied']['p50_ms']:.1f}"
        f" ms; frames {summary['frames']}; see {out / 'summary.json'} and {out / 'timeline.png'}"
    )
    return 0 if summary["success"] else 1


if __name__ == "__main__":
    sys.exit(main())
