"""Request and reply with an SDH2 over a :class:`~services.robot_bridge.sdh2.link.Link`: one
ASCII command and its reply line, or one binary frame and its response; the start-up handshake.
Every protocol fault is counted by kind and raised as :class:`ProtocolError` (a broken link as
:class:`~services.robot_bridge.sdh2.link.LinkError`), never anything else."""

from __future__ import annotations

import logging
import time
from collections import Counter
from dataclasses import dataclass

from services.robot_bridge.sdh2.link import Link, drain
from services.robot_bridge.sdh2.protocol import (
    FIRMWARE_ERRORS,
    N_AXES,
    BinaryFrame,
    Code,
    Debug,
    FirmwareError,
    Garbage,
    Line,
    StreamParser,
    encode_line,
    encode_request,
)

log = logging.getLogger("robot_bridge.sdh2")

# The driver's fallbacks (sdh.cpp); the hand's own answers replace them where it gives them.
DEFAULT_MIN_DEG = (0.0, -90.0, -90.0, -90.0, -90.0, -90.0, -90.0)
DEFAULT_MAX_DEG = (90.0,) * N_AXES
MIN_BINARY_FIRMWARE = (0, 0, 2, 15)  # binary frames exist from this release on


class ProtocolError(Exception):
    """A reply that is missing, late, garbled or an error; ``kind`` names the counter."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind


@dataclass(frozen=True)
class FirmwareInfo:
    """What the handshake read: release, limits in deg and deg/s (deg/s^2), controller."""

    version: str
    min_deg: tuple[float, ...]
    max_deg: tuple[float, ...]
    vlim_deg_s: tuple[float, ...]
    alim_deg_s2: tuple[float, ...]
    controller: int


def release(version: str) -> tuple[int, ...]:
    """``"0.0.3.1"`` -> (0, 0, 3, 1); ProtocolError if it is not a release number."""
    try:
        return tuple(int(p) for p in version.strip().split("."))
    except ValueError:
        raise ProtocolError("garbage", f"firmware release {version!r} is not a number") from None


class Sdh2Client:
    """One SDH2 on one link. ``timeout_s``: how long a reply may take."""

    def __init__(self, link: Link, timeout_s: float = 0.5, errors: Counter | None = None) -> None:
        self.link, self.timeout_s = link, timeout_s
        self.parser = StreamParser(crc=link.crc)
        self.errors: Counter[str] = errors if errors is not None else Counter()
        self.queue: list = []

    def _fault(self, kind: str, message: str) -> ProtocolError:
        self.errors[kind] += 1
        log.warning("SDH2 protocol error (%s): %s", kind, message)
        return ProtocolError(kind, message)

    def _next_event(self, deadline: float):
        while not self.queue:
            left = deadline - time.monotonic()
            data = self.link.read(4096, left) if left > 0 else b""
            if not data:
                if time.monotonic() >= deadline:
                    raise self._fault("timeout", f"no reply within {self.timeout_s} s")
                continue
            self.queue.extend(self.parser.feed(data))
        return self.queue.pop(0)

    def resync(self) -> None:
        """Forget a half-received reply and whatever the hand still sends (after an error)."""
        drain(self.link, 0.02)
        self.parser = StreamParser(crc=self.link.crc)
        self.queue.clear()

    def command(self, text: str) -> Line:
        """Send one ASCII command; its reply line (``@`` lines skipped)."""
        self.link.write(encode_line(text))
        deadline = time.monotonic() + self.timeout_s
        name = text.split("=", 1)[0].split("(", 1)[0].strip().upper()
        while True:
            event = self._next_event(deadline)
            if isinstance(event, Debug):
                continue
            if isinstance(event, FirmwareError):
                raise self._fault("firmware", f"{text!r}: the firmware answers {_error(event)}")
            if isinstance(event, Line) and event.name.upper() == name:
                return event
            self.resync()
            raise self._fault("garbage", f"{text!r}: unexpected reply {_describe(event)}")

    def binary(self, code: Code, values_deg: list[float] | None = None) -> tuple[float, ...]:
        """Send one binary request (a query when ``values_deg`` is None); the 7 values back."""
        self.link.write(encode_request(code, values_deg, crc=self.link.crc))
        deadline = time.monotonic() + self.timeout_s
        while True:
            event = self._next_event(deadline)
            if isinstance(event, Debug):
                continue
            if isinstance(event, BinaryFrame) and event.code == code and event.values:
                if event.status:
                    raise self._fault("status", f"{code.name}: response status {event.status}")
                return event.values
            if isinstance(event, FirmwareError):
                raise self._fault("firmware", f"{code.name}: the firmware answers {_error(event)}")
            self.resync()
            kind = "crc" if isinstance(event, Garbage) and "CRC" in event.why else "garbage"
            raise self._fault(kind, f"{code.name}: unexpected reply {_describe(event)}")

    def axes(self, text: str) -> tuple[float, ...]:
        """An ASCII query answered with 7 values (``vlim``, ``alim``, ``temp``'s first 7)."""
        line = self.command(text)
        try:
            values = line.floats()
        except ValueError:
            raise self._fault("garbage", f"{text!r}: reply {line.text!r} has no numbers") from None
        if len(values) < N_AXES:
            raise self._fault("garbage", f"{text!r}: {len(values)} values, not {N_AXES}")
        return tuple(values[:N_AXES])

    def handshake(self) -> FirmwareInfo:
        """The vendor driver's start-up: end any half-sent command, drop what the hand sends
        within 100 ms, then read release, position, velocity and acceleration limits and the
        controller. Position limits the firmware does not report stay the driver's defaults."""
        self.link.write(b" \r\n")
        self.resync()
        drain(self.link, 0.1)
        version = self.command("ver").value_text.strip()
        if release(version) < MIN_BINARY_FIRMWARE:
            raise ProtocolError(
                "firmware", f"firmware {version} predates binary frames (needs >= 0.0.2.15)"
            )
        try:
            min_deg, max_deg = self.axes("p_min"), self.axes("p_max")
        except ProtocolError as exc:
            if exc.kind != "firmware":
                raise
            min_deg, max_deg = DEFAULT_MIN_DEG, DEFAULT_MAX_DEG
        vlim, alim = self.axes("vlim"), self.axes("alim")
        line = self.command("con")
        try:
            controller = int(float(line.value_text))
        except ValueError:
            raise self._fault("garbage", f"con: reply {line.text!r}") from None
        return FirmwareInfo(version, min_deg, max_deg, vlim, alim, controller)


def _error(event: FirmwareError) -> str:
    return f"E{event.code} ({FIRMWARE_ERRORS.get(event.code, 'error')})"


def _describe(event) -> str:
    if isinstance(event, Garbage):
        return f"{event.why} ({event.data[:16].hex(' ')})"
    if isinstance(event, Line):
        return repr(event.text)
    if isinstance(event, BinaryFrame):
        return f"binary frame 0x{event.code:02x}"
    return repr(event)
