"""A fake Schunk SDH2 at the byte level of its protocol (the real hand cannot exist here): the
firmware's ASCII and binary commands, pose-mode motion at the velocity limits, fingers blocked by
a simulated object, and faults on demand. Pure: bytes in, bytes out; time from a clock.
:mod:`fakes.sdh2_server` serves it over a pty and over TCP."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from services.robot_bridge.sdh2.protocol import (
    N_AXES,
    AxisState,
    BinaryFrame,
    Code,
    Garbage,
    Line,
    StreamParser,
    encode_response,
    format_values,
)

VERSION = "0.0.3.3"
MIN_DEG = (0.0, -90.0, -90.0, -90.0, -90.0, -90.0, -90.0)
MAX_DEG = (90.0,) * N_AXES
VLIM_DEG_S = (81.0, 140.0, 120.0, 140.0, 120.0, 140.0, 120.0)
ALIM_DEG_S2 = (5000.0,) * N_AXES


class FakeFirmware:
    """The hand's firmware. ``obstacle_deg``: axis -> the angle where a simulated object stops
    it on its way from 0 (the open hand) past that angle: a finger closing onto the object
    blocks there (state 4/5, like a motor at its current limit). ``crc``: frames carry CRC16
    (RS232) or not (TCP)."""

    def __init__(
        self,
        *,
        crc: bool,
        obstacle_deg: dict[int, float] | None = None,
        version: str = VERSION,
        min_deg: tuple[float, ...] = MIN_DEG,
        max_deg: tuple[float, ...] = MAX_DEG,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.crc, self.version, self.clock = crc, version, clock
        self.min_deg, self.max_deg = list(min_deg), list(max_deg)
        self.obstacle_deg = dict(obstacle_deg or {})
        self.parser = StreamParser(crc=crc, requests=True)
        self.position = [0.0] * N_AXES
        self.velocity = [0.0] * N_AXES
        self.target = [0.0] * N_AXES  # set by p, reached after m
        self.goal = [0.0] * N_AXES  # what the axes move to now
        self.v_deg_s = [40.0] * N_AXES
        self.ilim_a = [0.5] * N_AXES
        self.powered = [0.0] * N_AXES
        self.controller = 0
        self.blocked = [False] * N_AXES
        self.last_s = clock()
        self.lock = threading.Lock()
        self.log: list[str] = []  # every command received, ASCII as text, binary as P, POS...
        self.stops_s: list[float] = []  # when each "stop" came (time.monotonic s)
        self.corrupt_next = 0  # flip a byte in the next n replies
        self.mute_next = 0  # drop the next n replies
        self.garbage_before_next = b""  # sent before the next reply

    # -- motion ------------------------------------------------------------------------------

    def advance(self) -> None:
        now = self.clock()
        dt, self.last_s = now - self.last_s, now
        for i in range(N_AXES):
            before = self.position[i]
            if not self.powered[i]:
                self.velocity[i] = 0.0
                continue
            goal = self.goal[i]
            obstacle = self.obstacle_deg.get(i)
            if obstacle is not None and abs(goal) > abs(obstacle) and goal * obstacle > 0:
                goal = obstacle  # the object is in the way
            step = min(abs(self.v_deg_s[i]), VLIM_DEG_S[i]) * dt
            delta = max(-step, min(step, goal - before))
            self.position[i] = before + delta
            self.velocity[i] = delta / dt if dt > 0 else 0.0
            self.blocked[i] = goal != self.goal[i] and abs(self.position[i] - goal) < 1e-6

    def state(self) -> list[float]:
        out = []
        for i in range(N_AXES):
            if not self.powered[i]:
                out.append(float(AxisState.DISABLED))
            elif self.blocked[i]:
                closing = self.goal[i] < self.position[i]
                out.append(float(AxisState.CCW_BLOCKED if closing else AxisState.CW_BLOCKED))
            elif abs(self.goal[i] - self.position[i]) > 1e-6:
                out.append(float(AxisState.POSITIONING))
            else:
                out.append(float(AxisState.IDLE))
        return out

    # -- bytes -------------------------------------------------------------------------------

    def handle(self, data: bytes) -> bytes:
        """Bytes from the driver in, the firmware's replies out."""
        with self.lock:
            out = bytearray()
            for event in self.parser.feed(data):
                self.advance()
                reply = self._reply(event)
                if reply is None:
                    continue
                if self.mute_next:
                    self.mute_next -= 1
                    continue
                if self.garbage_before_next:
                    out += self.garbage_before_next
                    self.garbage_before_next = b""
                if self.corrupt_next:
                    self.corrupt_next -= 1
                    reply = bytearray(reply)
                    reply[len(reply) // 2] ^= 0x5A
                    reply = bytes(reply)
                out += reply
            return bytes(out)

    def _reply(self, event) -> bytes | None:
        if isinstance(event, BinaryFrame):
            return self._binary(event)
        if isinstance(event, Garbage):
            self.log.append(f"garbage: {event.why}")
            return b"E10\r\n" if "CRC" in event.why else None
        if isinstance(event, Line):
            self.log.append(event.text)
            return (self._ascii(event.text) + "\r\n").encode()
        return None

    def _binary(self, frame: BinaryFrame) -> bytes:
        code = Code(frame.code)
        self.log.append(code.name if frame.values is None else f"{code.name}=")
        values = list(frame.values) if frame.values is not None else None
        if code == Code.P:
            if values is not None:
                self.target = self._clip(values)
            out = self.target
        elif code == Code.V:
            if values is not None:
                self.v_deg_s = [
                    min(abs(v), lim) for v, lim in zip(values, VLIM_DEG_S, strict=False)
                ]
            out = self.v_deg_s
        elif code == Code.POS:
            out = self.position
        elif code in (Code.VEL, Code.RVEL):
            out = self.velocity
        elif code == Code.STATE:
            out = self.state()
        elif code == Code.POWER:
            if values is not None:
                self.powered = [1.0 if v else 0.0 for v in values]
            out = self.powered
        elif code == Code.ILIM:
            if values is not None:
                self.ilim_a = values
            out = self.ilim_a
        else:
            return encode_response(code, [0.0] * N_AXES, status=4, crc=self.crc)
        return encode_response(code, out, crc=self.crc)

    def _clip(self, values: list[float]) -> list[float]:
        return [
            max(lo, min(hi, v))
            for v, lo, hi in zip(values, self.min_deg, self.max_deg, strict=False)
        ]

    def _ascii(self, text: str) -> str:
        name, _, arg = text.partition("=")
        name = name.strip()
        if name == "ver":
            return f"VER={self.version}"
        if name == "numaxis":
            return f"NUMAXIS={N_AXES}"
        if name in ("vlim", "alim", "p_min", "p_max"):
            table = {"vlim": VLIM_DEG_S, "alim": ALIM_DEG_S2, "p_min": self.min_deg,
                     "p_max": self.max_deg}[name]  # fmt: skip
            return format_values(name.upper(), list(table), "{:.1f}")
        if name == "con":
            if arg:
                if arg.strip() not in ("0", "1", "2"):
                    return "E23"
                self.controller = int(arg)
            return f"CON={self.controller}"
        if name == "vp":
            return "VP=0"
        if name == "m":
            if not any(self.powered):
                return "E2"
            self.goal = list(self.target)
            duration = max(
                abs(g - p) / max(v, 1e-6)
                for g, p, v in zip(self.goal, self.position, self.v_deg_s, strict=False)
            )
            return f"M={duration:.2f}"
        if name == "stop":
            self.stops_s.append(time.monotonic())
            self.goal = list(self.position)
            self.target = list(self.position)
            return "STOP"
        if name == "temp":
            return format_values("TEMP", [38.5] * N_AXES + [45.0, 41.0], "{:.1f}")
        if name in ("pos", "vel", "state", "power", "ilim", "igrip", "ihold"):
            table = {"pos": self.position, "vel": self.velocity, "state": self.state(),
                     "power": self.powered, "ilim": self.ilim_a, "igrip": self.ilim_a,
                     "ihold": self.ilim_a}[name]  # fmt: skip
            if arg:
                try:
                    values = [float(v) for v in arg.split(",")]
                except ValueError:
                    return "E14"
                if len(values) != N_AXES:
                    return "E11"
                if name == "power":
                    self.powered = values
                elif name in ("ilim", "igrip", "ihold"):
                    self.ilim_a = values
                else:
                    return "E12"
                table = values
            return format_values(name.upper(), list(table))
        if name == "p":
            try:
                values = [float(v) for v in arg.split(",")]
            except ValueError:
                return "E14"
            if len(values) != N_AXES:
                return "E11"
            self.target = self._clip(values)
            return format_values("P", self.target)
        return "E13"
