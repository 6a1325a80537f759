"""`teleop experiment`: the paper's pick-and-place user study with simulated novices.

For each operator: a synthetic training session per method and a model trained on it (kept in
--out/models and reused); then, method by method in an order shuffled per operator, the whole
pipeline over zenoh on this machine (a launch spec of a router on 127.0.0.1, and per session
emg_source with the novice operator, decoder, mapper and robot_bridge on the pick-and-place rig,
each under `teleop launch`'s supervisor), in lockstep simulated
time: as fast as the machine allows. Every object of --objects is picked and placed (or fails
after the time limit). Writes into --out: trials.csv (every trial), table.md and table.json
(Table III, the paper's figures beside), times_per_object.png, logs/ and, with --frames,
pictures of the first trial.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import threading
import time
from pathlib import Path

import zenoh

from common.codec import DecodeError, decode
from common.keys import KeySpace
from common.messages import TaskEvent
from common.method_registry import method_card
from common.session import client_config, open_session
from services.emg_source.techniques import techniques
from services.robot_bridge.objects import select
from services.robot_bridge.trial_scoring import TIMEOUT_S
from teleop.launch import local_supervisor
from teleop.launch_spec import ServiceSpec, one_machine
from teleop.processes import exit_on_sigterm, port_free, run_step, teleop_argv, wait_for_port
from teleop.study_chart import write_chart
from teleop.study_plan import Session, plan
from teleop.study_table import ordering, render, small_objects, table, write_csv, write_json
from teleop.supervisor import Supervisor


class _HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """The description as written, the defaults in the options' help."""


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="teleop experiment",
        description=__doc__,
        formatter_class=_HelpFormatter,
    )
    ap.add_argument("--operators", type=int, default=5, help="how many simulated novices")
    ap.add_argument(
        "--first-operator", type=int, default=0, help="id of the first (ids fix physiology)"
    )
    ap.add_argument(
        "--methods",
        default="hybrid,pca,pose_force",
        help=f"methods separated by commas, of: {', '.join(techniques())} (glove: the "
        "dataglove reference)",
    )
    ap.add_argument(
        "--objects", default="all", help="all, the first N, or names separated by commas"
    )
    ap.add_argument("--out", type=Path, default=Path("experiment_out"), help="output folder")
    ap.add_argument("--seed", type=int, default=0, help="seed of the method orders and sessions")
    ap.add_argument(
        "--trial-timeout",
        type=float,
        default=TIMEOUT_S,
        metavar="S",
        help="time limit per object (s)",
    )
    ap.add_argument(
        "--training-minutes",
        type=float,
        default=2.0,
        help="length of Methods 1-2's training session (min)",
    )
    ap.add_argument(
        "--jobs",
        type=int,
        default=2,
        help="sessions run at the same time (two keep two cores busy: a lockstep session waits "
        "for its slowest service)",
    )
    ap.add_argument("--port", type=int, default=7448, help="router port on 127.0.0.1")
    ap.add_argument("--gui", action="store_true", help="open pybullet windows (needs a display)")
    ap.add_argument(
        "--frames", action="store_true", help="save pictures of each session's first trial"
    )
    return ap


def train_models(args, operators: list[int], methods: list[str]) -> dict[tuple[int, str], Path]:
    """A model per operator and trained method, from a synthetic session of its own. One
    after the other: the fits use both cores (two at once took two to five times longer each)."""
    folder = args.out / "models"
    models = {(op, m): folder / f"o{op}_{m}.npz" for op in operators for m in methods}
    models = {k: v for k, v in models.items() if method_card(k[1]).targets != "none"}
    for op in operators:
        _train_operator(args, op, methods, models)
    return models


def _train_operator(args, op: int, methods: list[str], models) -> None:
    folder, logs = args.out / "models", args.out / "logs"
    for m in methods:
        if (op, m) not in models:
            continue
        scenario = method_card(m).training_scenario
        model = models[(op, m)]
        if model.exists():
            print(f"  model {model} exists: reused", flush=True)
            continue
        rec = folder / f"o{op}_{scenario}.mcap"
        if not rec.exists():
            run_step(
                "training session",
                teleop_argv("run", "emg_source", "--scenario", scenario, "--offline",
                            "--save", str(rec), "--operator", str(op),
                            "--seed", str(1000 * args.seed + op),
                            "--minutes", str(args.training_minutes)),
                logs / f"training_o{op}_{scenario}.log",
                600,
            )  # fmt: skip
        t = time.monotonic()
        run_step(
            f"training {m} for operator {op}",
            teleop_argv("train", str(rec), "--out", str(model), "--method", m),
            logs / f"train_o{op}_{m}.log",
            1800,
        )
        print(f"  trained {m} for operator {op} in {time.monotonic() - t:.0f} s", flush=True)


class Progress:
    """Counts the trials as the bridges report them (TaskEvent on <prefix>/*/task)."""

    def __init__(self, total: int) -> None:
        self.total, self.done, self.sim_s = total, 0, 0.0
        self.started = time.monotonic()
        self.lock = threading.Lock()
        self.tty = sys.stdout.isatty()

    def on_sample(self, sample: zenoh.Sample) -> None:
        try:
            e = decode(sample.payload.to_bytes(), str(sample.encoding), TaskEvent)
        except DecodeError:
            return
        if not e.done:
            return
        with self.lock:
            self.done += 1
            self.sim_s += e.t_s
            rig = str(sample.key_expr).split("/")[-2]
            result = "placed" if e.success else "FAILED"
            self.show(f"{rig} {e.object}: {result} in {e.t_s:.1f} s, {e.tries} tries")

    def show(self, line: str) -> None:
        wall = time.monotonic() - self.started
        frac = self.done / max(self.total, 1)
        bar = "#" * round(30 * frac) + "." * (30 - round(30 * frac))
        eta = wall / frac - wall if frac > 0 else float("nan")
        speed = self.sim_s / wall if wall > 0 else 0.0
        status = (
            f"[{bar}] {self.done}/{self.total} trials, {wall / 60:.1f} min, "
            f"eta {eta / 60:.1f} min, {speed:.1f}x real time"
        )
        if self.tty:
            print(f"\r\033[K{line}\n{status}", end="", flush=True)
        else:
            print(f"{line} | {status}", flush=True)


def start_session(args, s: Session, endpoint: str, model: Path | None, objects: str) -> Supervisor:
    """The four services of one session on rig ``s.name``, a launch spec under a supervisor."""
    logs = args.out / "logs" / s.name
    results = args.out / "trials" / f"{s.name}.jsonl"
    results.parent.mkdir(parents=True, exist_ok=True)
    results.unlink(missing_ok=True)
    block = ["--congestion", "block"]
    bridge = ["--scene", "pick_place", "--objects", objects, "--clock", "sim",
              "--results", str(results), "--trial-timeout", str(args.trial_timeout)]  # fmt: skip
    if args.gui:
        bridge.append("--gui")
    if args.frames:
        bridge += ["--frames", str(args.out / "frames" / s.name)]
    decoder = ["--method", s.method] + (["--model", str(model)] if model else [])
    seed = str(1000 * args.seed + 500 + s.operator)
    source = ["--scenario", "pick_place", "--technique", s.method, "--clock", "sim",
              "--operator", str(s.operator), "--seed", seed]  # fmt: skip
    services = [
        ServiceSpec(service=name, args=[*block, *extra], restart="never")
        for name, extra in (
            ("robot_bridge", bridge),
            ("mapper", []),
            ("decoder", decoder),
            ("emg_source", source),
        )
    ]
    spec = one_machine(endpoint, services, rig=s.name.replace("_", "-"), router=False)
    supervisor = local_supervisor(spec, logs)
    supervisor.start()
    return supervisor


def read_trials(args, s: Session) -> list[dict]:
    path = args.out / "trials" / f"{s.name}.jsonl"
    rows = []
    for line in path.read_text().splitlines() if path.exists() else []:
        r = json.loads(line)
        rows.append(
            {
                "operator": s.operator,
                "method": s.method,
                "order": s.order,
                **{k: r[k] for k in ("trial", "object", "task", "success", "tries")},
                "time_s": round(r["time_s"], 2),
            }
        )
    return rows


SESSION_SERVICES = ("robot_bridge", "mapper", "decoder", "emg_source")


def run_sessions(args, sessions, models, endpoint, objects, n_objects) -> list[dict]:
    """Runs --jobs sessions at a time; returns every trial."""
    pending, running, trials = list(sessions), [], []
    limit_s = 60 + n_objects * (args.trial_timeout + 10) * 4  # wall: generous, a hung session
    try:
        _run_all(args, pending, running, trials, models, endpoint, objects, n_objects, limit_s)
    finally:
        for _, supervisor, _ in running:
            supervisor.shutdown()
    return trials


def _run_all(args, pending, running, trials, models, endpoint, objects, n_objects, limit_s):
    while pending or running:
        while pending and len(running) < args.jobs:
            s = pending.pop(0)
            supervisor = start_session(
                args, s, endpoint, models.get((s.operator, s.method)), objects
            )
            running.append((s, supervisor, time.monotonic()))
        time.sleep(0.2)
        for item in list(running):
            s, supervisor, started = item
            supervisor.poll()
            crashed = [n for n in SESSION_SERVICES[1:] if supervisor.done(n)]
            bridge_done = supervisor.done("robot_bridge")
            if not bridge_done and not crashed and time.monotonic() - started < limit_s:
                continue
            running.remove(item)
            code = supervisor.returncode("robot_bridge") if bridge_done else None
            supervisor.shutdown()
            got = read_trials(args, s)
            trials += got
            if code != 0 or len(got) < n_objects:
                why = crashed[0] if crashed else "robot_bridge"
                log = args.out / "logs" / s.name / f"{why}.log"
                print(f"\nerror: session {s.name} ended early ({why}); log {log}", flush=True)
                raise SystemExit(1)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    exit_on_sigterm()
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    known = techniques()
    unknown = [m for m in methods if m not in known]
    if unknown or not methods or len(set(methods)) != len(methods):
        raise SystemExit(
            f"error: --methods {args.methods}: use distinct ones of {', '.join(known)}"
        )
    if args.operators < 1 or args.jobs < 1 or args.trial_timeout <= 0:
        raise SystemExit("error: --operators, --jobs and --trial-timeout must be positive")
    try:
        objects = select(args.objects)
    except ValueError as exc:
        raise SystemExit(f"error: {exc}") from exc
    if not port_free("127.0.0.1", args.port):
        raise SystemExit(f"error: port {args.port} on 127.0.0.1 is in use; pass --port")
    if args.gui and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise SystemExit("error: --gui needs a display (DISPLAY is not set); try --frames")
    args.out.mkdir(parents=True, exist_ok=True)
    operators = list(range(args.first_operator, args.first_operator + args.operators))
    sessions = plan(operators, methods, args.seed)
    names = ",".join(o.name for o in objects)
    t0 = time.monotonic()
    print(f"[1/3] training models for {len(operators)} operators", flush=True)
    models = train_models(args, operators, methods)
    endpoint = f"tcp/127.0.0.1:{args.port}"
    print(
        f"[2/3] {len(sessions)} sessions x {len(objects)} objects on a router at {endpoint}",
        flush=True,
    )
    router = local_supervisor(one_machine(endpoint, []), args.out / "logs")
    observer = None
    try:
        router.start()
        if not wait_for_port("127.0.0.1", args.port, 15):
            log = (args.out / "logs" / "router.log").read_text(errors="replace")
            raise SystemExit(f"error: the router did not come up:\n{log[-2000:]}")
        observer = open_session(client_config([endpoint]), 10)
        progress = Progress(len(sessions) * len(objects))
        sub = observer.declare_subscriber(KeySpace().of_every_rig("task"), progress.on_sample)
        trials = run_sessions(args, sessions, models, endpoint, names, len(objects))
        sub.undeclare()
    finally:
        if observer is not None:
            observer.close()
        router.shutdown()
    print(f"\n[3/3] writing the results into {args.out}", flush=True)
    write_csv(trials, args.out / "trials.csv")
    rows = table(trials)
    text = render(rows)
    wall = time.monotonic() - t0
    run = {
        "operators": operators,
        "objects": [o.name for o in objects],
        "sessions": [s.__dict__ | {"name": s.name} for s in sessions],
        "wall_time_s": round(wall, 1),
        "simulated_time_s": round(sum(t["time_s"] for t in trials), 1),
    }
    write_json(rows, args.out / "table.json", {"run": run})
    command = " ".join(sys.argv[1:] if argv is None else argv)
    summary = (
        f"{len(operators)} operators (ids {operators[0]}-{operators[-1]}), {len(objects)} objects, "
        f"{len(trials)} trials, {run['simulated_time_s']:.0f} s simulated in {wall / 60:.1f} min "
        f"(`teleop experiment {command}`)"
    )
    (args.out / "table.md").write_text(
        f"# Pick and place with simulated novices\n\n{text}\n\n{ordering(rows)}\n\n"
        f"{small_objects(rows)}\n\n{summary}\n"
    )
    write_chart(trials, args.out / "times_per_object.png", args.trial_timeout)
    print(text)
    print(ordering(rows))
    print(small_objects(rows))
    print(
        f"{len(trials)} trials, {run['simulated_time_s']:.0f} s simulated in {wall / 60:.1f} min; "
        f"see {args.out / 'table.md'}, trials.csv, times_per_object.png"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
