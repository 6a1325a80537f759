"""Is zenoh multicast scouting in use in a network namespace? (reads /proc/net)"""

from collections.abc import Callable
from pathlib import Path


def _read_file(path: str) -> str:
    return Path(path).read_text() if Path(path).exists() else ""


def zenoh_multicast_in_use(read: Callable[[str], str] = _read_file) -> bool:
    """A UDP socket on zenoh's scouting port 7446, or membership of 224.0.0.224. ``read``
    returns the text of a /proc/net file (default: this process's namespace)."""
    for table in ("/proc/net/udp", "/proc/net/udp6"):
        rows = read(table).splitlines()[1:]
        if any(row.split()[1].endswith(":1D16") for row in rows if row.strip()):
            return True
    return "E00000E0" in read("/proc/net/igmp")
