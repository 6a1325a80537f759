"""Is zenoh multicast scouting in use in this network namespace? (reads /proc/net)"""

from pathlib import Path


def zenoh_multicast_in_use() -> bool:
    """A UDP socket on zenoh's scouting port 7446, or membership of 224.0.0.224."""
    for table in ("/proc/net/udp", "/proc/net/udp6"):
        rows = Path(table).read_text().splitlines()[1:] if Path(table).exists() else []
        if any(row.split()[1].endswith(":1D16") for row in rows):
            return True
    return "E00000E0" in Path("/proc/net/igmp").read_text()
