"""Decoder plugin for the `zenoh-cli` tool (entry point group ``zenoh_cli.codecs.decoders``):

    zenoh --mode client --connect tcp/127.0.0.1:7447 --cfg scouting/multicast/enabled:false \\
        subscribe -k 'teleop/**' --decoder teleop

prints each of our messages as one JSON line. zenoh-cli hands a decoder only the key and the
payload, so the message type comes from the key's topic (common/codec.py).
"""

from __future__ import annotations

import json

import msgpack

from common.codec import DecodeError, decode_as, schema_for_key


def decode(key: object, payload: bytes) -> str:
    """Key and msgpack payload -> a JSON line: schema and fields, or an error and the raw map."""
    cls = schema_for_key(str(key))
    if cls is not None:
        try:
            msg = decode_as(payload, cls)
        except DecodeError as exc:
            return json.dumps({"error": str(exc), "bytes": len(payload)})
        return json.dumps({"schema": msg.SCHEMA, **msg.model_dump(mode="json")})
    try:
        return json.dumps({"raw": msgpack.unpackb(payload, raw=False)}, default=repr)
    except (ValueError, msgpack.UnpackException):
        return json.dumps({"error": "not a teleop message", "bytes": len(payload)})
