"""A real service process on a real router: bad input is counted, never fatal; clean exit."""

import subprocess
import sys
import threading
import time

import zenoh

from common.codec import decode_any, encode, encoding_of
from common.messages import HandCommand, Status, SubspacePoint
from tests.conftest import free_port, teleop, wait_for


def psi_msg(psi, seq=0) -> SubspacePoint:
    return SubspacePoint(
        seq=seq,
        psi=psi,
        mode="normal",
        gesture="normal",
        method="test",
        source_seq=seq,
        source_stamp_ns=time.time_ns(),
        published_ns=time.time_ns(),
    )


def test_malformed_messages_are_counted_and_the_service_keeps_running(router, session):
    got: dict[str, list] = {"command": [], "status": [], "alive": []}
    lock = threading.Lock()

    def keep(kind):
        def on(sample):
            with lock:
                got[kind].append(decode_any(sample.payload.to_bytes(), str(sample.encoding)))

        return on

    session.declare_subscriber("teleop/rig0/command", keep("command"))
    session.declare_subscriber("teleop/rig0/status/mapper", keep("status"))
    session.liveliness().declare_subscriber(
        "teleop/rig0/alive/mapper/*", lambda s: got["alive"].append(s.kind), history=True
    )
    proc = subprocess.Popen(
        teleop("run", "mapper", "--connect", router),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
    )
    try:
        assert wait_for(lambda: zenoh.SampleKind.PUT in got["alive"]), "mapper never came up"
        pub = session.declare_publisher(
            "teleop/rig0/subspace", encoding=zenoh.Encoding(encoding_of(SubspacePoint))
        )
        wait_for(lambda: pub.matching_status.matching, 30, "the mapper's subscriber")
        pub.put(b"\xc1 not msgpack")
        pub.put(encode(psi_msg([0.0, 0.2, 0.0])).replace(b"normal", b"wobble"))
        pub.put(encode(psi_msg([0.0, 9.0, 0.0])))  # decodes, but out of range
        session.put("teleop/rig0/subspace", b"{}", encoding=zenoh.Encoding("application/json"))
        pub.put(encode(psi_msg([0.5, 0.3, 0.2], seq=7)))
        assert wait_for(lambda: len(got["command"]) == 1)
        cmd: HandCommand = got["command"][0]
        assert cmd.source_seq == 7 and cmd.joint_names[0] == "knuckle"

        def rejected():
            st = [s for s in got["status"] if isinstance(s, Status)]
            return st and st[-1].counters["rejected"] == 4

        assert wait_for(rejected, 30), got["status"][-1:]
        assert proc.poll() is None
    finally:
        proc.terminate()
        out = proc.communicate(timeout=15)[0].decode()
    assert proc.returncode == 0, out
    assert "rejected message #1" in out and "not msgpack" in out
    assert wait_for(lambda: zenoh.SampleKind.DELETE in got["alive"], 30)


def test_each_service_starts_alone_with_help():
    for name in ("emg_source", "decoder", "mapper", "robot_bridge"):
        for argv in (
            teleop("run", name, "--help"),
            [sys.executable, "-m", f"services.{name}", "-h"],
        ):
            res = subprocess.run(argv, capture_output=True, text=True, timeout=60)
            assert res.returncode == 0 and "--connect" in res.stdout and "--rig" in res.stdout
            assert "pybullet build time" not in res.stderr  # its import banner: not for --help


def test_bad_arguments_say_what_is_wrong(tmp_path):
    res = subprocess.run(
        teleop("run", "decoder", "--model", str(tmp_path / "x.npz")),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode != 0 and "does not exist" in res.stderr
    res = subprocess.run(teleop("run", "nope"), capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and "unknown service" in res.stderr
    res = subprocess.run(
        teleop("train", str(tmp_path / "none.npz"), "--out", "m.npz"),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode != 0 and "does not exist" in res.stderr


def test_bad_key_expressions_and_endpoints_fail_at_once_without_a_traceback():
    for argv, why in [
        (("spy", "teleop/**/"), "empty chunks are forbidden"),
        (("record", "x.mcap", "teleop//emg"), "empty chunks are forbidden"),
        (("ps", "--connect", "tcp/127.0.0.1:notaport"), "port 'notaport'"),
        (("run", "mapper", "--listen", "tcp/127.0.0.1:notaport"), "port 'notaport'"),
    ]:
        res = subprocess.run(teleop(*argv), capture_output=True, text=True, timeout=60)
        assert res.returncode == 2, (argv, res.stderr)
        assert why in res.stderr and "Traceback" not in res.stderr and ".rs:" not in res.stderr
        assert len(res.stderr.strip().splitlines()) == 1, res.stderr


def test_tools_wait_5_s_for_a_router_and_services_30_s():
    from services.decoder.service import build_parser as decoder
    from teleop.traffic.ps import build_parser as ps
    from teleop.traffic.record import build_parser as record
    from teleop.traffic.spy import build_parser as spy

    assert ps().parse_args([]).connect_timeout == 5.0
    assert spy().parse_args(["teleop/**"]).connect_timeout == 5.0
    assert record().parse_args(["x.mcap"]).connect_timeout == 5.0
    assert decoder().parse_args([]).connect_timeout == 30.0
    res = subprocess.run(
        teleop("ps", "--connect", f"tcp/127.0.0.1:{free_port()}"),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode == 1 and "within 5 s" in res.stderr and ".rs:" not in res.stderr


def test_a_service_runs_blas_with_one_thread(router):
    code = (
        "import sys\nfrom threadpoolctl import threadpool_info\n"
        "from common.runtime import ServiceRuntime, add_service_args\nimport argparse\n"
        "ap = argparse.ArgumentParser(); add_service_args(ap)\n"
        f"rt = ServiceRuntime.from_args('mapper', ap.parse_args(['--connect', {router!r}]))\n"
        "print(sorted({i['num_threads'] for i in threadpool_info()}))\nrt.close()"
    )
    env = {k: v for k, v in __import__("os").environ.items() if not k.endswith("_NUM_THREADS")}
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, env=env)  # fmt: skip
    assert res.returncode == 0 and res.stdout.strip() == "[1]", res.stderr
