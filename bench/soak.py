"""Hours, not minutes: the whole pipeline for a given time, per window of it each service's
memory and CPU, the EMG frames lost, and EMG-to-command latency p50 / p99.

Run:  .venv/bin/python bench/soak.py [--minutes 60] [--window-minutes 5] [--recorder] [--view]
One router (loopback, multicast off), robot_bridge, mapper, decoder (Method 1, trained first on
a 2-minute synthetic session as `teleop demo` does, or --model), emg_source (the synthetic
operator moving freely), and with --recorder `teleop record` writing everything, with --view
`teleop view` and a Foxglove client (its own process, counting what it gets) subscribed to all
it serves. This process subscribes to the
EMG (a frame lost: a gap in its sequence numbers) and to the commands (latency from the EMG
frame's publication to the command's arrival here). Per window it prints the frames, the frames
lost, latency p50 / p99, and each service's resident memory (MB, mean over the window) and CPU
(% of a core), and the CPU the rest of the machine used meanwhile (% of a core: other jobs
that may slow a window); at the end each service's memory growth from the first window to the
last, the total lost, the largest window p99 over the first window's and, with --view, the
messages the client got per channel. --json OUT writes the windows.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import zenoh

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the checkout, run as a script
from bench.pipeline_latency import _popen, cpu_s, stop, teleop, train  # noqa: E402
from common.codec import decode_any  # noqa: E402
from common.session import client_config  # noqa: E402
from teleop.launch.processes import exit_on_sigterm, free_port, wait_for_port  # noqa: E402

SAMPLE_S = 5.0  # memory and CPU sampled this often
PENDING_S = 10.0  # an EMG frame without a command after this long is forgotten
START_S = 6.0  # start-up before the first window


def machine_cpu_s() -> float:
    """CPU time (s) every process of the machine has used so far, all cores (Linux /proc/stat:
    user, nice, system, irq, softirq)."""
    fields = Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]
    busy = sum(int(fields[i]) for i in (0, 1, 2, 5, 6))
    return busy / os.sysconf("SC_CLK_TCK")


def rss_mb(pid: int) -> float:
    """Resident memory of a process, MB (Linux /proc)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


class Traffic:
    """EMG frames (sequence gaps) and commands (latency ms) as they arrive, per window."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.published: dict[int, int] = {}
        self.last_seq: int | None = None
        self.frames = self.lost = 0
        self.latency_ms: list[float] = []

    def on_emg(self, sample: zenoh.Sample) -> None:
        msg = decode_any(sample.payload.to_bytes(), str(sample.encoding))
        with self.lock:
            if self.last_seq is not None and msg.seq > self.last_seq + 1:
                self.lost += msg.seq - self.last_seq - 1
            self.last_seq = msg.seq
            self.frames += 1
            self.published[msg.seq] = msg.published_ns
            if len(self.published) > 4 * PENDING_S * 100:  # a frame's command never came
                old = time.time_ns() - PENDING_S * 1e9
                self.published = {s: t for s, t in self.published.items() if t > old}

    def on_command(self, sample: zenoh.Sample) -> None:
        now = time.time_ns()
        msg = decode_any(sample.payload.to_bytes(), str(sample.encoding))
        with self.lock:
            sent = self.published.pop(msg.source_seq, None)
            if sent is not None:
                self.latency_ms.append((now - sent) / 1e6)

    def take(self) -> tuple[int, int, list[float]]:
        """(frames, lost, latencies) since the last call."""
        with self.lock:
            out = (self.frames, self.lost, self.latency_ms)
            self.frames, self.lost, self.latency_ms = 0, 0, []
        return out


def services(args: argparse.Namespace, endpoint: str, model: Path, folder: Path) -> list[list[str]]:
    conn = ["--connect", endpoint]
    out = [
        ["run", "robot_bridge", *conn],
        ["run", "mapper", *conn],
        ["run", "decoder", "--method", args.method, "--model", str(model), *conn],
        ["run", "emg_source", "--scenario", "free", *conn],
    ]
    if args.recorder:
        out.append(["record", str(folder / "soak.mcap"), *conn])
    if args.view:
        out.append(["view", "--port", str(args.view_port), *conn])
    return out


def window_line(i: int, row: dict) -> str:
    mem = "  ".join(
        f"{n} {v['rss_mb']:.0f} MB {v['cpu_pct']:.0f} %" for n, v in row["services"].items()
    )
    return (
        f"window {i + 1}: {row['frames']} frames, {row['lost']} lost, latency p50 "
        f"{row['p50_ms']:.2f} ms p99 {row['p99_ms']:.2f} ms, the rest of the machine "
        f"{row['other_cpu_pct']:.0f} % | {mem}"
    )


def soak(
    args: argparse.Namespace, endpoint: str, folder: Path, model: Path
) -> tuple[list[dict], dict[str, int]]:
    """The windows, and the messages the Foxglove client got per channel (with --view)."""
    procs: dict[str, subprocess.Popen] = {}
    router = _popen(teleop("router", "--listen", endpoint), stdout=subprocess.DEVNULL)
    procs["router"] = router
    if not wait_for_port("127.0.0.1", int(endpoint.rsplit(":", 1)[1]), 30):
        raise SystemExit("error: the router did not come up")
    for argv in services(args, endpoint, model, folder):
        name = argv[1] if argv[0] == "run" else argv[0]
        log = (folder / f"{name}.log").open("w")
        procs[name] = _popen(teleop(*argv), stdout=log, stderr=subprocess.STDOUT)
    session = zenoh.open(client_config([endpoint]))
    traffic = Traffic()
    subs = [
        session.declare_subscriber("teleop/rig0/emg", traffic.on_emg),
        session.declare_subscriber("teleop/rig0/command", traffic.on_command),
    ]
    windows: list[dict] = []
    try:
        if args.view:
            wait_for_port("127.0.0.1", args.view_port, 30)
            url, seconds = f"ws://127.0.0.1:{args.view_port}", args.minutes * 60 + 4 * START_S
            argv = [sys.executable, "-m", "fakes.foxglove_client", url, "--seconds", str(seconds)]
            checkout = Path(__file__).resolve().parents[1]  # fakes/ is not installed
            procs["foxglove_client"] = _popen(argv, stdout=subprocess.PIPE, text=True, cwd=checkout)
        time.sleep(START_S)
        traffic.take()
        window_s = args.window_minutes * 60
        for i in range(max(1, round(args.minutes / args.window_minutes))):
            cpu0 = {n: cpu_s(p.pid) for n, p in procs.items()}
            machine0, own0 = machine_cpu_s(), time.process_time()
            t0, rss = time.monotonic(), {n: [] for n in procs}
            while (left := t0 + window_s - time.monotonic()) > 0:
                time.sleep(min(SAMPLE_S, left))
                for n, p in procs.items():
                    if p.poll() is not None:
                        raise SystemExit(f"error: {n} exited ({p.returncode}); see {folder}")
                    rss[n].append(rss_mb(p.pid))
            elapsed = time.monotonic() - t0
            ours = sum(cpu_s(p.pid) - cpu0[n] for n, p in procs.items())
            ours += time.process_time() - own0
            other = max(0.0, machine_cpu_s() - machine0 - ours)
            frames, lost, latency = traffic.take()
            p50, p99 = np.percentile(latency, [50, 99]) if latency else (np.nan, np.nan)
            row = {
                "frames": frames,
                "lost": lost,
                "commands": len(latency),
                "p50_ms": float(p50),
                "p99_ms": float(p99),
                "other_cpu_pct": 100 * other / elapsed,
                "services": {
                    n: {
                        "rss_mb": float(np.mean(rss[n])),
                        "cpu_pct": 100 * (cpu_s(p.pid) - cpu0[n]) / elapsed,
                    }
                    for n, p in procs.items()
                },
            }
            windows.append(row)
            print(window_line(i, row), flush=True)
    finally:
        for s in subs:
            s.undeclare()
        session.close()
        stop(list(reversed(procs.values())))
    client = procs.get("foxglove_client")
    return windows, json.loads(client.stdout.read() or "{}") if client else {}


def summary(windows: list[dict]) -> dict:
    first, last = windows[0], windows[-1]
    return {
        "windows": len(windows),
        "lost_frames": sum(w["lost"] for w in windows),
        "frames": sum(w["frames"] for w in windows),
        "memory_growth_mb": {
            n: last["services"][n]["rss_mb"] - first["services"][n]["rss_mb"]
            for n in first["services"]
        },
        "cpu_pct": {
            n: float(np.mean([w["services"][n]["cpu_pct"] for w in windows]))
            for n in first["services"]
        },
        "p99_drift": max(w["p99_ms"] for w in windows) / first["p99_ms"],
    }


def main() -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--minutes", type=float, default=60.0, help="how long it runs")
    ap.add_argument("--window-minutes", type=float, default=5.0, help="length of a window")
    ap.add_argument("--model", type=Path, help="decoder model (default: train Method 1)")
    ap.add_argument("--method", default="hybrid")
    ap.add_argument("--recorder", action="store_true", help="also run `teleop record`")
    ap.add_argument("--view", action="store_true", help="also `teleop view` and a client on it")
    ap.add_argument("--json", type=Path, metavar="OUT", help="write the windows and summary")
    args = ap.parse_args()
    if args.minutes <= 0 or not 0 < args.window_minutes <= args.minutes:
        raise SystemExit("error: give --minutes > 0 and 0 < --window-minutes <= --minutes")
    args.view_port = free_port()
    exit_on_sigterm()  # Ctrl-C or SIGTERM: the finally blocks stop the children
    with tempfile.TemporaryDirectory() as d:
        folder = Path(d)
        model = args.model or train(folder)
        windows, viewed = soak(args, f"tcp/127.0.0.1:{free_port()}", folder, model)
    result = {**summary(windows), "view_messages": viewed}
    growth = ", ".join(f"{n} {v:+.1f}" for n, v in result["memory_growth_mb"].items())
    cpu = ", ".join(f"{n} {v:.0f} %" for n, v in result["cpu_pct"].items())
    print(
        f"\n{result['frames']} EMG frames over {len(windows)} windows, {result['lost_frames']} "
        f"lost\nmemory growth, first window to last (MB): {growth}\nCPU, mean (% of a core): "
        f"{cpu}\nlargest window p99 / first window's: {result['p99_drift']:.2f}x"
    )
    if args.view:
        got = ", ".join(f"{t} {n:,}" for t, n in sorted(viewed.items())) or "nothing"
        print(f"the Foxglove client got: {got}")
    if args.json:
        args.json.write_text(json.dumps({"windows": windows, "summary": result}, indent=2))
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    sys.exit(main())
