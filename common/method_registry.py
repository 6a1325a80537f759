"""Find a decoding method by name: an entry point of the ``teleop.decoders`` group (the
built-in methods are registered there by this project's pyproject.toml, a user's package
registers its own the same way) or an import path ``package.module:Class``. A method class
carries a :class:`~common.method_card.MethodCard` as ``card``; this module reads nothing else
of it, so it knows no particular service."""

from __future__ import annotations

import importlib
from importlib.metadata import entry_points
from typing import Any

from common.method_card import MethodCard

ENTRY_POINT_GROUP = "teleop.decoders"


def method_names() -> list[str]:
    """Names of every installed method (built-in and plugins), sorted; imports none of them."""
    return sorted({ep.name for ep in entry_points(group=ENTRY_POINT_GROUP)})


def method_class(spec: str) -> type:
    """A method class by entry point name or ``package.module:Class``."""
    found = [ep for ep in entry_points(group=ENTRY_POINT_GROUP) if ep.name == spec]
    if found:
        try:
            return _checked(found[0].load(), spec)
        except (ImportError, AttributeError) as exc:
            raise ValueError(f"cannot import method {spec!r} ({found[0].value}): {exc}") from exc
    if ":" not in spec:
        raise ValueError(
            f"unknown method {spec!r}: use one of {', '.join(method_names())} or "
            "package.module:Class"
        )
    module, _, attr = spec.partition(":")
    try:
        cls = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"cannot import method {spec!r}: {exc}") from exc
    return _checked(cls, spec)


def method_card(spec: str) -> MethodCard:
    """The card of the method ``spec`` names."""
    return method_class(spec).card


def _checked(cls: Any, spec: str) -> type:
    if not isinstance(cls, type) or not isinstance(getattr(cls, "card", None), MethodCard):
        raise ValueError(
            f"{spec!r} is not a DecoderMethod subclass (a class with a MethodCard as `card`)"
        )
    return cls
