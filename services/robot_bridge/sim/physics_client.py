"""A pybullet physics client, imported when a simulation is built: pybullet prints its build
banner on import, which a service's ``--help`` should not show."""

from __future__ import annotations

from typing import Any


def bullet_client(gui: bool = False) -> Any:
    """A ``BulletClient`` of its own physics server: a window with ``gui``, else headless
    (DIRECT)."""
    import pybullet
    from pybullet_utils.bullet_client import BulletClient

    return BulletClient(connection_mode=pybullet.GUI if gui else pybullet.DIRECT)
