"""The Bluetooth link to a Myo with bleak: find, connect, configure, stream, reconnect.

Runs an asyncio loop in its own thread. ``on_notification(char_index, data, arrival_ns)`` and
``on_link(connected, battery_pct)`` are called from that thread. ``client_factory`` and
``find_device`` default to bleak's; tests pass a fake that speaks the same GATT bytes.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import threading
import time
from collections.abc import Awaitable, Callable
from typing import Any

from services.emg_source.myo import protocol

log = logging.getLogger("emg_source.myo")


async def bleak_find(address: str | None, name: str, timeout_s: float) -> Any:
    from bleak import BleakScanner

    if address:
        return await BleakScanner.find_device_by_address(address, timeout=timeout_s)
    return await BleakScanner.find_device_by_name(name, timeout=timeout_s)


def bleak_client(device: Any, disconnected_callback: Callable[[Any], None]) -> Any:
    from bleak import BleakClient

    return BleakClient(device, disconnected_callback=disconnected_callback)


class MyoLink:
    def __init__(
        self,
        on_notification: Callable[[int, bytes, int], None],
        on_link: Callable[[bool, int | None], None],
        address: str | None = None,
        name: str = "Myo",
        emg_mode: str = "filtered",
        scan_timeout_s: float = 10.0,
        client_factory: Callable[[Any, Callable[[Any], None]], Any] = bleak_client,
        find_device: Callable[[str | None, str, float], Awaitable[Any]] = bleak_find,
        max_backoff_s: float = 5.0,
    ) -> None:
        protocol.set_mode(emg_mode)  # fail early on a bad mode
        self.on_notification, self.on_link = on_notification, on_link
        self.address, self.name, self.emg_mode = address, name, emg_mode
        self.scan_timeout_s, self.max_backoff_s = scan_timeout_s, max_backoff_s
        self.client_factory, self.find_device = client_factory, find_device
        self.connections = 0
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stop: asyncio.Event | None = None
        self._thread: threading.Thread | None = None

    def start(self) -> None:
        self._thread = threading.Thread(target=self._main, name="myo-link", daemon=True)
        self._thread.start()

    def stop(self, timeout_s: float = 5.0) -> None:
        if self._loop is not None and self._stop is not None:
            self._loop.call_soon_threadsafe(self._stop.set)
        if self._thread is not None:
            self._thread.join(timeout_s)

    def _main(self) -> None:
        asyncio.run(self.run())

    async def run(self) -> None:
        self._loop = asyncio.get_running_loop()
        self._stop = asyncio.Event()
        backoff = 0.5
        while not self._stop.is_set():
            try:
                await self._session()
                backoff = 0.5
            except Exception as exc:  # a BLE stack raises many kinds; the link must survive
                log.warning("Myo link failed: %s; retrying in %.1f s", exc, backoff)
                self.on_link(False, None)
            with contextlib.suppress(asyncio.TimeoutError):
                await asyncio.wait_for(self._stop.wait(), backoff)
            backoff = min(2 * backoff, self.max_backoff_s)

    async def _session(self) -> None:
        target = self.address or self.name
        try:
            device = await self.find_device(self.address, self.name, self.scan_timeout_s)
        except Exception as exc:  # bleak raises OS, D-Bus and backend errors here
            raise ConnectionError(
                f"cannot scan for the Myo ({type(exc).__name__}: {exc}); is a Bluetooth adapter "
                "present and on, and (on Linux) BlueZ running?"
            ) from exc
        if device is None:
            raise ConnectionError(f"no Myo {target!r} found within {self.scan_timeout_s:.0f} s")
        dropped = asyncio.Event()
        loop = asyncio.get_running_loop()
        client = self.client_factory(device, lambda _c: loop.call_soon_threadsafe(dropped.set))
        await client.connect()
        try:
            await client.write_gatt_char(protocol.COMMAND, protocol.NEVER_SLEEP, response=True)
            await client.write_gatt_char(
                protocol.COMMAND, protocol.set_mode(self.emg_mode), response=True
            )
            battery = None
            try:
                battery = int((await client.read_gatt_char(protocol.BATTERY_LEVEL))[0])
            except Exception as exc:  # battery is optional information
                log.info("no battery level: %s", exc)
            for index, char in enumerate(protocol.EMG_CHARACTERISTICS):
                await client.start_notify(char, self._handler(index))
            self.connections += 1
            log.info("Myo %s connected (battery %s %%), EMG %s", target, battery, self.emg_mode)
            self.on_link(True, battery)
            stop_wait = asyncio.ensure_future(self._stop.wait())
            drop_wait = asyncio.ensure_future(dropped.wait())
            await asyncio.wait({stop_wait, drop_wait}, return_when=asyncio.FIRST_COMPLETED)
            for f in (stop_wait, drop_wait):
                f.cancel()
            if dropped.is_set():
                raise ConnectionError("the Myo disconnected")
        finally:
            self.on_link(False, None)
            if getattr(client, "is_connected", False):
                try:
                    await client.write_gatt_char(
                        protocol.COMMAND, protocol.set_mode("none"), response=True
                    )
                    await client.write_gatt_char(
                        protocol.COMMAND, protocol.NORMAL_SLEEP, response=True
                    )
                finally:
                    await client.disconnect()

    def _handler(self, index: int) -> Callable[[Any, bytearray], None]:
        def on_data(_sender: Any, data: bytearray) -> None:
            self.on_notification(index, bytes(data), time.time_ns())

        return on_data
