"""The Schunk SDH2 firmware protocol as bytes: ASCII command lines and binary frames. Pure, no
I/O (the link is :mod:`services.robot_bridge.sdh2.link`). Facts from the vendor's SDHLibrary-CPP
(sdhserial.cpp, sdh_command_codes.h, crc.cpp), summarised in docs/architecture.md.

ASCII: a command is one line ending ``\\r\\n`` (``p=1.0,...``, ``pos``, ``vlim``); the reply is one
line naming the command in upper case with its values (``POS=0.0,...``, ``M=0.42``, ``CON=0``),
``E<n>`` for a firmware error; lines starting ``@`` are debug output to skip.

Binary (the driver's choice for p, v, a, pos, vel, rvel, state, ilim, power): a request is the
command code (>= 0x80), the number of bytes that follow, the number of valid parameters (0 for a
query, else 7) and 7 little-endian float32; a response adds a status byte (0 = ok) before the
floats. On RS232 both end in a CRC16 (little-endian) over every byte before it; over TCP there
is none. Values are degrees, degrees/s, amperes.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from enum import IntEnum

N_AXES = 7
FLOATS = struct.Struct(f"<{N_AXES}f")


class Code(IntEnum):
    """Binary command codes (sdh_command_codes.h: consecutive from 0x80)."""

    V = 0x80
    VEL = 0x81
    RVEL = 0x82
    POS = 0x83
    STATE = 0x84
    P = 0x85
    A = 0x86
    M = 0x87
    STOP = 0x88
    VP = 0x89
    CON = 0x8A
    TPAP = 0x8B
    TVAV = 0x8C
    VLIM = 0x8D
    ALIM = 0x8E
    TEMP = 0x91
    ILIM = 0xA3
    POWER = 0xA4


class AxisState(IntEnum):
    """The firmware's per-axis state (``state``)."""

    IDLE = 0
    POSITIONING = 1
    SPEED_MODE = 2
    NOT_INITIALIZED = 3
    CW_BLOCKED = 4
    CCW_BLOCKED = 5
    DISABLED = 6
    LIMITS_REACHED = 7


BLOCKED = (AxisState.CW_BLOCKED, AxisState.CCW_BLOCKED)

# Some of the firmware's error numbers (``E<n>``; sdhbase.cpp's list).
FIRMWARE_ERRORS = {
    1: "not available",
    2: "not initialized",
    10: "checksum error",
    11: "not enough parameters",
    13: "unknown command",
    14: "command format error",
    17: "command failed",
    23: "invalid parameter",
    24: "range error",
}


def _crc_table() -> tuple[int, ...]:
    table = []
    for i in range(256):
        c = i << 8
        for _ in range(8):
            c = ((c << 1) ^ 0x1021) if c & 0x8000 else c << 1
        table.append(c & 0xFFFF)
    return tuple(table)


_TABLE = _crc_table()


def crc16(data: bytes) -> int:
    """The SDH's CRC16: init 0xFFFF, ``crc = (crc >> 8) ^ T[(crc ^ b) & 0xFF]``, T of 0x1021."""
    crc = 0xFFFF
    for b in data:
        crc = (crc >> 8) ^ _TABLE[(crc ^ b) & 0xFF]
    return crc


def encode_request(code: Code, values: list[float] | None = None, *, crc: bool = True) -> bytes:
    """A binary request: a query when ``values`` is None, else all 7 axes' values."""
    body = bytes([0]) if values is None else bytes([N_AXES]) + FLOATS.pack(*_seven(values))
    return _frame(code, body, crc)


def encode_response(code: Code, values: list[float], *, status: int = 0, crc: bool = True) -> bytes:
    """A binary response (what the firmware sends; the fake in the tests uses it)."""
    return _frame(code, bytes([N_AXES, status]) + FLOATS.pack(*_seven(values)), crc)


def _frame(code: Code, body: bytes, crc: bool) -> bytes:
    """Code, the count of bytes that follow, ``body`` and (RS232) its CRC16."""
    frame = bytes([int(code), len(body) + (2 if crc else 0)]) + body
    return frame + struct.pack("<H", crc16(frame)) if crc else frame


def _seven(values: list[float]) -> list[float]:
    if len(values) != N_AXES:
        raise ValueError(f"the SDH2 takes {N_AXES} axis values, got {len(values)}")
    return [float(v) for v in values]


def encode_line(command: str) -> bytes:
    """An ASCII command line, e.g. ``encode_line("vlim")`` -> ``b"vlim\\r\\n"``."""
    if "\n" in command or "\r" in command or not command.isascii():
        raise ValueError(f"not a one-line ASCII command: {command!r}")
    return command.encode("ascii") + b"\r\n"


def format_values(name: str, values: list[float], fmt: str = "{:.3f}") -> str:
    """``name=v0,...,v6`` (a command that sets all axes, or a reply)."""
    return name + "=" + ",".join(fmt.format(v) for v in values)


# -- what arrives ---------------------------------------------------------------------------


@dataclass(frozen=True)
class BinaryFrame:
    """A binary frame: a response (``status`` set) or, on the fake's side, a request."""

    code: int
    values: tuple[float, ...] | None  # None: a query (no valid parameters)
    status: int | None = None


@dataclass(frozen=True)
class Line:
    """An ASCII reply line: ``NAME=values``, ``NAME(axis)=value`` or a bare word."""

    text: str

    @property
    def name(self) -> str:
        return self.text.split("=", 1)[0].split("(", 1)[0].strip()

    @property
    def value_text(self) -> str:
        return self.text.split("=", 1)[1] if "=" in self.text else ""

    def floats(self) -> list[float]:
        """The comma-separated numbers after ``=``; ValueError if there are none or junk."""
        parts = [p for p in self.value_text.split(",") if p.strip()]
        if not parts:
            raise ValueError(f"no values in reply {self.text!r}")
        return [float(p) for p in parts]


@dataclass(frozen=True)
class FirmwareError:
    """``E<n>``: the firmware refused the last command (error code n)."""

    code: int


@dataclass(frozen=True)
class Debug:
    """``@...``: a debug line, to be skipped."""

    text: str


@dataclass(frozen=True)
class Garbage:
    """Bytes that make no frame or line (a bad CRC, an unknown code, non-ASCII text)."""

    data: bytes
    why: str


Event = BinaryFrame | Line | FirmwareError | Debug | Garbage
MAX_LINE = 512  # bytes; a longer "line" is garbage


class StreamParser:
    """Splits the byte stream of one link into events; binary and ASCII share the link.

    ``crc``: frames carry a CRC16 (RS232) or not (TCP). ``requests``: parse frames as requests
    (no status byte; the fake firmware's side) instead of responses.
    """

    def __init__(self, *, crc: bool, requests: bool = False) -> None:
        self.crc, self.requests = crc, requests
        self.buffer = bytearray()

    def feed(self, data: bytes) -> list[Event]:
        self.buffer += data
        events: list[Event] = []
        while self.buffer:
            event = self._next()
            if event is None:
                break
            events.append(event)
        return events

    @property
    def pending(self) -> int:
        """Bytes of an incomplete frame or line held back."""
        return len(self.buffer)

    def _next(self) -> Event | None:
        buf = self.buffer
        if buf[0] >= 0x80:
            return self._frame()
        end = buf.find(b"\n")
        if end < 0:
            if len(buf) > MAX_LINE:
                data = bytes(buf)
                buf.clear()
                return Garbage(data, "a line longer than 512 bytes")
            high = next((i for i, b in enumerate(buf) if b >= 0x80), None)
            if high is None:
                return None
            data = bytes(buf[:high])
            del buf[:high]
            return Garbage(data, "text cut by a binary frame") if data.strip() else self._next()
        raw = bytes(buf[:end])
        del buf[: end + 1]
        if any(b >= 0x80 for b in raw):
            return Garbage(raw, "non-ASCII bytes in a line")
        text = raw.decode("ascii").strip()
        if not text:
            return self._next() if buf else None
        if text.startswith("@"):
            return Debug(text)
        if text[0] == "E" and text[1:].isdigit():
            return FirmwareError(int(text[1:]))
        return Line(text)

    def _frame(self) -> Event | None:
        buf = self.buffer
        if buf[0] not in _CODES:
            data = bytes(buf[:1])
            del buf[:1]
            return Garbage(data, f"unknown command code 0x{data[0]:02x}")
        if len(buf) < 2:
            return None
        header = 1 if self.requests else 2  # nb counts n_valid (and status) ...
        nb = buf[1]
        total = 2 + nb
        floats = nb - header - (2 if self.crc else 0)
        if floats not in (0, FLOATS.size):
            data = bytes(buf[:2])
            del buf[:2]
            return Garbage(data, f"a frame of {nb} data bytes")
        if len(buf) < total:
            return None
        frame = bytes(buf[:total])
        del buf[:total]
        if self.crc:
            (got,) = struct.unpack_from("<H", frame, total - 2)
            if got != crc16(frame[:-2]):
                return Garbage(frame, f"bad CRC 0x{got:04x}, expected 0x{crc16(frame[:-2]):04x}")
        n_valid = frame[2]
        status = None if self.requests else frame[3]
        values = FLOATS.unpack_from(frame, 2 + header) if floats else None
        if self.requests and values is not None and n_valid != N_AXES:
            return Garbage(frame, f"{n_valid} valid parameters")
        return BinaryFrame(frame[0], values, status)


_CODES = frozenset(int(c) for c in Code)
