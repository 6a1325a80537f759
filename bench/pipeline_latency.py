"""EMG frame published -> command received at the bridge's hop, against a bare zenoh chain of the
same shape measured in the same run: the anchor of the pipeline's latency figures.

Run:  .venv/bin/python bench/pipeline_latency.py [--alternations 3] [--seconds 20]
        [--model model.npz --method hybrid] [--view]
One router (teleop router, loopback, multicast off). Each alternation runs first the bare
chain (bench/zenoh_chain.py: a source of Myo-like 2 x 8 int8 frames at 100 frames/s, two relays
that only msgpack-decode and re-encode, a sink; 3 hops), then the real pipeline (emg_source,
decoder, mapper, robot_bridge; a sink beside the bridge times each command from the EMG frame
it came from; 3 hops). For the pipeline it also prints where a command's time goes: the
stages between the stamps the command carries (EMG published -> psi published: the first hop
and the decoder; psi -> command published: the second hop and the mapper; the last hop), and
each service's own figures from its heartbeat (a hop as its main loop sees it, the decoder's
compute), medians over the alternations. Without --model a Method 1 model is trained first on
a 2-minute synthetic session, as `teleop demo` does. Prints p50 / p99 per run, then the
medians over the alternations and the pipeline's ratio to the bare chain. With --view each
alternation also runs the pipeline with `teleop view` attached and a Foxglove client
subscribed to all of it, and prints that run's ratio to the plain pipeline.

Two more anchors say where the pipeline's excess over the bare chain lies, each run in every
alternation and printed with its ratio to the bare chain and the pipeline's to it:
--loaded-anchor runs the bare chain beside a synthetic source and a simulated robot of another
rig (the machine carrying the work that the pipeline's source and bridge do besides their
hops); --decoder-anchor runs it with the decoder's own work on each frame in its first relay
(decode and check the frame, one step of the model, build and encode psi), none of the
service's runtime around it.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from teleop.launch.processes import exit_on_sigterm, free_port, terminate_with_parent, wait_for_port

CHAIN = str(Path(__file__).resolve().parent / "zenoh_chain.py")


def _popen(argv: list[str], **kw) -> subprocess.Popen:
    """A child that gets SIGTERM when this benchmark dies, however it dies."""
    return subprocess.Popen(argv, preexec_fn=terminate_with_parent, **kw)


def teleop(*args: str) -> list[str]:
    return [sys.executable, "-m", "teleop.cli", *args]


def stop(procs: list[subprocess.Popen]) -> None:
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in procs:
        try:
            p.wait(15)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def figures(latencies_ms: list[float]) -> tuple[float, float, int]:
    if not latencies_ms:
        raise SystemExit("error: a run measured nothing")
    p50, p99 = np.percentile(latencies_ms, [50, 99])
    return float(p50), float(p99), len(latencies_ms)


def bare_chain(
    endpoint: str, seconds: float, loaded: bool = False, decoder: tuple[Path, str] | None = None
) -> tuple[float, float, int]:
    """The bare chain's (p50, p99, count); ``loaded``: with a synthetic source and a simulated
    robot of another rig running beside it (the pipeline's work that is not its services' hops:
    EMG synthesis, physics), no decoder or mapper between them; ``decoder`` (model, method):
    its first relay does the decoder's work on each frame (zenoh_chain.py decoder-relay)."""
    load = []
    if loaded:
        rig = ["--rig", "load", "--connect", endpoint, "--log-level", "WARNING"]
        quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
        load = [
            _popen(teleop("run", "robot_bridge", *rig), **quiet),
            _popen(teleop("run", "emg_source", "--scenario", "free", *rig), **quiet),
        ]
        time.sleep(4.0)  # start-up, as the pipeline's
    try:
        return _bare_chain(endpoint, seconds, decoder)
    finally:
        stop(load)


def _bare_chain(
    endpoint: str, seconds: float, decoder: tuple[Path, str] | None
) -> tuple[float, float, int]:
    run_s = str(seconds + 3)
    if decoder is None:
        first = _popen([sys.executable, CHAIN, "relay", endpoint, "bench/a", "bench/b", run_s])
    else:
        model, method = decoder
        first = _popen(
            [sys.executable, CHAIN, "decoder-relay", endpoint, "bench/a", "bench/b", run_s,
             str(model), method],
            stdout=subprocess.PIPE,
            text=True,
        )  # fmt: skip
        if first.stdout.readline().strip() != "ready":  # its model loaded
            raise SystemExit(f"error: the decoder relay did not start (a model of {method}?)")
    second = _popen([sys.executable, CHAIN, "relay", endpoint, "bench/b", "bench/c", run_s])
    sink = _popen(
        [sys.executable, CHAIN, "sink", endpoint, "bench/c", run_s],
        stdout=subprocess.PIPE,
        text=True,
    )
    time.sleep(1.5)  # the relays and the sink declare their subscribers
    source = _popen([sys.executable, CHAIN, "source", endpoint, "bench/a", str(seconds)])
    source.wait()
    first.wait()
    second.wait()
    out, _ = sink.communicate()
    return figures(json.loads(out)[FRAMES_TO_SKIP:])


STAGES = ("EMG published -> psi published", "psi -> command published", "command -> received")
FRAMES_TO_SKIP = 100  # the first second of each run: routes and caches settling


def watch(url: str, seconds: float) -> threading.Thread:
    """A Foxglove client subscribed to everything `teleop view` serves, for ``seconds`` s."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the checkout: fakes/
    from fakes.foxglove_client import collect  # websockets, as the app connects

    t = threading.Thread(target=collect, args=(url, seconds), daemon=True)
    t.start()
    return t


def cpu_s(pid: int, thread: str | None = None) -> float:
    """CPU time (user + system, s) a process (or one of its threads, by id) has used so far
    (Linux /proc)."""
    stat = Path(f"/proc/{pid}" + (f"/task/{thread}" if thread else "") + "/stat")
    fields = stat.read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def pipeline(
    endpoint: str, seconds: float, model: Path, method: str, logs: Path, view: bool = False
) -> tuple[tuple[float, float, int], dict[str, float]]:
    """The pipeline's (p50, p99, count) and its stage p50s (ms, by name)."""
    conn = ["--connect", endpoint]
    services = [
        ["run", "robot_bridge", *conn],
        ["run", "mapper", *conn],
        ["run", "decoder", "--method", method, "--model", str(model), *conn],
        ["run", "emg_source", "--scenario", "free", "--after", "robot_bridge,mapper,decoder",
         *conn],
    ]  # fmt: skip
    ws_port = free_port()
    if view:
        services.insert(0, ["view", "--port", str(ws_port), *conn])
    procs = []
    for i, args in enumerate(services):
        log = (logs / f"{i}.log").open("w")
        procs.append(_popen(teleop(*args), stdout=log, stderr=subprocess.STDOUT))
    try:
        if view:
            wait_for_port("127.0.0.1", ws_port, 30)
            watch(f"ws://127.0.0.1:{ws_port}", seconds + 8.0)
        time.sleep(4.0)  # start-up; the sink skips its first second of commands too
        cpu0, t0 = cpu_s(procs[0].pid), time.monotonic()
        sink = _popen(
            [sys.executable, CHAIN, "pipeline-sink", endpoint, "teleop/rig0/emg",
             "teleop/rig0/command", str(seconds)],
            stdout=subprocess.PIPE,
            text=True,
        )  # fmt: skip
        out, _ = sink.communicate()
        if view:
            share = (cpu_s(procs[0].pid) - cpu0) / (time.monotonic() - t0)
            print(f"   teleop view used {100 * share:.0f} % of a core", flush=True)
    finally:
        stop(procs)
    result = json.loads(out)
    stages = np.asarray(result["stages"][FRAMES_TO_SKIP:]).reshape(-1, 3)
    p50s = dict(zip(STAGES, np.median(stages, axis=0).tolist(), strict=True)) if len(stages) else {}
    for service, recorders in sorted(result["services"].items()):
        p50s.update({f"{service}: {name}": v for name, v in recorders.items()})
    return figures(result["total"][FRAMES_TO_SKIP:]), p50s


def train(folder: Path) -> Path:
    rec, model = folder / "training.mcap", folder / "model.npz"
    for step in (
        ["run", "emg_source", "--scenario", "training", "--offline", "--save", str(rec)],
        ["train", str(rec), "--out", str(model), "--method", "hybrid"],
    ):
        subprocess.run(teleop(*step), check=True, capture_output=True)
    return model


def main() -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--alternations", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=20.0, help="measured per run, s")
    ap.add_argument("--model", type=Path, help="decoder model (default: train Method 1)")
    ap.add_argument("--method", default="hybrid")
    ap.add_argument(
        "--view",
        action="store_true",
        help="also run the pipeline with `teleop view` attached and a Foxglove client on it",
    )
    ap.add_argument(
        "--loaded-anchor",
        action="store_true",
        help="also run the bare chain beside a synthetic source and a simulated robot of "
        "another rig: the pipeline's own ratio once the machine carries their work too",
    )
    ap.add_argument(
        "--decoder-anchor",
        action="store_true",
        help="also run the chain with the decoder's work (decode and check the frame, a step "
        "of --method, build and encode psi) in its first relay, none of the service around it",
    )
    args = ap.parse_args()
    exit_on_sigterm()  # Ctrl-C or SIGTERM: the finally blocks stop the children
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    runs: dict[str, list[tuple[float, float, int]]] = {"bare chain": []}
    if args.loaded_anchor:
        runs["loaded chain"] = []
    if args.decoder_anchor:
        runs["decoder chain"] = []
    runs["pipeline"] = []
    stages: list[dict[str, float]] = []
    if args.view:
        runs["with view"] = []
    with tempfile.TemporaryDirectory() as d:
        folder = Path(d)
        model = args.model or train(folder)
        router = _popen(teleop("router", "--listen", endpoint), stdout=subprocess.DEVNULL)
        try:
            if not wait_for_port("127.0.0.1", port, 30):
                raise SystemExit("error: the router did not come up")
            for i in range(args.alternations):
                runs["bare chain"].append(bare_chain(endpoint, args.seconds))
                if args.loaded_anchor:
                    runs["loaded chain"].append(bare_chain(endpoint, args.seconds, True))
                if args.decoder_anchor:
                    work = bare_chain(endpoint, args.seconds, decoder=(model, args.method))
                    runs["decoder chain"].append(work)
                figs, p50s = pipeline(endpoint, args.seconds, model, args.method, folder)
                runs["pipeline"].append(figs)
                stages.append(p50s)
                if args.view:
                    viewed = pipeline(endpoint, args.seconds, model, args.method, folder, True)
                    runs["with view"].append(viewed[0])
                for name, r in runs.items():
                    p50, p99, n = r[-1]
                    print(f"#{i + 1} {name:<13} p50 {p50:6.2f} ms  p99 {p99:6.2f} ms  ({n})",
                          flush=True)  # fmt: skip
        finally:
            stop([router])
    med = {name: [statistics.median(x[k] for x in r) for k in (0, 1)] for name, r in runs.items()}
    print(f"\nmedian over {args.alternations} alternations, 3 hops each:")
    for name, (p50, p99) in med.items():
        print(f"  {name:<13} p50 {p50:6.2f} ms  p99 {p99:6.2f} ms")
    ratio = [med["pipeline"][k] / med["bare chain"][k] for k in (0, 1)]
    print(f"  pipeline / bare chain: p50 {ratio[0]:.1f}x  p99 {ratio[1]:.1f}x")
    print(
        f"\nwhere the pipeline's time goes, p50 ms (median over the alternations; a bare hop "
        f"{med['bare chain'][0] / 3:.2f}):"
    )
    for name in stages[0]:
        values = [s[name] for s in stages if name in s]
        print(f"  {name:<42} {statistics.median(values):6.2f}")
    for name in ("loaded chain", "decoder chain"):
        if name in med:
            for top, base in ((name, "bare chain"), ("pipeline", name)):
                ratio = [med[top][k] / med[base][k] for k in (0, 1)]
                print(f"  {top} / {base}: p50 {ratio[0]:.2f}x  p99 {ratio[1]:.2f}x")
    if args.view:
        ratio = [med["with view"][k] / med["pipeline"][k] for k in (0, 1)]
        print(f"  with view / pipeline:  p50 {ratio[0]:.2f}x  p99 {ratio[1]:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
