"""The byte link to an SDH2: its RS232 port (pyserial, 115200 8N1, no flow control) or its
Ethernet port (TCP, default 192.168.1.42:23). A thin layer: bytes out, bytes in with a timeout;
framing is :mod:`services.robot_bridge.sdh2.protocol`'s."""

from __future__ import annotations

import contextlib
import select
import socket
import time
from typing import Protocol
from urllib.parse import parse_qs, urlparse

import serial

DEFAULT_TCP_PORT = 23
BAUD = 115200


class LinkError(OSError):
    """The link cannot be opened, or broke (cable pulled, socket closed)."""


class Link(Protocol):
    crc: bool  # do binary frames carry a CRC16 on this link (RS232 yes, TCP no)

    def write(self, data: bytes) -> None: ...

    def read(self, max_bytes: int, timeout_s: float) -> bytes:
        """What arrives within ``timeout_s`` (b"" if nothing); LinkError when broken."""
        ...

    def close(self) -> None: ...


def parse_device(url: str) -> tuple[str, str, dict[str, str]]:
    """``serial:///dev/ttyUSB0[?baud=115200]`` or ``tcp://host[:port]`` -> (kind, where, options).
    A bare path (/dev/ttyUSB0) means serial. ValueError says what is wrong."""
    if url.startswith("/"):
        return "serial", url, {}
    parts = urlparse(url)
    options = {k: v[-1] for k, v in parse_qs(parts.query).items()}
    if parts.scheme == "serial":
        if not parts.path:
            raise ValueError(f"--device {url!r}: give the port's path, e.g. serial:///dev/ttyUSB0")
        unknown = set(options) - {"baud"}
        if unknown:
            raise ValueError(f"--device {url!r}: unknown options {sorted(unknown)} (baud=)")
        return "serial", parts.path, options
    if parts.scheme == "tcp":
        if not parts.hostname:
            raise ValueError(
                f"--device {url!r}: give the hand's address, e.g. tcp://192.168.1.42:23"
            )
        try:
            port = parts.port or DEFAULT_TCP_PORT
        except ValueError as exc:
            raise ValueError(f"--device {url!r}: {exc}") from exc
        return "tcp", f"{parts.hostname}:{port}", options
    raise ValueError(
        f"--device {url!r}: use serial:///dev/ttyUSB0 (RS232) or tcp://192.168.1.42:23 (Ethernet)"
    )


class SerialLink:
    crc = True

    def __init__(self, path: str, baud: int = BAUD) -> None:
        try:
            self.port = serial.Serial(path, baud, bytesize=8, parity="N", stopbits=1, timeout=0)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise LinkError(f"cannot open serial port {path}: {exc}") from exc

    def write(self, data: bytes) -> None:
        try:
            self.port.write(data)
        except (serial.SerialException, OSError) as exc:
            raise LinkError(f"serial write failed: {exc}") from exc

    def read(self, max_bytes: int, timeout_s: float) -> bytes:
        try:
            ready, _, _ = select.select([self.port.fileno()], [], [], max(0.0, timeout_s))
            if not ready:
                return b""
            data = self.port.read(max_bytes)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise LinkError(f"serial read failed: {exc}") from exc
        if not data:  # readable but empty: the other end is gone (a pty's master closed)
            raise LinkError("serial port closed")
        return data

    def close(self) -> None:
        with contextlib.suppress(serial.SerialException, OSError):
            self.port.close()


class TcpLink:
    crc = False

    def __init__(self, host: str, port: int, connect_timeout_s: float = 2.0) -> None:
        try:
            self.sock = socket.create_connection((host, port), timeout=connect_timeout_s)
        except OSError as exc:
            raise LinkError(f"cannot connect to {host}:{port}: {exc}") from exc
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.sock.settimeout(None)

    def write(self, data: bytes) -> None:
        try:
            self.sock.sendall(data)
        except OSError as exc:
            raise LinkError(f"TCP write failed: {exc}") from exc

    def read(self, max_bytes: int, timeout_s: float) -> bytes:
        try:
            ready, _, _ = select.select([self.sock], [], [], max(0.0, timeout_s))
            if not ready:
                return b""
            data = self.sock.recv(max_bytes)
        except OSError as exc:
            raise LinkError(f"TCP read failed: {exc}") from exc
        if not data:
            raise LinkError("the hand closed the TCP connection")
        return data

    def close(self) -> None:
        with contextlib.suppress(OSError):
            self.sock.close()


def open_link(url: str) -> Link:
    """Open the link a ``--device`` URL names (LinkError if it cannot)."""
    kind, where, options = parse_device(url)
    if kind == "serial":
        return SerialLink(where, int(options.get("baud", BAUD)))
    host, port = where.rsplit(":", 1)
    return TcpLink(host, int(port))


def drain(link: Link, quiet_s: float) -> bytes:
    """Read and return whatever arrives until the link is quiet for ``quiet_s``."""
    got = bytearray()
    deadline = time.monotonic() + 10 * quiet_s
    while time.monotonic() < deadline:
        data = link.read(4096, quiet_s)
        if not data:
            break
        got += data
    return bytes(got)
