"""A headless client of the Foxglove WebSocket protocol (``foxglove.sdk.v1``), as Foxglove itself
speaks it with a saved layout: subscribe to every channel the moment it is advertised (once: a
refused subscription is not retried), and decode each message by its channel's schema (JSON,
or protobuf from the advertised FileDescriptorSet).
``other_ops`` keeps the server's other JSON messages (serverInfo, status).

As a process (a long run's client that keeps nothing but counts, e.g. for bench/soak.py):
    python -m fakes.foxglove_client ws://127.0.0.1:8765 --seconds 3600
prints, when the time is up or on SIGTERM / SIGINT, a JSON object: messages received per topic."""

from __future__ import annotations

import argparse
import asyncio
import base64
import json
import signal
import struct
import sys
import time
from collections import defaultdict
from dataclasses import dataclass, field

import websockets
from google.protobuf import descriptor_pb2, descriptor_pool, json_format, message_factory

SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA = 0x01


@dataclass
class Received:
    """Per topic: the schema name, the messages received, and (unless counting only) each
    (log time ns, decoded message) in arrival order."""

    schemas: dict[str, str] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=lambda: defaultdict(int))
    messages: dict[str, list[tuple[int, dict]]] = field(default_factory=lambda: defaultdict(list))
    server_name: str = ""
    other_ops: list[dict] = field(default_factory=list)


def _protobuf_decoder(schema_name: str, schema_b64: str):
    fds = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(schema_b64))
    pool = descriptor_pool.DescriptorPool()
    for fd in fds.file:
        pool.Add(fd)
    cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema_name))
    return lambda data: json_format.MessageToDict(
        cls.FromString(data), preserving_proto_field_name=True
    )


async def _subscribe(ws, channel_ids: list[int]) -> None:
    """One subscription per channel (its id = the channel's), each in its own message."""
    for cid in channel_ids:
        subs = [{"id": cid, "channelId": cid}]
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))


async def _collect(url: str, seconds: float, until, keep: bool) -> Received:
    got = Received()
    decoders: dict[int, tuple[str, object]] = {}
    raw: list[bytes] = []  # decoded after the run: this loop only reads, as fast as it can
    async with websockets.connect(
        url, subprotocols=[SUBPROTOCOL], max_size=None, max_queue=None
    ) as ws:
        end = time.monotonic() + seconds
        while time.monotonic() < end and not (until and until(got)):
            try:
                frame = await asyncio.wait_for(ws.recv(), min(0.5, end - time.monotonic()))
            except asyncio.TimeoutError:
                continue  # the time is up, or nothing came for 0.5 s: look at the clock
            except websockets.ConnectionClosed:
                break  # the server went away
            if isinstance(frame, str):
                op = json.loads(frame)
                if op["op"] == "serverInfo":
                    got.server_name = op["name"]
                if op["op"] != "advertise":
                    got.other_ops.append(op)  # as Foxglove, it never asks twice
                    continue
                new = []
                for ch in op["channels"]:
                    if ch["id"] in decoders:
                        continue
                    if ch["encoding"] == "json":
                        decode = json.loads
                    else:
                        decode = _protobuf_decoder(ch["schemaName"], ch["schema"])
                    decoders[ch["id"]] = (ch["topic"], decode)
                    got.schemas[ch["topic"]] = ch["schemaName"]
                    new.append(ch["id"])
                await _subscribe(ws, new)
            elif frame[0] == MESSAGE_DATA:
                got.counts[decoders[struct.unpack_from("<I", frame, 1)[0]][0]] += 1
                if keep:
                    raw.append(frame)
    for frame in raw:
        sub_id, log_time = struct.unpack_from("<IQ", frame, 1)
        topic, decode = decoders[sub_id]
        got.messages[topic].append((log_time, decode(frame[13:])))
    return got


def collect(url: str, seconds: float, until=None, keep: bool = True) -> Received:
    """Everything the server sends for up to ``seconds`` s, or until ``until(received)``;
    ``keep=False`` keeps only the counts (a run of hours in bounded memory)."""
    return asyncio.run(_collect(url, seconds, until, keep))


def main() -> int:
    ap = argparse.ArgumentParser(description="Count what a Foxglove WebSocket server sends.")
    ap.add_argument("url", help="e.g. ws://127.0.0.1:8765")
    ap.add_argument("--seconds", type=float, required=True, help="how long to listen")
    args = ap.parse_args()
    stopped = []
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: stopped.append(True))
    got = collect(args.url, args.seconds, until=lambda _: bool(stopped), keep=False)
    print(json.dumps(dict(got.counts)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
