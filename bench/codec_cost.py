"""What the wire layer costs a hop: decoding, validating, building and encoding the pipeline's
three messages, against a bare relay's msgpack unpack and pack of the same bytes.

Run:  .venv/bin/python bench/codec_cost.py [--calls 400] [--rounds 3] [--msgspec]
For an EMG frame (a Myo's 2 x 8 int8), a psi and an SDH command it times each step of
common/codec.py one call at a time: unpack (msgpack alone), decode (unpack, then the schema's
validation: what a receiving service does), build (the message from its fields, validated:
what a sending service does) and encode; and a bare relay's unpack + pack of the same payload;
for the EMG frame also refusing one whose samples are ~147,000 junk items (its byte bound).
Back to back (warm caches) and paced as live (one call every 10 ms, the process asleep in
between), medians in us per call, one line per round, rounds alternated so that the machine's
drift falls on every column alike. The last lines sum what one EMG frame costs the pipeline's
services in messages (decode the frame, build and encode psi, decode it, build and encode the
command, decode it) against three bare hops, per round. With --msgspec (when msgspec is
installed) it also decodes the EMG frame into a msgspec Struct of the same fields and bounds:
the comparison for a wire layer validated in C instead of pydantic (not what the services use).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import msgpack

from common.codec import DecodeError, decode_as, encode
from common.messages import EmgFrame, HandCommand, Message, SubspacePoint

PACE_S = 0.01  # one message every 10 ms, a Myo's frame period
NOW_NS = 1_766_000_000_000_000_000
SDH_JOINTS = ["knuckle", "f1_prox", "f1_dist", "thumb_prox", "thumb_dist", "f2_prox", "f2_dist"]
FIELDS: dict[type[Message], dict] = {
    EmgFrame: dict(seq=41, stamp_ns=NOW_NS, rate_hz=200.0, channels=8,
                   samples=[[3, -7, 12, 0, -1, 5, 9, -4], [2, -6, 11, 1, -3, 4, 8, -5]],
                   published_ns=NOW_NS),
    SubspacePoint: dict(seq=41, psi=[0.12, 0.61, 0.33], mode="normal", gesture="normal",
                        method="hybrid", source_seq=41, source_stamp_ns=NOW_NS,
                        published_ns=NOW_NS),
    HandCommand: dict(seq=41, hand="schunk_sdh", joint_names=SDH_JOINTS,
                      positions_rad=[0.1, -0.4, 0.3, -0.4, 0.3, -0.4, 0.3],
                      arm_position_m=[0.05, -0.15, 0.8], arm_orientation_xyzw=[1.0, 0.0, 0.0, 0.0],
                      source_seq=41, source_stamp_ns=NOW_NS, subspace_published_ns=NOW_NS,
                      published_ns=NOW_NS),
}  # fmt: skip


def per_call_us(fn: Callable[[], object], calls: int, paced: bool) -> float:
    """Median us of one call of ``fn``; ``paced``: the process asleep PACE_S before each."""
    out = []
    for _ in range(calls):
        if paced:
            time.sleep(PACE_S)
        t = time.perf_counter_ns()
        fn()
        out.append(time.perf_counter_ns() - t)
    return statistics.median(out) / 1e3


def steps(cls: type[Message]) -> dict[str, Callable[[], object]]:
    fields = FIELDS[cls]
    msg = cls(**fields)
    payload = encode(msg)

    def bare() -> bytes:
        return msgpack.packb(msgpack.unpackb(payload, raw=False), use_bin_type=True)

    named = {
        "unpack": lambda: msgpack.unpackb(payload, raw=False, strict_map_key=True),
        "decode": lambda: decode_as(payload, cls),
        "build": lambda: cls(**fields),
        "encode": lambda: encode(msg),
        "bare relay": bare,
    }
    if cls is EmgFrame:
        named["refuse junk"] = junk_refusal(fields)
    return named


def junk_refusal(fields: dict) -> Callable[[], object]:
    """Decoding a frame whose samples are as many junk items as its byte bound lets through
    (what a stranger can make a decoder read): refused, timed the same way."""
    items = (EmgFrame.MAX_BYTES - 200) // len(msgpack.packb("x"))
    junk = msgpack.packb({**fields, "samples": ["x"] * items}, use_bin_type=True)

    def refuse() -> None:
        try:
            decode_as(junk, EmgFrame)
        except DecodeError:
            return
        raise AssertionError("a junk frame was accepted")

    return refuse


def msgspec_frame_decoder() -> Callable[[bytes], object]:
    """A msgspec decoder of EmgFrame's fields with the same bounds, checked by the frame's own
    after-validator."""
    from typing import Annotated, Literal

    import msgspec

    from common.messages import MAX_EMG_CHANNELS, MAX_EMG_SAMPLES

    count = Annotated[int, msgspec.Meta(ge=0, le=2**63 - 1)]
    row = Annotated[list[int], msgspec.Meta(max_length=MAX_EMG_CHANNELS)]
    rows = Annotated[list[row], msgspec.Meta(min_length=1, max_length=MAX_EMG_SAMPLES)]

    # the frame's own row checks (shape, bounds, sample range), run on the struct's fields
    shape = EmgFrame.__pydantic_decorators__.model_validators["_shape"].func

    frame = msgspec.defstruct(
        "Frame",
        [
            ("seq", count),
            ("stamp_ns", count),
            ("rate_hz", Annotated[float, msgspec.Meta(gt=0, le=100_000)]),
            ("channels", Annotated[int, msgspec.Meta(ge=1, le=MAX_EMG_CHANNELS)]),
            ("samples", rows),
            ("sample_type", Literal["int8", "int16", "int32"], "int8"),
            ("units", Literal["counts", "V", "mV", "uV"], "counts"),
            ("published_ns", count),
        ],
        namespace={"__post_init__": shape},
        forbid_unknown_fields=True,
        kw_only=True,
    )
    return msgspec.msgpack.Decoder(frame).decode


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--calls", type=int, default=400, help="timed calls per figure")
    ap.add_argument("--rounds", type=int, default=3, help="alternated rounds")
    ap.add_argument("--msgspec", action="store_true", help="also a msgspec Struct decoder")
    args = ap.parse_args()
    if args.calls < 10 or args.rounds < 1:
        ap.error("--calls must be at least 10 and --rounds at least 1")
    table = {cls: steps(cls) for cls in FIELDS}
    if args.msgspec:
        try:
            decode_struct = msgspec_frame_decoder()
        except ImportError:
            ap.error("--msgspec: msgspec is not installed (pip install msgspec)")
        payload = encode(EmgFrame(**FIELDS[EmgFrame]))
        table[EmgFrame]["msgspec decode"] = lambda: decode_struct(payload)
    totals: list[tuple[float, float, float, float]] = []
    for r in range(args.rounds):
        got = {}
        for paced in (False, True):
            for cls, named in table.items():
                for name, fn in named.items():
                    got[cls, name, paced] = per_call_us(fn, args.calls, paced)
        for cls, named in table.items():
            cells = ", ".join(
                f"{name} {got[cls, name, False]:.1f} / {got[cls, name, True]:.1f}" for name in named
            )
            print(f"round {r + 1} {cls.SCHEMA}: us back to back / paced: {cells}")
        ours = [
            got[EmgFrame, "decode", p]
            + got[SubspacePoint, "build", p] + got[SubspacePoint, "encode", p]
            + got[SubspacePoint, "decode", p]
            + got[HandCommand, "build", p] + got[HandCommand, "encode", p]
            + got[HandCommand, "decode", p]
            for p in (False, True)
        ]  # fmt: skip
        bare = [sum(got[cls, "bare relay", p] for cls in FIELDS) for p in (False, True)]
        totals.append((ours[0], bare[0], ours[1], bare[1]))
    for r, (ob, bb, op, bp) in enumerate(totals):
        print(
            f"round {r + 1}: one frame's messages through the services {ob:.0f} us back to back, "
            f"{op:.0f} paced; three bare hops {bb:.0f} / {bp:.0f} us ({ob / bb:.1f}x / "
            f"{op / bp:.1f}x)"
        )


if __name__ == "__main__":
    main()
