"""A fake Myo at the GATT level: it answers bleak's client calls with the band's real bytes.

The notifications carry real Myo samples (the libemg recordings), two per 16-byte packet,
cycling through the four EMG characteristics as the band does, 100 per second. Faults can be
scheduled by notification index: a disconnect, a duplicated packet, two packets swapped, a lost
packet.
"""

from __future__ import annotations

import asyncio
from dataclasses import dataclass, field

import numpy as np

from services.emg_source.myo import protocol


@dataclass
class FakeBand:
    samples: np.ndarray  # (n, 8) int8, n even
    disconnect_at: set[int] = field(default_factory=set)
    duplicate_at: set[int] = field(default_factory=set)
    swap_at: set[int] = field(default_factory=set)
    lose_at: set[int] = field(default_factory=set)
    battery_pct: int = 87
    period_s: float = 0.01
    sent: int = 0  # notifications the band produced (lost or not)
    started: float | None = None  # the band samples on its own clock, connected or not
    commands: list[bytes] = field(default_factory=list)
    connections: int = 0

    def packet(self, i: int) -> bytes:
        return protocol.encode_emg(self.samples[2 * i : 2 * i + 2])

    @property
    def total(self) -> int:
        return len(self.samples) // 2


class FakeClient:
    """The subset of bleak.BleakClient that MyoLink uses."""

    def __init__(self, band: FakeBand, device, disconnected_callback) -> None:
        self.band, self.device, self.on_disconnect = band, device, disconnected_callback
        self.is_connected = False
        self.handlers: dict[str, object] = {}
        self.mode: bytes | None = None
        self.task: asyncio.Task | None = None

    async def connect(self) -> None:
        await asyncio.sleep(0.01)
        self.is_connected = True
        self.band.connections += 1

    async def disconnect(self) -> None:
        self.is_connected = False
        if self.task:
            self.task.cancel()

    async def write_gatt_char(self, uuid: str, data: bytes, response: bool = False) -> None:
        assert uuid == protocol.COMMAND and self.is_connected
        self.band.commands.append(bytes(data))
        if data[0] == 0x01:
            self.mode = bytes(data)
            self._maybe_stream()

    async def read_gatt_char(self, uuid: str) -> bytearray:
        assert uuid == protocol.BATTERY_LEVEL
        return bytearray([self.band.battery_pct])

    async def start_notify(self, uuid: str, callback) -> None:
        assert uuid in protocol.EMG_CHARACTERISTICS
        self.handlers[uuid] = callback
        self._maybe_stream()

    def _maybe_stream(self) -> None:
        streaming = self.mode is not None and self.mode[2] != 0 and len(self.handlers) == 4
        if streaming and self.task is None:
            self.task = asyncio.ensure_future(self._stream())

    async def _stream(self) -> None:
        band = self.band
        chars = protocol.EMG_CHARACTERISTICS
        loop = asyncio.get_running_loop()
        if band.started is None:
            band.started = loop.time()
        # what the band measured while nobody listened is gone
        band.sent = max(band.sent, int((loop.time() - band.started) / band.period_s))
        while band.sent < band.total and self.is_connected:
            i = band.sent
            band.sent += 1
            await asyncio.sleep(max(0.0, band.started + (i + 1) * band.period_s - loop.time()))
            if i in band.disconnect_at:
                band.disconnect_at.discard(i)
                self.is_connected = False
                self.on_disconnect(self)
                return
            out = [i]
            if i in band.swap_at and i + 1 < band.total:
                out = [i + 1, i]
                band.sent += 1
            if i in band.duplicate_at:
                out.append(i)
            for j in out:
                if j not in band.lose_at:
                    self.handlers[chars[j % 4]](chars[j % 4], bytearray(band.packet(j)))


def fake_factory(band: FakeBand):
    def make(device, disconnected_callback):
        return FakeClient(band, device, disconnected_callback)

    async def find(address, name, timeout):
        return address or "AA:BB:CC:DD:EE:FF"

    return make, find
