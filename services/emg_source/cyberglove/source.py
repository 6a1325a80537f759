"""The CyberGlove on a serial port (pyserial): poll, parse, publish GloveFrame messages."""

from __future__ import annotations

import serial

from common.glove_calibration import GloveCalibration
from common.hand_model import HandModel
from common.messages import GloveFrame
from common.runtime import Rejected, ServiceRuntime
from services.emg_source.cyberglove.protocol import POLL, GloveProtocolError, parse_record


class CyberGloveSource:
    def __init__(
        self,
        rt: ServiceRuntime,
        port: str,
        hand: HandModel,
        calibration: GloveCalibration,
        baud: int = 115200,
        timeout_s: float = 0.05,
    ) -> None:
        self.rt, self.hand, self.calibration = rt, hand, calibration
        try:
            self.serial = serial.Serial(port, baud, timeout=timeout_s)
        except serial.SerialException as exc:
            raise SystemExit(f"error: cannot open the glove's serial port {port}: {exc}") from exc
        self.serial.reset_input_buffer()
        self.glove = rt.publisher(rt.keys.glove, GloveFrame, express=False)
        self.seq = 0
        rt.info.update(port=port, sensors=hand.dof)

    def poll(self) -> None:
        self.serial.write(POLL)
        reply = self.serial.read_until(b"\x00", self.hand.dof + 2)
        stamp = self.rt.clock.time_ns()
        try:
            raw = parse_record(reply, self.hand.dof)
        except GloveProtocolError as exc:
            self.serial.reset_input_buffer()  # resynchronise on the next poll
            raise Rejected(f"glove record: {exc}") from exc
        self.glove.put(
            GloveFrame(
                seq=self.seq,
                stamp_ns=stamp,
                layout=self.hand.name,
                angles_rad=self.calibration.angles(raw).tolist(),
                published_ns=self.rt.clock.time_ns(),
            )
        )
        self.seq += 1

    def close(self) -> None:
        self.serial.close()
