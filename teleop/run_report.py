"""What a run of the pipeline did, from the payloads it published (over zenoh or on the
in-process bus): summary.json and a PNG timeline; the demo, the in-process pipeline and the
replay of a real recording report with it."""

from __future__ import annotations

import threading
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import zenoh

from common.codec import DecodeError, decode_any
from common.messages import EmgFrame, HandCommand, RobotState, Status, SubspacePoint

MODES = ("normal", "spread", "closing", "holding")
LIFT_SUCCESS_M = 0.05


class Capture:
    """Keeps every sample seen between start() and stop() (callbacks only append)."""

    def __init__(self) -> None:
        self.raw: list[tuple[int, str, str, bytes]] = []
        self._on = threading.Event()

    def start(self) -> None:
        self._on.set()

    def stop(self) -> None:
        self._on.clear()

    @property
    def running(self) -> bool:
        return self._on.is_set()

    def on_sample(self, s: zenoh.Sample) -> None:
        """A zenoh subscriber callback."""
        self.on_payload(str(s.key_expr), s.payload.to_bytes(), str(s.encoding))

    def on_payload(self, key: str, payload: bytes, encoding: str) -> None:
        """A :class:`~common.bus.Bus` subscriber callback."""
        if self._on.is_set():
            self.raw.append((time.time_ns(), key, encoding, payload))

    def by_type(self) -> dict[type, list[Any]]:
        out: dict[type, list[Any]] = defaultdict(list)
        for _, _, enc, payload in self.raw:
            try:
                msg = decode_any(payload, enc)
            except DecodeError:
                continue
            out[type(msg)].append(msg)
        return out


def operator_stream(frames: list[EmgFrame]) -> list[EmgFrame]:
    """The frames of the operator's stream: those of the first frame's channel count and rate
    (anything else on the key, a stray client's frames, is left out of the report), by seq."""
    if not frames:
        return []
    first = frames[0]
    same = [f for f in frames if (f.channels, f.rate_hz) == (first.channels, first.rate_hz)]
    return sorted(same, key=lambda f: f.seq)


def robot_states(states: list[RobotState]) -> list[RobotState]:
    """The states of the first state's joints (a stray client's states left out)."""
    return [s for s in states if states and s.joint_names == states[0].joint_names]


def _figures(status: Status | None, name: str) -> dict[str, float]:
    if status is None or name not in status.latency:
        return {"p50_ms": float("nan"), "p99_ms": float("nan"), "count": 0}
    f = status.latency[name]
    return {"p50_ms": round(f.p50_ms, 3), "p99_ms": round(f.p99_ms, 3), "count": f.count}


def summarise(capture: Capture, method: str) -> dict[str, Any]:
    msgs = capture.by_type()
    emg = operator_stream(msgs[EmgFrame])
    foreign = len(msgs[EmgFrame]) - len(emg)
    psi: list[SubspacePoint] = msgs[SubspacePoint]
    states = robot_states(msgs[RobotState])
    status: dict[str, Status] = {}
    for s in msgs[Status]:
        status[s.service] = s
    if not emg or not states:
        return {
            "method": method,
            "success": False,
            "error": "no EMG or no robot state captured",
            "object_lift_m": 0.0,
            "time_to_grasp_s": None,
            "frames": {},
            "latency_ms": {"source_to_applied": _figures(None, "")},
        }
    t0 = emg[0].stamp_ns
    rest = states[0].task.object_height_m if states[0].task else 0.0
    final = states[-1]
    lift = (final.task.object_height_m - rest) if final.task else 0.0

    def first(pred) -> float | None:
        for s in states:
            if s.stamp_ns >= t0 and pred(s):
                return round((s.stamp_ns - t0) / 1e9, 3)
        return None

    grasped = first(lambda s: s.task and s.task.fingers_in_contact >= 2)
    stalled = first(lambda s: sum(s.stalled) >= 2 and s.task and s.task.fingers_in_contact >= 2)
    lifted = first(lambda s: s.task and s.task.lifted)
    success = bool(final.task and final.task.lifted and lift >= LIFT_SUCCESS_M)
    bridge, decoder, mapper = (status.get(n) for n in ("robot_bridge", "decoder", "mapper"))
    return {
        "method": method,
        "success": success,
        "object_lift_m": round(lift, 4),
        "time_to_grasp_s": grasped,
        "time_to_stall_s": stalled,
        "time_to_lift_s": lifted,
        "scenario_s": round((emg[-1].stamp_ns - t0) / 1e9, 2),
        "frames": {
            "published": len(emg),
            "decoded": len(psi),
            "commands": len(msgs[HandCommand]),
            "applied": final.commands_applied,
            "foreign_emg": foreign,
        },
        "rejected": {name: s.counters.get("rejected", 0) for name, s in status.items()},
        "latency_ms": {
            "input_to_decoder": _figures(decoder, "input_to_decoder"),
            "decoder_to_mapper": _figures(mapper, "decoder_to_mapper"),
            "mapper_to_bridge": _figures(bridge, "mapper_to_bridge"),
            "source_to_applied": _figures(bridge, "source_to_applied"),
        },
        "decoder_compute_ms": _figures(decoder, "decode_compute"),
        "notes": (
            "latencies are measured by the receiving service from the sender's published_ns "
            "(source_to_applied: from the stamp of the EMG or glove frame to the command being "
            "applied in the simulation); times count from the first EMG frame of the scenario: "
            "grasp = two fingers touch the object, stall = two fingers stalled on it"
        ),
    }


def write_timeline(capture: Capture, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from services.decoder.filters import EnvelopeFilter

    msgs = capture.by_type()
    emg = operator_stream(msgs[EmgFrame])
    psi: list[SubspacePoint] = msgs[SubspacePoint]
    states = robot_states(msgs[RobotState])
    fig, axes = plt.subplots(4, 1, figsize=(11, 10), sharex=True)
    if not emg:
        fig.savefig(path)
        plt.close(fig)
        return
    t0 = emg[0].stamp_ns
    samples = np.array([row for m in emg for row in m.samples], float)
    ts = np.concatenate([(m.stamp_ns - t0) / 1e9 + np.arange(len(m.samples)) / m.rate_hz
                         for m in emg])  # fmt: skip
    env = EnvelopeFilter(emg[0].rate_hz, samples.shape[1])(samples)
    axes[0].plot(ts, env, lw=0.8)
    axes[0].set_ylabel("EMG envelope\n(int8 counts)")
    tp = (np.array([m.published_ns for m in psi]) - t0) / 1e9
    axes[1].step(tp, [MODES.index(m.mode) for m in psi], where="post", color="k")
    colours = {"spread": "tab:green", "contraction": "tab:red"}
    for gesture, colour in colours.items():
        seen = np.array([m.gesture == gesture for m in psi])
        axes[1].fill_between(
            tp,
            -0.3,
            len(MODES) - 0.7,
            where=seen,
            step="post",
            color=colour,
            alpha=0.25,
            label=f"classifier: {gesture}",
        )
    axes[1].set_yticks(range(len(MODES)), MODES)
    axes[1].set_ylabel("decoder mode")
    axes[1].legend(loc="upper left", fontsize=8)
    p = np.array([m.psi for m in psi], float).reshape(-1, 3)
    for k, name in enumerate(("alpha (spread)", "sigma (size)", "epsilon (curl)")):
        axes[2].plot(tp, p[:, k], label=name)
    axes[2].set_ylabel("psi (normalised)")
    axes[2].legend(loc="upper left", fontsize=8)
    tq = (np.array([s.stamp_ns for s in states]) - t0) / 1e9
    q = np.array([s.positions_rad for s in states])
    for k, name in enumerate(states[0].joint_names):
        axes[3].plot(tq, q[:, k], label=name)
    axes[3].set_ylabel("SDH joints (rad)")
    axes[3].legend(loc="upper left", fontsize=7, ncol=4)
    ax2 = axes[3].twinx()
    ax2.plot(
        tq, [s.task.object_height_m if s.task else np.nan for s in states], "k--", label="object"
    )
    ax2.set_ylabel("object height (m)")
    axes[3].set_xlabel("time since the first EMG frame (s)")
    method = psi[0].method if psi else "?"
    fig.suptitle(f"teleop demo: synthetic operator -> decoder ({method}) -> SDH (pybullet)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
