"""Serve a :class:`~fakes.sdh2_firmware.FakeFirmware` as a real SDH2 is reached: over a
pseudo-terminal (its RS232 port, opened with pyserial like a /dev/ttyUSB0) or over a TCP socket
on 127.0.0.1 (its Ethernet port). ``unplug()`` / ``plug()`` cut and restore the link: the pty
goes silent (a pulled RS232 cable shows as timeouts), the TCP connection is closed and new ones
are refused until plugged again."""

from __future__ import annotations

import contextlib
import os
import select
import socket
import threading
import tty

from fakes.sdh2_firmware import FakeFirmware


class PtyServer:
    """``path``: the serial device to give the driver (``serial://<path>``)."""

    def __init__(self, firmware: FakeFirmware) -> None:
        self.firmware = firmware
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        self.path = os.ttyname(self.slave)
        self.plugged = threading.Event()
        self.plugged.set()
        self.stopping = threading.Event()
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    @property
    def url(self) -> str:
        return f"serial://{self.path}"

    def _serve(self) -> None:
        while not self.stopping.is_set():
            ready, _, _ = select.select([self.master], [], [], 0.05)
            if not ready:
                continue
            try:
                data = os.read(self.master, 4096)
            except OSError:
                return
            if self.plugged.is_set():
                reply = self.firmware.handle(data)
                if reply:
                    os.write(self.master, reply)

    def unplug(self) -> None:
        self.plugged.clear()

    def plug(self) -> None:
        self.plugged.set()

    def close(self) -> None:
        self.stopping.set()
        self.thread.join(2)
        for fd in (self.master, self.slave):
            with contextlib.suppress(OSError):
                os.close(fd)


class TcpServer:
    """``url``: ``tcp://127.0.0.1:<port>``; one connection at a time, like the hand."""

    def __init__(self, firmware: FakeFirmware) -> None:
        self.firmware = firmware
        self.listener = socket.socket()
        self.listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.listener.bind(("127.0.0.1", 0))
        self.listener.listen(1)
        self.port = self.listener.getsockname()[1]
        self.plugged = threading.Event()
        self.plugged.set()
        self.stopping = threading.Event()
        self.conn: socket.socket | None = None
        self.connections = 0
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    @property
    def url(self) -> str:
        return f"tcp://127.0.0.1:{self.port}"

    def _serve(self) -> None:
        while not self.stopping.is_set():
            ready, _, _ = select.select([self.listener], [], [], 0.05)
            if not ready:
                continue
            conn, _ = self.listener.accept()
            if not self.plugged.is_set():
                conn.close()
                continue
            self.conn = conn
            self.connections += 1
            self._talk(conn)

    def _talk(self, conn: socket.socket) -> None:
        with conn:
            while not self.stopping.is_set() and self.plugged.is_set():
                ready, _, _ = select.select([conn], [], [], 0.05)
                if not ready:
                    continue
                try:
                    data = conn.recv(4096)
                except OSError:
                    return
                if not data:
                    return
                reply = self.firmware.handle(data)
                if reply:
                    try:
                        conn.sendall(reply)
                    except OSError:
                        return

    def unplug(self) -> None:
        self.plugged.clear()
        if self.conn is not None:
            with contextlib.suppress(OSError):
                self.conn.shutdown(socket.SHUT_RDWR)

    def plug(self) -> None:
        self.plugged.set()

    def close(self) -> None:
        self.stopping.set()
        self.unplug()
        self.thread.join(2)
        self.listener.close()
