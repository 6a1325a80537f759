"""`teleop view` and `teleop record` while `teleop demo` runs: a headless Foxglove WebSocket client
receives the hand's joint states and link transforms, every EMG channel and psi at their rates;
the recording has the same topics in Foxglove's schemas beside the traffic."""

import signal
import subprocess
import threading
from collections import Counter

import matplotlib.pyplot as plt
import numpy as np
import pytest
from mcap.reader import make_reader

from common.mcap_log import read_mcap
from fakes.foxglove_client import collect
from services.robot_bridge.sim.sdh_hand import SDH
from tests.conftest import free_port, teleop, wait_for

# one at a time with test_pipeline's demo (see there)
pytestmark = [pytest.mark.realtime, pytest.mark.slow, pytest.mark.xdist_group("full_demo")]


def _lines(proc: subprocess.Popen) -> list[str]:
    out: list[str] = []
    threading.Thread(target=lambda: out.extend(proc.stdout), daemon=True).start()
    return out


def rate_hz(stamped: list[tuple[int, dict]]) -> float:
    """Messages per second over their log times (the middle 80 %: start-up and the end cut)."""
    times = sorted(t for t, _ in stamped)
    lo, hi = times[len(times) // 10], times[-len(times) // 10 - 1]
    n = len(times) - 2 * (len(times) // 10) - 1
    return n * 1e9 / (hi - lo)


def _stop(*procs: subprocess.Popen) -> None:
    for proc in procs:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
    for proc in procs:
        try:
            proc.wait(30)
        except subprocess.TimeoutExpired:
            proc.kill()


def test_a_foxglove_client_sees_the_hand_emg_and_psi_at_their_rates(tmp_path):
    port, ws_port = free_port(), free_port()
    view = subprocess.Popen(
        teleop("view", "--connect", f"tcp/127.0.0.1:{port}", "--connect-timeout", "120",
               "--port", str(ws_port), "--snapshot", str(tmp_path / "view.png")),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )  # fmt: skip
    recording = tmp_path / "session.mcap"
    recorder = subprocess.Popen(
        teleop("record", str(recording), "--connect", f"tcp/127.0.0.1:{port}",
               "--connect-timeout", "120"),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )  # fmt: skip
    view_lines, record_lines = _lines(view), _lines(recorder)
    demo = None
    try:
        wait_for(lambda: any("serving at" in s for s in view_lines), 60, lambda: view_lines)
        result = {}
        # the client is connected before the demo starts, and reads until the demo has ended
        client = threading.Thread(
            target=lambda: result.update(
                got=collect(f"ws://127.0.0.1:{ws_port}", 240, until=lambda _: demo_done.is_set())
            )
        )
        demo_done = threading.Event()
        client.start()
        demo = subprocess.Popen(
            teleop("demo", "--method", "glove", "--out", str(tmp_path), "--port", str(port)),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        demo_lines = _lines(demo)
        demo.wait(240)
        demo_done.set()
        client.join(60)
    finally:
        _stop(*(p for p in (view, recorder, demo) if p is not None))
    print("view:", *view_lines, "demo:", *demo_lines, sep="\n")  # shown if a check fails
    assert any(s.startswith(("SUCCESS", "FAILURE")) for s in demo_lines), demo_lines
    wait_for(lambda: any("view stopped" in s for s in view_lines), 30, lambda: view_lines)
    print("client:", result["got"].other_ops, sorted(result["got"].schemas), sep="\n")
    check_what_arrived(result["got"], view_lines)
    check_the_snapshot(tmp_path / "view.png")
    assert recorder.returncode == 0, record_lines
    check_the_recording(recording)


def check_the_snapshot(path) -> None:
    """The still `--snapshot` draws on exit: the rendered hand on the left, traces on the right."""
    image = plt.imread(path)
    assert image.shape[:2] == (700, 1400)
    hand, traces = image[100:650, 50:500, :3], image[100:650, 600:1350, :3]
    for part in (hand, traces):
        assert part.std() > 0.05  # drawn, not blank
    table = np.array([0.6, 0.45, 0.3])  # the table's colour in the rendered scene
    assert (np.abs(hand - table).max(axis=2) < 0.1).mean() > 0.05


def check_the_recording(path) -> None:
    """The file opens with the mcap reader: Foxglove's schemas on the view's topics, as many
    of them as the traffic it was made from, which a replay gets back alone."""
    counts, schemas = Counter(), {}
    with path.open("rb") as fh:
        for schema, channel, _ in make_reader(fh).iter_messages():
            counts[channel.topic] += 1
            schemas[channel.topic] = (schema.name, schema.encoding, channel.message_encoding)
    assert schemas["/rig0/hand/joint_states"] == ("foxglove.JointStates", "protobuf", "protobuf")
    assert schemas["/tf"] == ("foxglove.FrameTransforms", "protobuf", "protobuf")
    assert schemas["/rig0/scene"][0] == "foxglove.SceneUpdate"
    assert schemas["/rig0/emg"] == ("teleop.EmgSample", "jsonschema", "json")
    assert schemas["/rig0/psi"] == ("teleop.Psi", "jsonschema", "json")
    assert schemas["teleop/rig0/emg"][1:] == ("jsonschema", "json")
    frames = [m.message for m in read_mcap(path) if m.key == "teleop/rig0/emg"]
    assert counts["/rig0/emg"] == sum(len(f.samples) for f in frames) > 600
    assert counts["/rig0/psi"] == counts["teleop/rig0/subspace"] > 150
    assert counts["/rig0/hand/joint_states"] == counts["teleop/rig0/state"] > 150
    assert counts["/rig0/hand/targets"] == counts["teleop/rig0/command"]
    assert 0 < counts["/tf"] <= counts["teleop/rig0/state"]
    assert counts["/log"] >= 4  # each service coming up, at least
    assert {m.key for m in read_mcap(path)} == {t for t in counts if not t.startswith("/")}


def check_what_arrived(got, view_lines: list[str]) -> None:
    emg, psi, joints = "/rig0/emg", "/rig0/psi", "/rig0/hand/joint_states"
    counts = {t: len(v) for t, v in got.messages.items()}
    # the demo's grasp: ~6 s of operator at 200 EMG samples/s, psi and state at 50 Hz
    assert len(got.messages[emg]) > 600 and len(got.messages[psi]) > 150, (counts, view_lines)
    assert got.schemas[joints] == "foxglove.JointStates"
    assert got.schemas["/tf"] == "foxglove.FrameTransforms"
    assert got.schemas["/rig0/scene"] == "foxglove.SceneUpdate"

    # the synthetic Myo: 200 samples/s on 8 channels; the glove decoder's psi and the bridge's
    # state at 50 Hz (half of each is allowed for a loaded machine)
    assert rate_hz(got.messages[emg]) > 100
    assert rate_hz(got.messages[psi]) > 25
    assert rate_hz(got.messages[joints]) > 25
    assert all(set(m) == {f"ch{c}" for c in range(1, 9)} for _, m in got.messages[emg])
    assert len({m["ch3"] for _, m in got.messages[emg]}) > 10  # a signal, not a constant
    modes = {m["mode"] for _, m in got.messages[psi]}
    assert modes <= {"normal", "spread", "closing", "holding"}
    sigma = [m["sigma"] for _, m in got.messages[psi]]
    assert max(sigma) - min(sigma) > 0.2, "psi never moved"  # normalised: ~1 per axis

    names = [j["name"] for j in got.messages[joints][-1][1]["joints"]]
    assert names == list(SDH.joint_names)
    closing = [s[1]["joints"][1].get("position", 0.0) for s in got.messages[joints]]
    assert max(closing) - min(closing) > 0.1, "the hand never moved"
    frames = {t["child_frame_id"] for _, m in got.messages["/tf"] for t in m["transforms"]}
    assert {"rig0/palm", "rig0/f1_distal", "rig0/thumb_distal"} <= frames
    hand = {e["id"] for _, m in got.messages["/rig0/scene"] for e in m.get("entities", [])}
    assert {"hand/palm", "hand/f1_distal", "table", "object"} <= hand
    for service in ("emg_source", "decoder", "mapper", "robot_bridge"):
        beats = got.messages[f"/rig0/status/{service}"]
        assert beats and any(k.endswith("_hz") for k in beats[-1][1]), (service, counts, view_lines)
    hops = {k for _, m in got.messages["/rig0/latency"] for k in m}
    assert hops == {"emg_to_subspace_ms", "subspace_to_command_ms"}
    assert all(v >= 0 for _, m in got.messages["/rig0/latency"] for v in m.values())
    rates = [m for _, m in got.messages["/rig0/rates"]]
    assert max(r.get("emg", 0) for r in rates) > 50, rates  # frames/s as the view receives them
    assert max(r.get("state", 0) for r in rates) > 10, rates
