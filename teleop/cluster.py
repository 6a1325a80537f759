"""The Dask distributed executor behind `--cluster ADDRESS` (`teleop experiment`, `teleop
evaluate --subjects`): connect to a scheduler, run tasks, gather each result as it ends (so a
worker lost later loses nothing finished), cancel what is left on the way out. The scheduler
reruns the tasks a lost worker was running on another worker (up to its
``distributed.scheduler.allowed-failures``). Needs `pip install '.[cluster]'`."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

CONNECT_TIMEOUT_S = 10.0
MISSING = "error: --cluster needs Dask distributed on this machine: pip install '.[cluster]'"


@contextmanager
def cluster_client(address: str) -> Iterator[Any]:
    """A distributed.Client of the scheduler at ``address`` (e.g. tcp://10.0.0.5:8786), closed
    afterwards; SystemExit saying why when Dask is missing or no scheduler answers."""
    try:
        from distributed import Client
    except ImportError as exc:
        raise SystemExit(MISSING) from exc
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT_S)
    except OSError as exc:
        raise SystemExit(f"error: --cluster {address}: no Dask scheduler answered ({exc})") from exc
    try:
        yield client
    finally:
        client.close()


def gather_as_completed(futures: list[Any], on_result: Callable[[Any], None]) -> None:
    """``on_result(value)`` for each future's result as it ends, each released from the
    cluster's memory once gathered; those not ended are cancelled if this raises."""
    from distributed import as_completed

    try:
        for future in as_completed(futures):
            on_result(future.result())
            future.release()
    finally:
        for future in futures:
            if not future.done():
                future.cancel()
