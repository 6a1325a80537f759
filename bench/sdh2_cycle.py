"""What one control cycle of the SDH2 backend costs: command (p, m) and state poll (pos, vel,
state), against the byte-level fake firmware over a pty and over TCP on loopback. Prints the
median and p90 host time per cycle and the bytes a cycle puts on the wire, with the time those
bytes take at 115200 baud (the real RS232 link's floor, which a pty does not have).

    .venv/bin/python -m bench.sdh2_cycle [--cycles 300]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from fakes.sdh2_firmware import FakeFirmware
from fakes.sdh2_server import PtyServer, TcpServer
from services.robot_bridge.sdh2.device import Sdh2Device
from services.robot_bridge.sim.sdh_hand import SDH

BAUD_BYTES_S = 115200 / 10  # 8N1: 10 bits a byte


class Counting:
    """Wraps a link and counts the bytes both ways."""

    def __init__(self, link) -> None:
        self.link, self.crc, self.sent, self.got = link, link.crc, 0, 0

    def write(self, data: bytes) -> None:
        self.sent += len(data)
        self.link.write(data)

    def read(self, n: int, timeout_s: float) -> bytes:
        data = self.link.read(n, timeout_s)
        self.got += len(data)
        return data

    def close(self) -> None:
        self.link.close()


def run(transport: str, cycles: int) -> None:
    fw = FakeFirmware(crc=transport == "pty")
    server = (PtyServer if transport == "pty" else TcpServer)(fw)
    device = Sdh2Device(server.url, SDH)
    device.connect()
    device.client.link = counting = Counting(device.client.link)
    times = []
    for i in range(cycles):
        q = math.radians(20 * math.sin(i / 20))
        t0 = time.perf_counter()
        device.command({"knuckle": abs(q), "f1_dist": abs(q)})
        device.read_state()
        times.append(time.perf_counter() - t0)
    per_cycle = (counting.sent + counting.got) / cycles
    device.close(power_off=True)
    server.close()
    times.sort()
    p90 = times[int(0.9 * len(times))]
    print(f"{transport:4s}  host time per cycle: median {statistics.median(times) * 1e3:.2f} ms, "
          f"p90 {p90 * 1e3:.2f} ms;  {per_cycle:.0f} bytes per cycle = "
          f"{per_cycle / BAUD_BYTES_S * 1e3:.1f} ms at 115200 baud")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--cycles", type=int, default=300)
    args = ap.parse_args()
    for transport in ("pty", "tcp"):
        run(transport, args.cycles)


if __name__ == "__main__":
    main()
