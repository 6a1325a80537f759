"""What a viewer shows of one rig, as Foxglove topics: our messages in, Foxglove messages out
(no zenoh, no server: `teleop view` streams them live, `teleop record` writes them into its
MCAP next to the raw traffic).

Topics (``R`` is the rig id):

* ``/R/emg``: one JSON message per EMG sample, ``ch1`` .. ``chN`` (one plottable series each);
* ``/R/psi``: alpha, sigma, epsilon, the decoder's mode (also as ``mode_index``), its
  classifier output and method;
* ``/R/hand/joint_states`` (``foxglove.JointStates``, rad) and ``/R/hand/targets`` (the
  commanded angles, JSON, rad);
* ``/tf`` (``foxglove.FrameTransforms``: world -> every link of the SDH, by forward kinematics
  of robot_bridge's URDF) and ``/R/scene`` (``foxglove.SceneUpdate``: the links' shapes in
  their frames, the table, the object and its goal);
* ``/R/latency``: per hop, ms, from the messages' own stamps (emg -> subspace -> command; the
  hosts' clocks are assumed to agree, as `teleop ps` does);
* ``/R/status/<service>``: each heartbeat's rates (Hz), counters and latency figures (ms),
  and a decoder's ``donning_confidence`` (its classifier's live confidence, staleness.py);
* ``/R/rates``: messages per second per topic as this viewer receives them;
* ``/log`` (``foxglove.Log``): task events, gesture cues, calibration prompts, decoder mode
  changes, services appearing and a decoder advising a recalibration.
"""

from __future__ import annotations

import json
from collections import OrderedDict
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from foxglove.messages import (
    FrameTransform,
    FrameTransforms,
    JointState,
    JointStates,
    Log,
    LogLevel,
    Quaternion,
    SceneUpdate,
    Timestamp,
    Vector3,
)

from common.keys import split_key
from common.messages import (
    CalibrationPrompt,
    EmgFrame,
    GestureLabel,
    GloveFrame,
    HandCommand,
    Message,
    RobotState,
    Status,
    SubspacePoint,
    TaskEvent,
)
from teleop.view.foxglove_scene import DEFAULT_WRIST_M, hand_entities, object_entity, table_entity
from teleop.view.hand import PosedHand

MODES = ("normal", "spread", "closing", "holding")
TF_PERIOD_NS = 33_000_000  # /tf and the object at most ~30 Hz: plenty for a 3D panel
SCENE_PERIOD_NS = 1_000_000_000  # the static shapes again every second, for late joiners
RATES_PERIOD_NS = 1_000_000_000
_REMEMBERED = 512  # EMG frames remembered for the emg -> subspace hop


@dataclass(frozen=True)
class ViewMessage:
    """One message for a Foxglove sink: schema (name, encoding, bytes) and payload."""

    topic: str
    schema_name: str
    schema_encoding: str  # "protobuf" or "jsonschema"
    schema_data: bytes
    message_encoding: str  # "protobuf" or "json"
    data: bytes
    log_time_ns: int


def _number_object(title: str, names: list[str], extra: dict[str, Any] | None = None) -> bytes:
    props = {n: {"type": "number"} for n in names}
    props.update(extra or {})
    return json.dumps({"title": title, "type": "object", "properties": props}).encode()


_PSI_SCHEMA = _number_object(
    "teleop.Psi",
    ["alpha", "sigma", "epsilon", "mode_index", "source_seq"],
    {"mode": {"type": "string"}, "gesture": {"type": "string"}, "method": {"type": "string"}},
)
_OPEN_OBJECT = json.dumps({"type": "object", "additionalProperties": {"type": "number"}}).encode()


@lru_cache(maxsize=8)
def _emg_schema(channels: int) -> tuple[list[str], bytes]:
    """The field names ``ch1``.. and the JSON schema of one EMG sample of ``channels``."""
    names = [f"ch{c + 1}" for c in range(channels)]
    return names, _number_object("teleop.EmgSample", names)


def sample_times_ns(msg: EmgFrame, received_ns: int) -> list[int]:
    """When each sample of a frame received at ``received_ns`` was taken, on the receiver's
    clock: the last at arrival, the others 1/rate apart before it (ns)."""
    period_ns, n = 1e9 / msg.rate_hz, len(msg.samples)
    return [received_ns - round((n - 1 - i) * period_ns) for i in range(n)]


def _stamp(ns: int) -> Timestamp:
    return Timestamp(ns // 1_000_000_000, ns % 1_000_000_000)


def _proto(topic: str, msg: Any, log_time_ns: int) -> ViewMessage:
    schema = type(msg).get_schema()
    return ViewMessage(
        topic, schema.name, schema.encoding, schema.data, "protobuf", msg.encode(), log_time_ns
    )


def _json(topic: str, name: str, schema: bytes, body: dict, log_time_ns: int) -> ViewMessage:
    return ViewMessage(
        topic, name, "jsonschema", schema, "json", json.dumps(body).encode(), log_time_ns
    )


class RigView:
    """Turns one rig's messages (decoded, with the time they arrived, ns) into
    :class:`ViewMessage` lists. ``tick(now_ns)`` emits what is due by time (rates)."""

    def __init__(self, rig: str, hand: PosedHand | None = None) -> None:
        self.rig = rig
        self.hand = hand or PosedHand()
        self.wrist_m = DEFAULT_WRIST_M
        self._emg_published: OrderedDict[int, int] = OrderedDict()
        self._mode: str | None = None
        self._services: set[str] = set()
        self._advice: dict[str, str | None] = {}  # a decoder's recalibration advice, logged once
        self._last_tf_ns = self._last_scene_ns = -(2**62)
        self._counts: dict[str, int] = {}
        self._rates_since_ns: int | None = None
        self._joints: dict[str, float] = {}
        self._handlers = {
            EmgFrame: self._emg,
            GloveFrame: self._glove,
            SubspacePoint: self._psi,
            HandCommand: self._command,
            RobotState: self._state,
            Status: self._status,
            TaskEvent: self._task_event,
            GestureLabel: self._gesture,
            CalibrationPrompt: self._calibration,
        }

    def topic(self, tail: str) -> str:
        return f"/{self.rig}/{tail}"

    def frame(self, link: str) -> str:
        """A link's frame id: ``<rig>/<link>`` (rigs share the ``world`` frame)."""
        return f"{self.rig}/{link}"

    def add(self, topic: str, msg: Message, received_ns: int) -> list[ViewMessage]:
        """``topic`` is the key's last part(s) after the rig: ``emg``, ``status/decoder``..."""
        kind = topic.split("/", 1)[0]
        self._counts[topic] = self._counts.get(topic, 0) + 1
        if self._rates_since_ns is None:
            self._rates_since_ns = received_ns
        handler = self._handlers.get(type(msg))
        if handler is None or (kind == "status") != isinstance(msg, Status):
            return []
        return handler(msg, received_ns)

    def tick(self, now_ns: int) -> list[ViewMessage]:
        if self._rates_since_ns is None:
            return []
        span_ns = now_ns - self._rates_since_ns
        if span_ns < RATES_PERIOD_NS:
            return []
        rates = {k: round(n * 1e9 / span_ns, 2) for k, n in sorted(self._counts.items())}
        self._counts = {k: 0 for k in self._counts}
        self._rates_since_ns = now_ns
        return [_json(self.topic("rates"), "teleop.Rates", _OPEN_OBJECT, rates, now_ns)]

    def _log(self, level: LogLevel, text: str, name: str, t_ns: int) -> ViewMessage:
        return _proto(
            "/log",
            Log(timestamp=_stamp(t_ns), level=level, message=text, name=f"{self.rig}/{name}"),
            t_ns,
        )

    def _emg(self, msg: EmgFrame, t_ns: int) -> list[ViewMessage]:
        self._emg_published[msg.seq] = msg.published_ns
        while len(self._emg_published) > _REMEMBERED:
            self._emg_published.popitem(last=False)
        names, schema = _emg_schema(msg.channels)
        return [
            _json(
                self.topic("emg"),
                "teleop.EmgSample",
                schema,
                dict(zip(names, row, strict=True)),
                t,
            )
            for t, row in zip(sample_times_ns(msg, t_ns), msg.samples, strict=True)
        ]

    def _glove(self, msg: GloveFrame, t_ns: int) -> list[ViewMessage]:
        body = {f"joint{i + 1}": a for i, a in enumerate(msg.angles_rad)}
        return [_json(self.topic("glove"), "teleop.GloveAngles", _OPEN_OBJECT, body, t_ns)]

    def _psi(self, msg: SubspacePoint, t_ns: int) -> list[ViewMessage]:
        alpha, sigma, epsilon = msg.psi
        out = [
            _json(
                self.topic("psi"),
                "teleop.Psi",
                _PSI_SCHEMA,
                {
                    "alpha": alpha,
                    "sigma": sigma,
                    "epsilon": epsilon,
                    "mode": msg.mode,
                    "mode_index": MODES.index(msg.mode),
                    "gesture": msg.gesture,
                    "method": msg.method,
                    "source_seq": msg.source_seq,
                },
                t_ns,
            )
        ]
        emg_ns = self._emg_published.get(msg.source_seq)
        if emg_ns is not None:
            hop = {"emg_to_subspace_ms": (msg.published_ns - emg_ns) / 1e6}
            out.append(_json(self.topic("latency"), "teleop.Latency", _OPEN_OBJECT, hop, t_ns))
        if msg.mode != self._mode:
            if self._mode is not None:
                text = f"decoder mode {self._mode} -> {msg.mode} (gesture {msg.gesture})"
                out.append(self._log(LogLevel.Info, text, "decoder", t_ns))
            self._mode = msg.mode
        return out

    def _command(self, msg: HandCommand, t_ns: int) -> list[ViewMessage]:
        hop = {"subspace_to_command_ms": (msg.published_ns - msg.subspace_published_ns) / 1e6}
        targets = dict(zip(msg.joint_names, msg.positions_rad, strict=True))
        return [
            _json(self.topic("latency"), "teleop.Latency", _OPEN_OBJECT, hop, t_ns),
            _json(self.topic("hand/targets"), "teleop.JointTargets", _OPEN_OBJECT, targets, t_ns),
        ]

    def _state(self, msg: RobotState, t_ns: int) -> list[ViewMessage]:
        stamp = _stamp(t_ns)
        self._joints = dict(zip(msg.joint_names, msg.positions_rad, strict=True))
        joints = [
            JointState(name=n, position=p, velocity=v, effort=e)
            for n, p, v, e in zip(
                msg.joint_names,
                msg.positions_rad,
                msg.velocities_rad_s,
                msg.efforts_nm,
                strict=True,  # RobotState checks the lengths
            )
        ]
        out = [
            _proto(
                self.topic("hand/joint_states"), JointStates(timestamp=stamp, joints=joints), t_ns
            )
        ]
        task = msg.task
        if task is not None and task.wrist_position_m is not None:
            self.wrist_m = tuple(task.wrist_position_m)
        if t_ns - self._last_tf_ns >= TF_PERIOD_NS:
            self._last_tf_ns = t_ns
            poses = self.hand.link_poses(self._joints, self.wrist_m)
            transforms = [
                FrameTransform(
                    timestamp=stamp,
                    parent_frame_id=PosedHand.BASE,
                    child_frame_id=self.frame(link),
                    translation=Vector3(x=pos[0], y=pos[1], z=pos[2]),
                    rotation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3]),
                )
                for link, (pos, q) in poses.items()
                if link != PosedHand.BASE
            ]
            out.append(_proto("/tf", FrameTransforms(transforms=transforms), t_ns))
            out.append(_proto(self.topic("scene"), self._scene(msg, t_ns), t_ns))
        return out

    def _scene(self, msg: RobotState, t_ns: int) -> SceneUpdate:
        stamp = _stamp(t_ns)
        entities = []
        if t_ns - self._last_scene_ns >= SCENE_PERIOD_NS:
            self._last_scene_ns = t_ns
            entities += hand_entities(self.hand.visuals, self.frame, stamp)
            entities.append(table_entity(stamp))
        if msg.task is not None:
            entities.append(object_entity(msg.task, stamp))
        return SceneUpdate(entities=entities)

    def _status(self, msg: Status, t_ns: int) -> list[ViewMessage]:
        body: dict[str, float] = {f"{k}_hz": v for k, v in msg.rates_hz.items()}
        body.update({k: float(v) for k, v in msg.counters.items()})
        for name, fig in msg.latency.items():
            body[f"{name}_p50_ms"] = fig.p50_ms
            body[f"{name}_p99_ms"] = fig.p99_ms
        if "donning_confidence" in msg.info:
            body["donning_confidence"] = float(msg.info["donning_confidence"])
        out = [
            _json(
                self.topic(f"status/{msg.service}"),
                "teleop.ServiceStatus",
                _OPEN_OBJECT,
                body,
                t_ns,
            )
        ]
        who = f"{msg.service} {msg.instance}"
        advice = msg.info.get("recalibrate")
        if advice and self._advice.get(who) != advice.split(" (")[0]:
            out.append(self._log(LogLevel.Warning, f"{who}: {advice}", msg.service, t_ns))
        self._advice[who] = advice.split(" (")[0] if advice else None
        if who not in self._services:
            self._services.add(who)
            text = f"{who} up on {msg.host} (pid {msg.pid}, {msg.uptime_s:.1f} s)"
            out.append(self._log(LogLevel.Info, text, msg.service, t_ns))
        return out

    def _task_event(self, msg: TaskEvent, t_ns: int) -> list[ViewMessage]:
        level = LogLevel.Warning if msg.kind in ("dropped", "knocked_over", "timeout") else None
        text = f"trial {msg.trial} ({msg.object}): {msg.kind} at {msg.t_s:.1f} s, try {msg.tries}"
        return [self._log(level or LogLevel.Info, text, "task", t_ns)]

    def _gesture(self, msg: GestureLabel, t_ns: int) -> list[ViewMessage]:
        return [self._log(LogLevel.Info, f"gesture {msg.label}: {msg.phase}", "gesture", t_ns)]

    def _calibration(self, msg: CalibrationPrompt, t_ns: int) -> list[ViewMessage]:
        text = f"pose {msg.index + 1}/{msg.total} {msg.pose} ({msg.phase}): {msg.instruction}"
        return [self._log(LogLevel.Info, text, "calibration", t_ns)]


class TrafficView:
    """:class:`RigView` s of every rig seen, by key: ``add(key, msg, received_ns)``."""

    def __init__(self) -> None:
        self.rigs: dict[str, RigView] = {}

    def add(self, key: str, msg: Message, received_ns: int) -> list[ViewMessage]:
        where = split_key(key)
        if where is None:
            return []
        rig, tail = where
        if rig not in self.rigs:
            self.rigs[rig] = RigView(rig)
        return self.rigs[rig].add(tail, msg, received_ns)

    def tick(self, now_ns: int) -> list[ViewMessage]:
        return [m for view in self.rigs.values() for m in view.tick(now_ns)]

    def close(self) -> None:
        for view in self.rigs.values():
            view.hand.close()
