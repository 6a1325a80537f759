"""MCAP files follow the Foxglove JSON convention: json messages, jsonschema schemas."""

import json

import jsonschema
from mcap.reader import make_reader

from common.mcap_log import McapLog, read_mcap
from common.messages import EmgFrame, SubspacePoint


def test_messages_validate_against_their_channel_schema_and_read_back(tmp_path):
    path = tmp_path / "s.mcap"
    log = McapLog(path, {"note": "test"})
    frame = EmgFrame(
        seq=0, stamp_ns=1, rate_hz=200, channels=8, samples=[[1] * 8] * 2, published_ns=2
    )
    psi = SubspacePoint(
        seq=0,
        psi=[0.1, 0.2, 0.3],
        mode="normal",
        gesture="normal",
        method="hybrid",
        source_seq=0,
        source_stamp_ns=1,
        published_ns=3,
    )
    log.write_message("teleop/rig0/emg", frame, 10)
    log.write_message("teleop/rig0/subspace", psi, 20)
    log.write_sample("other/raw", "text/plain", b"hello", 30)
    log.write_sample("teleop/rig0/emg", "application/msgpack;EmgFrame/1", b"\xc1", 40)
    log.close()

    with path.open("rb") as fh:
        seen = 0
        for schema, channel, message in make_reader(fh).iter_messages():
            if channel.message_encoding == "json":
                assert schema.encoding == "jsonschema"
                jsonschema.validate(json.loads(message.data), json.loads(schema.data))
                seen += 1
    assert seen == 2
    items = list(read_mcap(path))
    assert [i.message for i in items[:2]] == [frame, psi]
    assert items[2].payload == b"hello" and items[2].encoding == "text/plain"
    assert items[3].message is None and items[3].payload == b"\xc1"  # kept, not lost


def test_a_recording_of_version_1_frames_still_loads(tmp_path):
    """An MCAP written before EmgFrame/2 (no sample type or units) loads as Myo int8 counts,
    and replays with the current encoding."""
    from mcap.writer import Writer

    from common.recording import load_mcap_recording

    path = tmp_path / "old.mcap"
    with path.open("wb") as fh:
        w = Writer(fh)
        w.start()
        schema = w.register_schema("EmgFrame", "jsonschema", b"{}")
        cid = w.register_channel(
            "teleop/rig0/emg", "json", schema, {"zenoh_encoding": "application/msgpack;EmgFrame/1"}
        )
        for seq in range(3):
            old = {"seq": seq, "stamp_ns": seq * 10_000_000, "rate_hz": 200.0, "channels": 8}
            old |= {"samples": [[seq] * 8, [-seq] * 8], "published_ns": seq * 10_000_000}
            w.add_message(cid, seq, json.dumps(old).encode(), seq)
        w.finish()
    rec = load_mcap_recording(path)
    assert rec.emg.shape == (6, 8) and rec.sample_type == "int8" and rec.units == "counts"
    logged = list(read_mcap(path))
    assert logged[0].encoding == "application/msgpack;EmgFrame/3"
    assert logged[2].message.samples == [[2] * 8, [-2] * 8]
