"""The decoder's nodes, on any :class:`~common.runtime.ServiceRuntime` (zenoh or in-memory):
each EMG (or glove) frame checked once against the stream the method declares (channels, rate,
units, glove layout), handed to the method's stepper, and one psi published per frame; Method 1
also listens to the robot's state for finger stalls. :func:`attach` builds the node a method
needs: the service's main, the in-process pipeline and the study all wire a decoder with it.
"""

from __future__ import annotations

import logging
import time
from datetime import datetime, timezone
from typing import TYPE_CHECKING

import numpy as np

from common.inbound import KEEP_ALL
from common.messages import EmgFrame, GloveFrame, RobotState, SubspacePoint
from common.runtime import Rejected, ServiceRuntime
from services.decoder.state_at_frame import StateAtFrame

if TYPE_CHECKING:  # the methods import scipy and scikit-learn: seconds that --help needs not
    from services.decoder.methods.base import Decoded, DecoderMethod, StreamSpec

ROBOT_STATES = ("newest", "at-frame")  # which robot state's stall flags a frame is decoded with
# at-frame: 2 x 20 ms state period + 10 ms frame - 15 ms latency + 1 ms (teleop/study/experiment.py)
DEFAULT_STATE_DELAY_S = 0.036
# at-frame: the longest a frame waits for its robot state, s; as long as a lockstep bridge
# waits for a command before it steps on (--stall-timeout): a bridge busy saving a picture, or
# on a loaded machine, has not stopped
STATE_WAIT_S = 5.0

log = logging.getLogger("decoder")


INPUT_SILENCE_S = 1.0  # frames stopped for this long after flowing: info.problem says so
DONNING_REPORT_S = 1.0  # how often the band's fit to the model goes into the status


def psi_message(
    decoded: Decoded,
    seq: int,
    method: str,
    source_seq: int,
    source_stamp_ns: int,
    published_ns: int,
) -> SubspacePoint:
    """The psi message of a stepper's decoded output (psi, mode, gesture, and a method's own
    robot joints, rad) for the frame ``source_seq`` stamped ``source_stamp_ns``."""
    return SubspacePoint(
        seq=seq,
        psi=np.asarray(decoded.psi, float).tolist(),
        mode=decoded.mode,
        gesture=decoded.gesture,
        method=method,
        source_seq=source_seq,
        source_stamp_ns=source_stamp_ns,
        published_ns=published_ns,
        robot_hand=decoded.robot_hand,
        joints_rad=None if decoded.joints_rad is None else decoded.joints_rad.tolist(),
    )


class Output:
    """Publishes psi with the provenance of the frame it came from; notices when the input
    stops (a source's link cut, a source gone) and says so in the status."""

    def __init__(self, rt: ServiceRuntime, method: str, what: str):
        self.rt, self.method, self.what = rt, method, what
        self.pub = rt.publisher(rt.keys.subspace, SubspacePoint)
        self.seq = 0
        self.hop = rt.recorder("input_to_decoder")
        self.compute = rt.recorder("decode_compute")
        self.last_input_seq: int | None = None
        self.last_input_s: float | None = None
        self.silent = False
        rt.every(INPUT_SILENCE_S / 4, self.check_input)

    def received(self, seq: int, published_ns: int) -> None:
        self.hop.add_ns(self.rt.clock.time_ns() - published_ns)
        if self.last_input_seq is not None and seq != self.last_input_seq + 1:
            self.rt.counters["gaps"] += 1
        self.last_input_seq = seq
        self.last_input_s = self.rt.clock.monotonic()
        if self.silent:
            self.silent = False
            self.rt.info.pop("problem", None)
            log.info("%s frames flow again", self.what)

    def check_input(self) -> None:
        if self.last_input_s is None:
            return
        silent_s = self.rt.clock.monotonic() - self.last_input_s
        if silent_s < INPUT_SILENCE_S:
            return
        if not self.silent:
            self.silent = True
            self.rt.counters["input_stalls"] += 1
            log.warning("no %s frames for %.1f s", self.what, silent_s)
        self.rt.info["problem"] = f"no {self.what} frames for {silent_s:.0f} s"

    def put(self, decoded, source_seq: int, source_stamp_ns: int, started_s: float) -> None:
        self.compute.add_ms((time.perf_counter() - started_s) * 1e3)
        # published_ns: stamped by the publisher as it goes out
        self.pub.put(psi_message(decoded, self.seq, self.method, source_seq, source_stamp_ns, 0))
        self.seq += 1
        self.rt.info["mode"] = decoded.mode


class EmgNode:
    """Checks each EMG frame against the method's stream, steps the method's decoder with it
    (and the robot's stall flags), publishes psi. ``robot_state``: ``newest`` steps each frame
    with the stall flags of the newest robot state received (live use); ``at-frame`` with those
    of the newest state stamped at least ``state_delay_s`` before the frame, holding the frame
    until that state is known (services/decoder/state_at_frame.py): a lockstep study then
    decodes the same on every run. A method that reads no stall flags decodes every frame at
    once either way. A model that keeps its session reports the band's fit every
    ``DONNING_REPORT_S`` (:meth:`report_donning`)."""

    def __init__(
        self,
        rt: ServiceRuntime,
        method: DecoderMethod,
        stepper,
        stall_fingers: int,
        robot_state: str = "newest",
        state_delay_s: float = DEFAULT_STATE_DELAY_S,
    ):
        if robot_state not in ROBOT_STATES:
            choices = ", ".join(ROBOT_STATES)
            raise ValueError(f"robot_state {robot_state!r}: choose one of {choices}")
        self.rt, self.stepper, self.stall_fingers = rt, stepper, stall_fingers
        self.stream: StreamSpec | None = method.stream()
        self.out = Output(rt, method.name, "EMG")
        self.stalled = False
        self.at_frame: StateAtFrame[tuple[EmgFrame, np.ndarray]] | None = None
        if self.stream is not None:
            rt.info["channels"] = self.stream.channels
            if self.stream.rate_hz is not None:
                rt.info["rate_hz"] = self.stream.rate_hz
            if self.stream.units is not None:
                rt.info["units"] = self.stream.units
            if self.stream.signal is not None:
                rt.info["signal"] = self.stream.signal
        self.calibrated_at = getattr(method, "calibrated_at", lambda: None)()
        if getattr(stepper, "staleness", None) is not None:
            rt.info["band_rotation_electrodes"] = stepper.rotation
            rt.every(DONNING_REPORT_S, self.report_donning)
        rt.subscribe(rt.keys.emg, EmgFrame, self.on_emg)
        keep = None
        if robot_state == "at-frame" and method.reads_stalls:
            self.at_frame = StateAtFrame(state_delay_s, STATE_WAIT_S)
            rt.info["robot_state"] = f"at-frame, {state_delay_s * 1e3:g} ms before"
            rt.counters.update(state_waits_cut=0, state_clock_restarts=0)
            rt.every(STATE_WAIT_S / 5, self.decode_ready)
            keep = KEEP_ALL  # every state's stamp counts for the match
        rt.subscribe(rt.keys.state, RobotState, self.on_state, keep=keep)

    def report_donning(self) -> None:
        """The staleness monitor's verdict in the status: ``donning`` always, ``recalibrate``
        (shown by teleop ps) while a recalibration is advised; beside it the electrodes' live
        levels against the session's (``input_levels``) and the hours since the model last met
        its band (``calibrated_h_ago``: trained or updated)."""
        status = self.stepper.staleness.status()
        self.rt.info["donning"] = status.describe()
        self.rt.info["donning_confidence"] = round(status.confidence, 3)
        gains = np.exp(self.stepper.levels.change)
        self.rt.info["input_levels"] = f"x{gains.min():.2f}..x{gains.max():.2f} of its session's"
        if self.calibrated_at is not None:
            age_s = (datetime.now(timezone.utc) - self.calibrated_at).total_seconds()
            self.rt.info["calibrated_h_ago"] = round(age_s / 3600, 1)
        if status.state == "advised":
            if "recalibrate" not in self.rt.info:
                log.warning("%s", status.describe())
            self.rt.info["recalibrate"] = status.describe()
        elif self.rt.info.pop("recalibrate", None):
            log.info("the band fits the model again: %s", status.describe())

    def on_state(self, msg: RobotState) -> None:
        stalled = sum(msg.stalled) >= self.stall_fingers
        if self.at_frame is None:
            self.stalled = stalled
            return
        self.at_frame.add_state(msg.stamp_ns, stalled)
        self.rt.counters["state_clock_restarts"] = self.at_frame.restarts
        self.decode_ready()

    def on_emg(self, msg: EmgFrame) -> None:
        self.out.received(msg.seq, msg.published_ns)
        wrong = self.misfit(msg)
        if wrong:
            self.rt.info["problem"] = f"refusing EMG frames: {wrong}"
            raise Rejected(wrong)
        self.rt.info.pop("problem", None)
        samples = np.asarray(msg.samples, float)
        if samples.ndim != 2 or samples.shape[1] != msg.channels or len(samples) == 0:
            raise Rejected(f"frame samples have shape {samples.shape}, not (k, {msg.channels})")
        if self.at_frame is None:
            self.decode(msg, samples, self.stalled)
            return
        self.at_frame.add_frame((msg, samples), msg.stamp_ns, self.rt.clock.monotonic())
        self.decode_ready()

    def decode_ready(self) -> None:
        """at-frame: decode every waiting frame whose robot state is known by now."""
        assert self.at_frame is not None
        for (msg, samples), stalled, cut in self.at_frame.ready(self.rt.clock.monotonic()):
            if cut:
                n = self.rt.counters["state_waits_cut"] = self.at_frame.cut
                if n <= 3 or n % 1000 == 0:
                    log.warning(
                        "frame %d waited %g s for a robot state stamped %g ms before it: decoded "
                        "with the newest (%d so far; is the bridge running, and --state-delay "
                        "at least its state period + the frame period - its --latency?)",
                        msg.seq, STATE_WAIT_S, self.at_frame.delay_ns / 1e6, n,
                    )  # fmt: skip
            self.decode(msg, samples, stalled)
        self.rt.info["frames_waiting"] = self.at_frame.waiting

    def decode(self, msg: EmgFrame, samples: np.ndarray, stalled: bool) -> None:
        t = time.perf_counter()
        self.out.put(self.stepper.step(samples, stalled), msg.seq, msg.stamp_ns, t)

    def misfit(self, msg: EmgFrame) -> str:
        """Why the model cannot decode this frame's stream ("" when it can)."""
        return stream_misfit(self.stream, msg)


def stream_misfit(s: StreamSpec | None, msg: EmgFrame) -> str:
    """Why a model of stream ``s`` (None: any) cannot decode this frame ("" when it can)."""
    if s is None:
        return ""
    if msg.channels != s.channels:
        return f"frame has {msg.channels} channels, the model {s.channels}"
    if s.rate_hz is not None and abs(msg.rate_hz - s.rate_hz) > 1e-6:
        return f"frame at {msg.rate_hz} Hz, the model was trained at {s.rate_hz} Hz"
    if s.units is not None and msg.units != s.units:
        return f"frame in {msg.units}, the model was trained on EMG in {s.units}"
    if s.signal is not None and msg.signal != s.signal:
        return f"frame of {msg.signal} EMG, the model was trained on {s.signal} EMG"
    return ""


class GloveNode:
    """Checks each glove frame's layout and size, steps the glove method, publishes psi."""

    def __init__(self, rt: ServiceRuntime, method: DecoderMethod, stepper):
        self.rt, self.stepper = rt, stepper
        self.layout: str = method.layout  # type: ignore[attr-defined]
        self.stream = method.stream()
        self.out = Output(rt, method.name, "glove")
        rt.subscribe(rt.keys.glove, GloveFrame, self.on_glove)

    def on_glove(self, msg: GloveFrame) -> None:
        self.out.received(msg.seq, msg.published_ns)
        if msg.layout != self.layout:
            raise Rejected(f"glove layout {msg.layout!r}, this decoder reads {self.layout!r}")
        if self.stream is not None and len(msg.angles_rad) != self.stream.channels:
            raise Rejected(
                f"glove reading has {len(msg.angles_rad)} angles, {self.layout} has "
                f"{self.stream.channels}"
            )
        t = time.perf_counter()
        self.out.put(self.stepper.step(msg.angles_rad, False), msg.seq, msg.stamp_ns, t)


def attach(
    rt: ServiceRuntime,
    method: DecoderMethod,
    stepper,
    stall_fingers: int = 2,
    robot_state: str = "newest",
    state_delay_s: float = DEFAULT_STATE_DELAY_S,
):
    """The node that feeds ``method``'s stream to ``stepper`` on ``rt`` (``robot_state``,
    ``state_delay_s``: see :class:`EmgNode`)."""
    if method.input == "glove":
        return GloveNode(rt, method, stepper)
    return EmgNode(rt, method, stepper, stall_fingers, robot_state, state_delay_s)
