"""The processes of bench/pipeline_latency.py: a bare zenoh chain shaped like ours, and the
sink that times both it and the real pipeline. Each is a client of one router, multicast off.

  python bench/zenoh_chain.py source ENDPOINT KEY DURATION_S   Myo-like frames (an EmgFrame's
      fields: 2 x 8 int8 samples), 100/s
  python bench/zenoh_chain.py relay ENDPOINT IN OUT DURATION_S  msgpack decode + re-encode
  python bench/zenoh_chain.py decoder-relay ENDPOINT IN OUT DURATION_S MODEL METHOD
      the decoder's own work on each frame and none of its service: the frame decoded and
      checked as an EmgFrame, one step of the method's decoder, a psi message built and encoded
  python bench/zenoh_chain.py sink ENDPOINT KEY DURATION_S      prints latencies (ms) as JSON
  python bench/zenoh_chain.py pipeline-sink ENDPOINT EMG COMMAND DURATION_S
      EMG frame published -> command received, matched by the command's source_seq; with the
      stages from the stamps the command carries (EMG published -> psi published -> command
      published -> received) and the latency figures of the services' heartbeats
"""

from __future__ import annotations

import json
import random
import sys
import threading
import time
from pathlib import Path

import msgpack
import zenoh

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from common.codec import decode_any  # noqa: E402
from common.session import client_config  # noqa: E402

FRAMES_PER_S = 100


def myo_frame(seq: int, rate_hz: float) -> dict:
    """An EMG frame's fields as a Myo sends them: 2 x 8 random int8 samples, then stamped now
    (its stamp and ``published_ns`` alike), as it goes out."""
    samples = [[random.randint(-128, 127) for _ in range(8)] for _ in range(2)]
    now = time.time_ns()
    return {"seq": seq, "stamp_ns": now, "published_ns": now, "samples": samples,
            "rate_hz": rate_hz, "channels": 8, "sample_type": "int8",
            "units": "counts"}  # fmt: skip


def source(session: zenoh.Session, key: str, duration_s: float) -> None:
    pub = session.declare_publisher(key)
    period = 1.0 / FRAMES_PER_S
    t0 = time.monotonic()
    seq = 0
    while time.monotonic() - t0 < duration_s:
        pub.put(msgpack.packb(myo_frame(seq, 2.0 * FRAMES_PER_S)))
        seq += 1
        time.sleep(max(0.0, t0 + seq * period - time.monotonic()))


def relay(session: zenoh.Session, key_in: str, key_out: str, duration_s: float) -> None:
    pub = session.declare_publisher(key_out)

    def on_sample(sample: zenoh.Sample) -> None:
        msg = msgpack.unpackb(sample.payload.to_bytes())
        pub.put(msgpack.packb(msg))

    session.declare_subscriber(key_in, on_sample)
    time.sleep(duration_s)


def decoder_relay(
    session: zenoh.Session, key_in: str, key_out: str, duration_s: float, model: str, method: str
) -> None:
    """A relay that does what the decoder service does with a frame, without its runtime
    (queue, counters, latency figures, heartbeat): decode and check it (common/codec.py), step
    the method's decoder, build the service's psi message (``psi_message``) and encode it. The
    psi carries the frame's ``published_ns`` on, as the bare relays carry theirs, so the sink
    times the whole chain."""
    import numpy as np

    from common.codec import decode_as, encode
    from common.messages import EmgFrame
    from services.decoder.methods.base import load_method
    from services.decoder.node import psi_message

    fitted = load_method(Path(model), method, False)
    stream = fitted.stream()
    if stream is None or stream.channels != 8 or stream.rate_hz not in (None, 2.0 * FRAMES_PER_S):
        raise SystemExit(f"error: {model} does not decode this chain's 8-channel 200 Hz EMG frames")
    stepper = fitted.stepper()
    stepper.step(np.zeros((2, 8)), False)  # its compiled code loaded before the first frame
    pub = session.declare_publisher(key_out)

    def on_sample(sample: zenoh.Sample) -> None:
        frame = decode_as(sample.payload.to_bytes(), EmgFrame)
        decoded = stepper.step(np.asarray(frame.samples, float), False)
        psi = psi_message(decoded, frame.seq, method, frame.seq, frame.stamp_ns,
                          frame.published_ns)  # fmt: skip
        pub.put(encode(psi))

    session.declare_subscriber(key_in, on_sample)
    print("ready", flush=True)  # the model is loaded: the chain's source may start
    time.sleep(duration_s)


def sink(session: zenoh.Session, key: str, duration_s: float) -> list[float]:
    out: list[float] = []

    def on_sample(sample: zenoh.Sample) -> None:
        msg = msgpack.unpackb(sample.payload.to_bytes())
        out.append((time.time_ns() - msg["published_ns"]) / 1e6)

    session.declare_subscriber(key, on_sample)
    time.sleep(duration_s)
    return out


def pipeline_sink(session: zenoh.Session, emg: str, command: str, duration_s: float) -> dict:
    """``total``: ms per command; ``stages``: ms per command of (EMG published -> psi published,
    psi published -> command published, command published -> received here); ``services``:
    each service's latency p50s (ms) from its last heartbeat on the same rig."""
    published: dict[int, int] = {}
    total: list[float] = []
    stages: list[tuple[float, float, float]] = []
    services: dict[str, dict[str, float]] = {}
    lock = threading.Lock()

    def on_emg(sample: zenoh.Sample) -> None:
        msg = decode_any(sample.payload.to_bytes(), str(sample.encoding))
        with lock:
            published[msg.seq] = msg.published_ns

    def on_command(sample: zenoh.Sample) -> None:
        now = time.time_ns()
        msg = decode_any(sample.payload.to_bytes(), str(sample.encoding))
        with lock:
            sent = published.pop(msg.source_seq, None)
        if sent is not None:
            total.append((now - sent) / 1e6)
            psi, cmd = msg.subspace_published_ns, msg.published_ns
            stages.append(((psi - sent) / 1e6, (cmd - psi) / 1e6, (now - cmd) / 1e6))

    def on_status(sample: zenoh.Sample) -> None:
        msg = decode_any(sample.payload.to_bytes(), str(sample.encoding))
        services[msg.service] = {k: v.p50_ms for k, v in msg.latency.items()}

    rig = emg.rsplit("/", 1)[0]
    session.declare_subscriber(emg, on_emg)
    session.declare_subscriber(command, on_command)
    session.declare_subscriber(f"{rig}/status/*", on_status)
    time.sleep(duration_s)
    return {"total": total, "stages": stages, "services": services}


def main(argv: list[str]) -> int:
    role, endpoint, *rest = argv
    session = zenoh.open(client_config([endpoint]))
    try:
        if role == "source":
            source(session, rest[0], float(rest[1]))
        elif role == "relay":
            relay(session, rest[0], rest[1], float(rest[2]))
        elif role == "decoder-relay":
            decoder_relay(session, rest[0], rest[1], float(rest[2]), rest[3], rest[4])
        elif role == "sink":
            print(json.dumps(sink(session, rest[0], float(rest[1]))))
        elif role == "pipeline-sink":
            print(json.dumps(pipeline_sink(session, rest[0], rest[1], float(rest[2]))))
        else:
            raise SystemExit(f"error: unknown role {role!r}")
    finally:
        session.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
