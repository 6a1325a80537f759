"""How many rigs one decoder process serves: the largest N whose every EMG frame is decoded with
a p99 latency under 5 ms, and the largest without loss or backlog.

Run:  .venv/bin/python bench/decoder_rigs.py [--rigs 10,20,30,40,50,60] [--seconds 8]
        [--model model.npz --method hybrid] [--frames-per-s 100]
One router (loopback, multicast off). For each N, in increasing order: one `teleop run decoder
--rigs r0,...` with one shared model, a driver publishing Myo-like frames (2 samples x 8 int8,
200 Hz, so 100 frames/s) for each of the N rigs, the rigs' phases spread over the frame
period as independent armbands are, and a sink timing each psi from its frame's stamp (frame
published -> psi received: two hops and the decoding). Prints p50 / p99 and the frames that got
no psi, per N, and the CPU the decoder process used over the driven seconds (in cores, and
ms a frame) beside the router's and the sink's, which share the machine with it; the search
stops at the first N with a missing psi or a p99 over 50 ms. The decoder runs Python's one
thread at a time, so N is per core; the last line says how many rigs a core of the decoder's
own would serve at the CPU per frame measured. Without --model a Method 1 model
is trained first, as `teleop demo` does.

The anchor, run just before the decoder for each N on the same router, driver and sink: a
bare relay process with one zenoh session and a subscriber per rig that msgpack-decodes each
frame and publishes a psi-shaped map from it (no model, queue or validation). Its CPU a frame
is what zenoh-python itself costs here; each N prints the decoder's figures as ratios to it.
Each process's CPU is split by thread (Linux /proc): the main thread (the decoder's loop),
the receiving threads (zenoh-python's callbacks: decoding and validating, and handling the
frame when the loop is idle) and zenoh's own runtime threads, which run beside Python's one
lock: the first two bound the rigs one process serves whatever the cores.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from pipeline_latency import _popen, cpu_s, stop, teleop, train  # noqa: E402
from zenoh_chain import myo_frame  # noqa: E402

from teleop.launch.processes import exit_on_sigterm, free_port, wait_for_port  # noqa: E402

BACKLOG_MS = 50.0  # a p99 past this: the decoder no longer keeps up
WARM_UP_S = 1.0


def drive(endpoint: str, rigs: int, seconds: float, frames_per_s: float) -> None:
    """Publish frames for ``rigs`` rigs; print the frames sent per rig after the warm-up."""
    import msgpack
    import zenoh

    from common.codec import encoding_of
    from common.messages import EmgFrame
    from common.session import client_config

    session = zenoh.open(client_config([endpoint]))
    encoding = zenoh.Encoding(encoding_of(EmgFrame))
    block = zenoh.CongestionControl.BLOCK
    pubs = [
        session.declare_publisher(f"teleop/r{i}/emg", encoding=encoding, express=True,
                                  congestion_control=block)
        for i in range(rigs)
    ]  # fmt: skip
    period = 1.0 / frames_per_s
    t0 = time.monotonic() + 0.5
    sent = [0] * rigs
    counted = [0] * rigs
    n = 0
    while True:
        rig, k = n % rigs, n // rigs
        due = t0 + k * period + rig * period / rigs
        if due - t0 > seconds:
            break
        time.sleep(max(0.0, due - time.monotonic()))
        pubs[rig].put(msgpack.packb(myo_frame(sent[rig], 2.0 * frames_per_s)))
        sent[rig] += 1
        if due - t0 >= WARM_UP_S:
            counted[rig] += 1
        n += 1
    print(
        json.dumps(
            {"sent": sent, "counted_from_seq": [s - c for s, c in zip(sent, counted, strict=True)]}
        )
    )
    session.close()


def sink(endpoint: str, seconds: float) -> None:
    """Print, per rig, the latencies (ms) of psi by source frame seq."""
    import zenoh

    from common.codec import decode_any
    from common.session import client_config

    session = zenoh.open(client_config([endpoint]))
    out: dict[str, dict[int, float]] = {}

    def on_psi(sample) -> None:
        now = time.time_ns()
        msg = decode_any(sample.payload.to_bytes(), str(sample.encoding))
        rig = str(sample.key_expr).split("/")[1]
        out.setdefault(rig, {})[msg.source_seq] = (now - msg.source_stamp_ns) / 1e6

    session.declare_subscriber("teleop/*/subspace", on_psi)
    time.sleep(seconds)
    print(json.dumps(out))
    session.close()


def relay(endpoint: str, rigs: int, seconds: float) -> None:
    """The anchor: a bare zenoh process shaped like the decoder (one session, a subscriber per
    rig, the callback on zenoh-python's thread) that only msgpack-decodes each frame and
    publishes a psi message built from it as a plain map, no model, queue or validation."""
    import msgpack
    import zenoh

    from common.codec import encoding_of
    from common.messages import SubspacePoint
    from common.session import client_config

    session = zenoh.open(client_config([endpoint]))
    encoding = zenoh.Encoding(encoding_of(SubspacePoint))
    block = zenoh.CongestionControl.BLOCK

    def relay_rig(i: int):
        pub = session.declare_publisher(f"teleop/r{i}/subspace", encoding=encoding,
                                        express=True, congestion_control=block)  # fmt: skip

        def on_frame(sample) -> None:
            frame = msgpack.unpackb(sample.payload.to_bytes())
            seq, stamp_ns = frame["seq"], frame["stamp_ns"]
            psi = {"seq": seq, "psi": [0.5, 0.5, 0.5], "mode": "normal", "gesture": "rest",
                   "method": "relay", "source_seq": seq, "source_stamp_ns": stamp_ns,
                   "published_ns": time.time_ns()}  # fmt: skip
            pub.put(msgpack.packb(psi))

        return pub, session.declare_subscriber(f"teleop/r{i}/emg", on_frame)

    exit_on_sigterm()  # stop() sends SIGINT: leave through the finally, quietly
    try:
        kept = [relay_rig(i) for i in range(rigs)]  # declarations live while referenced
        kept.append(session.liveliness().declare_token("teleop/relay/alive/decoder/relay"))
        time.sleep(seconds)
    finally:
        session.close()


ZENOH_THREAD = re.compile(r"(rx|tx|app|net|acc)-\d+")  # zenoh's own (Rust) threads


def thread_cpu_s(pid: int) -> dict[str, float]:
    """CPU (s) a process's threads used so far, by kind: ``loop`` (the main thread: a
    service's loop), ``zenoh`` (zenoh's runtime threads, which do not hold Python's lock) and
    ``receivers`` (the rest: zenoh-python's callback threads)."""
    used = dict.fromkeys(("loop", "receivers", "zenoh"), 0.0)
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            name = (task / "comm").read_text().strip()
            cpu = cpu_s(pid, task.name)
        except OSError:
            continue  # the thread ended meanwhile
        if task.name == str(pid):
            used["loop"] += cpu
        elif ZENOH_THREAD.fullmatch(name):
            used["zenoh"] += cpu
        else:
            used["receivers"] += cpu
    return used


@dataclass
class Run:
    """One N: latencies (ms) of the counted frames, frames without psi, the decoder's CPU
    (cores) in all and by thread kind (thread_cpu_s), the router's and the sink's."""

    p50_ms: float
    p99_ms: float
    missing: int
    cores: float
    split: dict[str, float]
    others: float


def one_run(endpoint: str, n: int, model: Path | None, args, router: int) -> Run:
    """N rigs through the decoder (without ``model``: the bare relay instead); CPU over the
    driven seconds (``router``: the router's pid)."""
    rigs = ",".join(f"r{i}" for i in range(n))
    if model is None:
        here = [sys.executable, __file__, "--role", "relay", endpoint]
        decoder = _popen([*here, str(n), str(args.seconds + 30)])
    else:
        decoder = _popen(teleop("run", "decoder", "--method", args.method, "--model", str(model),
                                "--rigs", rigs, "--connect", endpoint,
                                "--log-level", "ERROR"))  # fmt: skip
    try:
        wait_alive(endpoint, 1 if model is None else n)
        here = [sys.executable, __file__]
        sink_p = _popen([*here, "--role", "sink", endpoint, str(args.seconds + 3)],
                        stdout=subprocess.PIPE, text=True)  # fmt: skip
        time.sleep(1.0)  # the sink's subscriber is declared
        driver = _popen([*here, "--role", "drive", endpoint, str(n), str(args.seconds),
                         str(args.frames_per_s)], stdout=subprocess.PIPE, text=True)  # fmt: skip
        watched = (decoder.pid, router, sink_p.pid)
        cpu0, t0 = [cpu_s(p) for p in watched], time.monotonic()
        split0 = thread_cpu_s(decoder.pid)
        out = driver.communicate()[0]
        dt_s = time.monotonic() - t0
        split = {k: (v - split0[k]) / dt_s for k, v in thread_cpu_s(decoder.pid).items()}
        cores = [(cpu_s(p) - c) / dt_s for p, c in zip(watched, cpu0, strict=True)]
        sent = json.loads(out)
        got = json.loads(sink_p.communicate()[0])
    finally:
        stop([decoder])
    latencies, missing = [], 0
    for i in range(n):
        by_seq = got.get(f"r{i}", {})
        for seq in range(sent["counted_from_seq"][i], sent["sent"][i]):
            if str(seq) in by_seq:
                latencies.append(by_seq[str(seq)])
            else:
                missing += 1
    p50, p99 = np.percentile(latencies, [50, 99]) if latencies else (float("inf"),) * 2
    return Run(float(p50), float(p99), missing, cores[0], split, cores[1] + cores[2])


def wait_alive(endpoint: str, n: int, timeout_s: float = 60.0) -> None:
    """Until the decoder's liveliness tokens of all n rigs are up."""
    import zenoh

    from common.session import client_config

    session = zenoh.open(client_config([endpoint]))
    try:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            alive = list(session.liveliness().get("teleop/*/alive/decoder/*"))
            if len([r for r in alive if r.ok]) >= n:
                return
            time.sleep(0.2)
        raise SystemExit(f"error: the decoder did not come up for {n} rigs")
    finally:
        session.close()


def main() -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--rigs", default="10,20,30,40,50,60,80", help="N to try, increasing")
    ap.add_argument("--seconds", type=float, default=8.0, help="driven per N, s")
    ap.add_argument("--frames-per-s", type=float, default=100.0, help="frames per rig per s")
    ap.add_argument("--model", type=Path, help="decoder model (default: train Method 1)")
    ap.add_argument("--method", default="hybrid")
    ap.add_argument("--p99-limit", type=float, default=5.0, help="latency bound, ms")
    ap.add_argument("--role", nargs="+", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.role:
        role, endpoint, *rest = args.role
        if role == "drive":
            drive(endpoint, int(rest[0]), float(rest[1]), float(rest[2]))
        elif role == "relay":
            relay(endpoint, int(rest[0]), float(rest[1]))
        else:
            sink(endpoint, float(rest[0]))
        return 0
    exit_on_sigterm()
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    best = {"p99": 0, "lossless": 0}
    with tempfile.TemporaryDirectory() as d:
        model = args.model or train(Path(d))
        router = _popen(teleop("router", "--listen", endpoint), stdout=subprocess.DEVNULL)
        try:
            if not wait_for_port("127.0.0.1", port, 30):
                raise SystemExit("error: the router did not come up")
            for n in (int(x) for x in args.rigs.split(",")):
                frames_per_s = n * args.frames_per_s
                anchor = one_run(endpoint, n, None, args, router.pid)
                run = one_run(endpoint, n, model, args, router.pid)
                for who, r in (("relay", anchor), ("decoder", run)):
                    ms = {k: 1000 * v / frames_per_s for k, v in r.split.items()}
                    print(f"N={n:<4} {frames_per_s:6.0f} frames/s  {who:<7}  p50 {r.p50_ms:6.2f} "
                          f"ms  p99 {r.p99_ms:6.2f} ms  missing {r.missing}  {r.cores:.2f} core "
                          f"({1000 * r.cores / frames_per_s:.3f} ms CPU a frame: loop "
                          f"{ms['loop']:.3f}, receiving threads {ms['receivers']:.3f}, zenoh "
                          f"{ms['zenoh']:.3f}), router + sink {r.others:.2f} core",
                          flush=True)  # fmt: skip
                ratios = (run.cores / anchor.cores, run.p50_ms / anchor.p50_ms,
                          run.p99_ms / anchor.p99_ms)  # fmt: skip
                print(f"N={n:<4} decoder / bare relay: CPU a frame {ratios[0]:.2f}x, "
                      f"p50 {ratios[1]:.2f}x, p99 {ratios[2]:.2f}x", flush=True)  # fmt: skip
                if run.missing or run.p99_ms > BACKLOG_MS:
                    break
                best["lossless"] = n
                best["cpu_ms"] = 1000 * run.cores / frames_per_s
                best["relay_ms"] = 1000 * anchor.cores / frames_per_s
                if run.p99_ms < args.p99_limit:
                    best["p99"] = n
        finally:
            stop([router])
    print(
        f"one decoder process (one core): {best['p99']} rigs with p99 < {args.p99_limit} ms; "
        f"{best['lossless']} rigs without loss or backlog (p99 < {BACKLOG_MS:.0f} ms)"
    )
    if "cpu_ms" in best:
        # the driver, the sink and the router share this machine's cores with the decoder
        per_core = 1000 / best["cpu_ms"] / args.frames_per_s
        relay_core = 1000 / best["relay_ms"] / args.frames_per_s
        print(f"at {best['cpu_ms']:.3f} ms of the decoder's CPU a frame ({best['lossless']} rigs), "
              f"a core of its own would serve {per_core:.0f} rigs; the bare relay, at "
              f"{best['relay_ms']:.3f} ms, {relay_core:.0f}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
