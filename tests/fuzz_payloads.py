"""Malformed payloads for one wire schema, built from a valid example: what a buggy client, a
stranger or a damaged link puts on a key. Each comes with the encoding it is sent under."""

from __future__ import annotations

import math
import random
from collections.abc import Callable

import msgpack

from common.codec import DecodeError, decode, encode, encoding_of
from common.messages import Message
from tests.common.wire_examples import examples

WRONG_TYPES: list[object] = ["text", {"a": 1}, [1, 2], True, None, b"\x00\x01", 1.5e300]
KINDS = (
    "random_bytes", "truncated", "other_schema", "bad_encoding", "wrong_type", "nan",
    "huge", "extra_field", "missing_field", "stamp", "semantic",
)  # fmt: skip


class Fuzzer:
    """Malformed payloads for ``cls``; ``semantic(rng)`` makes one that decodes but the service
    must refuse (e.g. an EMG frame of the wrong channel count), or None when it has none."""

    def __init__(
        self,
        cls: type[Message],
        seed: int,
        semantic: Callable[[random.Random], dict] | None = None,
    ) -> None:
        self.cls = cls
        self.rng = random.Random(seed)
        self.semantic = semantic
        self.example = next(m for m in examples() if type(m) is cls)
        self.others = [m for m in examples() if type(m) is not cls]

    def fields(self) -> dict:
        return self.example.model_dump()

    def pack(self, fields: dict) -> bytes:
        return msgpack.packb(fields, use_bin_type=True)

    def one(self) -> tuple[bytes, str, str]:
        """(payload, encoding, kind) of one malformed message: one the codec refuses (checked
        here, since a mutation can land on a valid message: "text" for a text field), or a
        semantic one."""
        while True:
            payload, enc, kind = self._mutation()
            if kind == "semantic":
                return payload, enc, kind
            try:
                decode(payload, enc, self.cls)
            except DecodeError:
                return payload, enc, kind

    def _mutation(self) -> tuple[bytes, str, str]:
        rng, enc = self.rng, encoding_of(self.cls)
        kind = rng.choice(KINDS)
        fields = self.fields()
        if kind == "random_bytes":
            return rng.randbytes(rng.randrange(0, 200)), enc, kind
        if kind == "truncated":
            payload = encode(self.example)
            return payload[: rng.randrange(0, len(payload))], enc, kind
        if kind == "other_schema":
            other = rng.choice(self.others)
            return encode(other), encoding_of(type(other)), kind
        if kind == "bad_encoding":
            bad = rng.choice([
                "application/json", f"application/msgpack;{self.cls.SCHEMA}/99",
                f"application/msgpack;{self.cls.SCHEMA}", "application/msgpack;Nope/1", "",
            ])  # fmt: skip
            return encode(self.example), bad, kind
        if kind == "wrong_type":
            fields[rng.choice(sorted(fields))] = rng.choice(WRONG_TYPES)
        elif kind == "nan":
            floats = [k for k, v in fields.items() if isinstance(v, float | list)]
            name = rng.choice(floats or sorted(fields))
            bad = rng.choice([math.nan, math.inf, -math.inf])
            value = fields[name]
            fields[name] = [bad] * max(1, len(value)) if isinstance(value, list) else bad
        elif kind == "huge":
            lists = [k for k, v in fields.items() if isinstance(v, list)] or sorted(fields)
            size = rng.choice([70, 300, 5000, 40_000])  # over the list bounds, then the bytes
            fields[rng.choice(lists)] = [0.0] * size
        elif kind == "extra_field":
            fields["injected"] = 1
        elif kind == "missing_field":
            del fields[rng.choice(sorted(fields))]
        elif kind == "stamp":
            stamps = [k for k in fields if k.endswith(("_ns", "seq"))] or sorted(fields)
            fields[rng.choice(stamps)] = rng.choice([-1, -(2**63), 2**64 - 1])
        elif kind == "semantic":
            if self.semantic is None:
                return rng.randbytes(8), enc, "random_bytes"
            fields.update(self.semantic(rng))
        return self.pack(fields), enc, kind
