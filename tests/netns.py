"""Throwaway network namespaces joined by veth links, for multi-host tests (needs root).

Every name carries a per-lab random tag, and ``close()`` kills what still runs inside and
deletes the namespaces (their veth ends go with them), also when the test failed.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import uuid


def netns_available() -> bool:
    return (
        os.geteuid() == 0 and shutil.which("ip") is not None and shutil.which("unshare") is not None
    )


class NetnsLab:
    def __init__(self) -> None:
        self.tag = uuid.uuid4().hex[:5]
        self.names: dict[str, str] = {}
        self._links = 0
        self._ends: dict[int, dict[str, str]] = {}

    def __enter__(self) -> NetnsLab:
        return self

    def __exit__(self, *_: object) -> None:
        self.close()

    def ns(self, host: str) -> str:
        return self.names[host]

    def add(self, host: str) -> str:
        name = f"t{self.tag}-{host}"
        subprocess.run(["ip", "netns", "add", name], check=True)
        self.names[host] = name
        self.ip(host, "link", "set", "lo", "up")
        return name

    def ip(self, host: str, *args: str) -> None:
        subprocess.run(["ip", "-n", self.names[host], *args], check=True)

    def link(self, a: str, addr_a: str, b: str, addr_b: str) -> None:
        """A veth pair between hosts a and b with addresses like "10.77.1.1/24"."""
        self._links += 1
        end_a, end_b = f"v{self.tag}{self._links}a", f"v{self.tag}{self._links}b"
        subprocess.run(
            ["ip", "link", "add", end_a, "type", "veth", "peer", "name", end_b], check=True
        )
        self._ends[self._links] = {a: end_a, b: end_b}
        for host, end, addr in ((a, end_a, addr_a), (b, end_b, addr_b)):
            subprocess.run(["ip", "link", "set", end, "netns", self.names[host]], check=True)
            self.ip(host, "addr", "add", addr, "dev", end)
            self.ip(host, "link", "set", end, "up")

    def link_end(self, host: str, link: int) -> str:
        """The interface name of ``host``'s end of the ``link``-th link (counting from 1)."""
        return self._ends[link][host]

    def argv(self, host: str, argv: list[str]) -> list[str]:
        """Run ``argv`` inside host's namespace, with its own hostname (a UTS namespace)."""
        return [
            "ip", "netns", "exec", self.names[host],
            "unshare", "--uts", "sh", "-c", f'hostname {host} && exec "$@"', "sh", *argv,
        ]  # fmt: skip

    def read(self, host: str, path: str) -> str:
        res = subprocess.run(
            ["ip", "netns", "exec", self.names[host], "cat", path], capture_output=True, text=True
        )
        return res.stdout

    def close(self) -> None:
        for name in self.names.values():
            pids = subprocess.run(["ip", "netns", "pids", name], capture_output=True, text=True)
            for pid in pids.stdout.split():
                with contextlib.suppress(ProcessLookupError, ValueError):
                    os.kill(int(pid), signal.SIGKILL)
            subprocess.run(["ip", "netns", "del", name], check=False)
        self.names.clear()
