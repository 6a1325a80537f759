"""Stopping a process on SIGINT or SIGTERM, safely."""

from __future__ import annotations

import signal
from collections.abc import Callable


def stop_on_signals(stop: Callable[[], None]) -> None:
    """Call ``stop()`` on the first SIGINT or SIGTERM (from the main thread); later ones are
    ignored. ``stop`` may then take locks (``threading.Event.set`` does): a second signal
    arriving while it holds one would re-enter the handler and wait on that lock forever, as
    happens when a supervisor's death sends its children SIGTERM while one is being stopped."""

    def handler(*_: object) -> None:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        stop()

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
