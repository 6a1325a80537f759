"""`teleop demo`: the whole pipeline on this machine, from a synthetic training session to a
live grasp (what it does, step by step: demo_args.py, its command line)."""

from __future__ import annotations

import contextlib
import json
import sys
import time
from pathlib import Path

import zenoh

from common.codec import DecodeError, decode
from common.hand_model import load_hand
from common.keys import KeySpace
from common.messages import EmgFrame, RobotState
from common.method_card import MethodCard
from common.method_registry import method_card, method_class
from common.session import client_config, open_session
from services.decoder.methods.base import load_method
from services.emg_source.simulated_operator.scenarios import SCENARIOS
from teleop.demo.demo_args import build_parser
from teleop.in_process import InProcessPipeline
from teleop.launch.launch import local_supervisor
from teleop.launch.processes import exit_on_sigterm, port_free, run_step, teleop_argv, wait_for_port
from teleop.launch.spec import ServiceSpec, one_machine
from teleop.run_report import Capture, summarise, write_timeline

SERVICES = ("robot_bridge", "mapper", "decoder")


def _train(args, card: MethodCard, out: Path, logs: Path) -> Path:
    training = out / "training.mcap"
    model = out / "model.npz"
    print(f"[1/4] recording a synthetic training session -> {training}", flush=True)
    run_step(
        "training session",
        teleop_argv("run", "emg_source", "--scenario", card.training_scenario, "--offline",
                    "--save", str(training), "--seed", str(args.seed),
                    "--operator", str(args.operator)),
        logs / "training.log",
        120,
    )  # fmt: skip
    print(f"[2/4] training {args.method} -> {model}", flush=True)
    run_step(
        "teleop train",
        teleop_argv(
            "train",
            str(training),
            "--out",
            str(model),
            "--method",
            args.method,
            *(["--paper"] if args.paper else []),
        ),  # fmt: skip
        logs / "train.log",
        300,
    )
    return model


def services_of(args, card: MethodCard, model: Path | None) -> list[ServiceSpec]:
    """The demo's services; the operator starts once the others are alive."""
    decoder = ["--method", args.method] + (["--model", str(model)] if model else [])
    source = ["--scenario", card.demo_scenario, "--seed", str(args.seed + 1),
              "--operator", str(args.operator), "--after", ",".join(SERVICES)]  # fmt: skip
    return [
        ServiceSpec(service="robot_bridge", restart="never"),
        ServiceSpec(service="mapper", restart="never"),
        ServiceSpec(service="decoder", args=decoder, restart="never"),
        ServiceSpec(service="emg_source", args=source, restart="never"),
    ]


def _tail(log: Path, lines: int = 15) -> str:
    text = log.read_text(errors="replace").splitlines() if log.exists() else []
    return "\n".join(text[-lines:])


def run_live(args, card: MethodCard, model: Path | None, logs: Path, capture: Capture) -> None:
    """The spec's services under a supervisor until the operator's scenario ends."""
    endpoint = f"tcp/127.0.0.1:{args.port}"
    spec = one_machine(endpoint, services_of(args, card, model), rig=args.rig)
    supervisor = local_supervisor(spec, logs)
    observer = None
    print(f"[3/4] starting the router on {endpoint} and the services", flush=True)
    try:
        supervisor.start()
        if not wait_for_port("127.0.0.1", args.port, 15):
            raise SystemExit(f"error: the router did not come up:\n{_tail(logs / 'router.log')}")
        observer = open_session(client_config([endpoint]), 10)
        keys = KeySpace(rig=args.rig)
        sub = observer.declare_subscriber(keys.everything, capture.on_sample)
        applied = Applied()
        subs = [
            observer.declare_subscriber(keys.emg, applied.on_emg),
            observer.declare_subscriber(keys.state, applied.on_state),
        ]
        alive: set[str] = set()
        token_sub = observer.liveliness().declare_subscriber(
            keys.alive_of(),
            lambda s: (
                alive.add(str(s.key_expr).split("/")[-2])
                if s.kind == zenoh.SampleKind.PUT
                else None
            ),
            history=True,
        )
        deadline = time.monotonic() + 90
        while not supervisor.done("emg_source"):
            supervisor.poll()
            if not capture.running and alive.issuperset((*SERVICES, "emg_source")):
                print(f"[4/4] the operator's {card.demo_scenario} scenario, live", flush=True)
                capture.start()
            ended = [n for n in ("router", *SERVICES) if supervisor.done(n)]
            if ended or time.monotonic() > deadline:
                who = ended[0] if ended else "emg_source"
                raise SystemExit(f"error: {who} stopped early:\n{_tail(logs / f'{who}.log')}")
            time.sleep(0.1)
        if supervisor.returncode("emg_source") != 0:
            raise SystemExit(f"error: emg_source failed:\n{_tail(logs / 'emg_source.log')}")
        # the robot acts on the operator's last frame (a DROP hop may lose it: then time out)
        wait_until(applied.caught_up, 3.0)
        supervisor.shutdown()  # each service publishes a last heartbeat as it stops
        capture.stop()
        for declared in (token_sub, sub, *subs):
            declared.undeclare()
    finally:
        supervisor.shutdown()
        if observer is not None:
            observer.close()


class Applied:
    """The newest EMG stamp published and the newest one the robot says it acted on (ns)."""

    def __init__(self) -> None:
        self.emg_ns = 0
        self.applied_ns = 0

    def on_emg(self, sample: zenoh.Sample) -> None:
        with contextlib.suppress(DecodeError):
            msg = decode(sample.payload.to_bytes(), str(sample.encoding), EmgFrame)
            self.emg_ns = max(self.emg_ns, msg.stamp_ns)

    def on_state(self, sample: zenoh.Sample) -> None:
        with contextlib.suppress(DecodeError):
            msg = decode(sample.payload.to_bytes(), str(sample.encoding), RobotState)
            if msg.last_command_source_stamp_ns is not None:
                self.applied_ns = max(self.applied_ns, msg.last_command_source_stamp_ns)

    def caught_up(self) -> bool:
        return self.emg_ns > 0 and self.applied_ns >= self.emg_ns


def wait_until(predicate, timeout_s: float, poll_s: float = 0.05) -> bool:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            return False
        time.sleep(poll_s)
    return True


def run_in_process(args, card: MethodCard, model: Path | None, capture: Capture) -> None:
    """The services' nodes in this process (teleop/in_process.py) until the scenario ends."""
    if model is not None:
        method = load_method(model, args.method)
    else:
        method = method_class(args.method)().fit()
    segments = SCENARIOS[card.demo_scenario][0](2.0)
    print("[3/4] the nodes in this process, on an in-memory bus, in simulated time", flush=True)
    pipe = InProcessPipeline(
        method,
        segments,
        load_hand("human"),
        operator=args.operator,
        seed=args.seed + 1,
        keys=KeySpace(rig=args.rig),
    )
    try:
        print(f"[4/4] the operator's {card.demo_scenario} scenario, simulated", flush=True)
        pipe.run_captured(capture)
    finally:
        pipe.close()


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    exit_on_sigterm()
    out: Path = args.out
    logs = out / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    if not args.in_process and not port_free("127.0.0.1", args.port):
        raise SystemExit(
            f"error: port {args.port} on 127.0.0.1 is in use (another router or demo?); "
            "stop it or pass --port"
        )
    card = method_card(args.method)
    t_start = time.monotonic()
    model = args.model
    if model is None and card.targets != "none":
        model = _train(args, card, out, logs)
    capture = Capture()
    if args.in_process:
        run_in_process(args, card, model, capture)
    else:
        run_live(args, card, model, logs, capture)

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
