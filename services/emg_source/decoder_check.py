"""Whether the rig's running decoder takes the stream this source sends: its heartbeat names
the channels, rate and units its model was trained on. A mismatch (a replay of a 12-channel
recording into an 8-channel model) is logged once and shown in this source's status as
``info.problem``, so `teleop ps` shows it next to the source, not only in the decoder's log."""

from __future__ import annotations

import logging

from common.messages import Status
from common.runtime import ServiceRuntime

log = logging.getLogger("emg_source")


class DecoderCheck:
    """Compares this source's stream (channels, rate in Hz, units, signal kind) with every
    decoder's."""

    def __init__(
        self, rt: ServiceRuntime, channels: int, rate_hz: float, units: str, signal: str = "raw"
    ) -> None:
        self.rt, self.channels, self.rate_hz, self.units = rt, channels, rate_hz, units
        self.signal = signal
        rt.subscribe(rt.keys.status("decoder"), Status, self.on_status)

    def mismatch(self, info: dict) -> str:
        """What the decoder's model expects that this stream is not ("" when it fits)."""
        wrong = []
        channels, rate, units = info.get("channels"), info.get("rate_hz"), info.get("units")
        if isinstance(channels, int) and channels != self.channels:
            wrong.append(f"{channels} channels (this stream has {self.channels})")
        if isinstance(rate, float | int) and abs(rate - self.rate_hz) > 1e-6:
            wrong.append(f"{rate:g} Hz (this stream is at {self.rate_hz:g} Hz)")
        if isinstance(units, str) and units != self.units:
            wrong.append(f"EMG in {units} (this stream is in {self.units})")
        kind = info.get("signal")
        if isinstance(kind, str) and kind != self.signal:
            wrong.append(f"{kind} EMG (this stream is {self.signal})")
        return "; ".join(wrong)

    def on_status(self, msg: Status) -> None:
        wrong = self.mismatch(msg.info)
        if not wrong:
            if self.rt.info.pop("problem", None):
                log.info("the decoder now takes this stream")
            return
        problem = (
            f"the decoder {msg.instance} ({msg.info.get('method', '?')}) expects {wrong}: "
            "it refuses these frames"
        )
        if self.rt.info.get("problem") != problem:
            log.warning("%s", problem)
        self.rt.info["problem"] = problem
