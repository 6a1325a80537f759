"""A channel reaches a client that subscribes the moment it is advertised, even when the
Foxglove SDK refuses that first subscription ("Unknown channel ID"): a real server on
loopback, a client speaking the WebSocket protocol, the refusal made certain by a client that
ignores each topic's first advertisement. The SDK's own refusals (the race, likelier on a busy
machine, and met again by a channel advertised anew) are read from its status messages, so each
test knows how often each channel was refused."""

import asyncio
import json
import re
import struct
import threading
import time

import foxglove
import websockets
from foxglove import Context

from teleop.view.foxglove_sink import RECHECK_S, FoxgloveSink
from teleop.view.topics import ViewMessage

TOPICS = ("/rig0/emg", "/rig0/psi", "/rig0/glove")
STEP_NS = 10_000_000  # log time between messages


def message(topic: str, i: int) -> ViewMessage:
    data = json.dumps({"i": i}).encode()
    return ViewMessage(topic, "x", "jsonschema", b"{}", "json", data, 10**18 + i * STEP_NS)


def run(skipped: int) -> tuple[dict[str, int], dict[str, int], FoxgloveSink]:
    """Messages per topic a client got while 5 s of log time were logged by a client that
    ignores the first `skipped` advertisements of each topic, how often each topic's subscription
    was skipped by the client or refused by the server, and the sink."""
    context = Context()
    server = foxglove.start_server(name="t", host="127.0.0.1", port=0, context=context)
    sink = FoxgloveSink(context)
    connected, done = threading.Event(), threading.Event()
    got: dict[str, int] = {}
    refused: dict[str, int] = {}

    def refuse(topic: str) -> None:
        refused[topic] = refused.get(topic, 0) + 1

    async def client() -> None:
        topics: dict[int, str] = {}
        url = f"ws://127.0.0.1:{server.port}"
        async with websockets.connect(url, subprotocols=["foxglove.sdk.v1"]) as ws:
            while not done.is_set():
                try:
                    frame = await asyncio.wait_for(ws.recv(), 0.1)
                except asyncio.TimeoutError:
                    continue
                if isinstance(frame, bytes):
                    topic = topics[struct.unpack_from("<I", frame, 1)[0]]
                    got[topic] = got.get(topic, 0) + 1
                    continue
                op = json.loads(frame)
                connected.set()
                unknown = re.fullmatch(r"Unknown channel ID: (\d+)", op.get("message", ""))
                if op["op"] == "status" and unknown:
                    refuse(topics[int(unknown[1])])
                for ch in op.get("channels", []) if op["op"] == "advertise" else []:
                    topics[ch["id"]] = ch["topic"]
                    if refused.get(ch["topic"], 0) < skipped:
                        refuse(ch["topic"])  # as if answered "Unknown channel ID"
                        continue
                    subs = [{"id": ch["id"], "channelId": ch["id"]}]
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    thread = threading.Thread(target=lambda: asyncio.run(client()))
    thread.start()
    try:
        assert connected.wait(30), "the client never connected"
        for i in range(int(5 * RECHECK_S * 1e9 / STEP_NS)):
            for topic in TOPICS:
                sink.log(message(topic, i))
            time.sleep(0.002)
        time.sleep(0.5)  # the last messages on their way
    finally:
        done.set()
        thread.join(30)
        server.stop()
    return got, refused, sink


def test_a_channel_whose_first_subscription_was_refused_is_advertised_again():
    got, refused, sink = run(skipped=1)
    assert set(refused) == set(TOPICS) and sink.readvertised == refused
    assert set(got) == set(TOPICS) and min(got.values()) > 100, got


def test_a_channel_refused_again_when_advertised_again_is_advertised_once_more():
    got, refused, sink = run(skipped=2)
    assert min(refused.values()) >= 2 and sink.readvertised == refused, (refused, got)
    assert set(got) == set(TOPICS) and min(got.values()) > 100, got


def test_only_a_channel_without_a_subscriber_is_advertised_again():
    got, refused, sink = run(skipped=0)
    assert sink.readvertised == refused, (refused, got)
    assert set(got) == set(TOPICS) and min(got.values()) > 100, got
