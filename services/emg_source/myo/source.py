"""The zenoh side of the Myo source: link callbacks -> ordered frames -> EmgFrame messages."""

from __future__ import annotations

from dataclasses import asdict

from common.messages import EmgFrame
from common.runtime import ServiceRuntime
from services.emg_source.myo import protocol
from services.emg_source.myo.link import MyoLink
from services.emg_source.myo.quality import SignalQuality
from services.emg_source.myo.stream import MyoStream


class MyoSource:
    """Publishes the band's EMG at 200 Hz; battery, link and signal quality in the heartbeat."""

    def __init__(self, rt: ServiceRuntime, link_factory=MyoLink, **link_options) -> None:
        self.rt = rt
        self.stream = MyoStream()
        self.quality = SignalQuality(protocol.CHANNELS, protocol.RATE_HZ)
        self.emg = rt.publisher(rt.keys.emg, EmgFrame)
        self.link = link_factory(
            on_notification=lambda c, d, t: rt.post(self.on_notification, c, d, t),
            on_link=lambda up, battery: rt.post(self.on_link, up, battery),
            **link_options,
        )
        rt.info.update(connected=False, battery_pct=-1)
        rt.every(1.0, self.report)

    def start(self) -> None:
        self.link.start()

    def stop(self) -> None:
        self.link.stop()

    def on_link(self, connected: bool, battery: int | None) -> None:
        if not connected:
            self.stream.reset()
        self.rt.info["connected"] = connected
        if battery is not None:
            self.rt.info["battery_pct"] = battery

    def on_notification(self, char: int, data: bytes, arrival_ns: int) -> None:
        for frame in self.stream.push(char, data, arrival_ns):
            self.quality.add(frame.samples, self.rt.clock.monotonic())
            self.emg.put(
                EmgFrame(
                    seq=frame.seq,
                    stamp_ns=frame.stamp_ns,
                    rate_hz=protocol.RATE_HZ,
                    channels=protocol.CHANNELS,
                    samples=frame.samples.tolist(),
                    published_ns=self.rt.clock.time_ns(),
                )
            )

    def report(self) -> None:
        for name, value in asdict(self.stream.counters).items():
            self.rt.counters[name] = value
        self.rt.info.update(self.quality.report(self.rt.clock.monotonic()))
        self.rt.info["connections"] = self.link.connections
