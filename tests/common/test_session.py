"""Default configurations keep zenoh on loopback with multicast scouting off."""

import argparse
import json

import pytest

from common.session import DEFAULT_ROUTER, add_session_args, build_config
from teleop.launch import router as router_cli


def parse(*argv: str, default_mode: str = "client") -> argparse.Namespace:
    ap = argparse.ArgumentParser()
    add_session_args(ap, default_mode=default_mode)
    return ap.parse_args(argv)


def get(config, key):
    return json.loads(config.get_json(key))


def test_default_is_a_client_of_the_local_router_without_multicast():
    c = build_config(parse())
    assert get(c, "mode") == "client"
    assert get(c, "connect/endpoints") == [DEFAULT_ROUTER] == ["tcp/127.0.0.1:7447"]
    assert get(c, "scouting/multicast/enabled") is False


def test_flags_override_and_multicast_stays_off():
    c = build_config(
        parse("--mode", "peer", "--connect", "tcp/10.0.0.2:7447", "--listen", "tcp/127.0.0.1:0")
    )
    assert get(c, "mode") == "peer"
    assert get(c, "connect/endpoints") == ["tcp/10.0.0.2:7447"]
    assert get(c, "scouting/multicast/enabled") is False


def test_config_file_is_read_and_its_explicit_multicast_choice_kept(tmp_path):
    f = tmp_path / "z.json5"
    f.write_text('{mode: "peer", scouting: {multicast: {enabled: true}}}')
    c = build_config(parse("--config", str(f)))
    assert get(c, "mode") == "peer" and get(c, "scouting/multicast/enabled") is True
    f.write_text('{mode: "client", connect: {endpoints: ["tcp/127.0.0.1:9999"]}}')
    c = build_config(parse("--config", str(f)))
    assert get(c, "connect/endpoints") == ["tcp/127.0.0.1:9999"]
    assert get(c, "scouting/multicast/enabled") is False


def test_missing_or_bad_config_file_is_a_clear_error(tmp_path):
    with pytest.raises(SystemExit, match="does not exist"):
        build_config(parse("--config", str(tmp_path / "none.json5")))
    bad = tmp_path / "bad.json5"
    bad.write_text("{mode: ")
    with pytest.raises(SystemExit, match="invalid"):
        build_config(parse("--config", str(bad)))


def test_router_defaults_listen_on_loopback_without_multicast():
    args = router_cli.build_parser().parse_args([])
    assert args.mode is None and args._default_mode == "router"
    args.listen = [router_cli.DEFAULT_LISTEN]
    c = build_config(args)
    assert get(c, "mode") == "router"
    assert get(c, "listen/endpoints") == ["tcp/127.0.0.1:7447"]
    assert get(c, "scouting/multicast/enabled") is False


@pytest.mark.parametrize(
    "text, why",
    [
        ("tcp/127.0.0.1:notaport", "port 'notaport'"),
        ("tcp/127.0.0.1:70000", "is not 0-65535"),
        ("tcp/127.0.0.1", "no HOST:PORT"),
        ("127.0.0.1:7447", "not PROTOCOL/ADDRESS"),
        ("tpc/127.0.0.1:7447", "unknown protocol 'tpc'"),
        ("tcp/[::zz]:7447", "endpoint"),
        ("tcp/bad host:7447", "not a host name"),
    ],
)
def test_an_endpoint_that_can_never_be_valid_fails_at_once(text, why, capsys):
    with pytest.raises(SystemExit) as exc:
        parse("--connect", text)
    assert exc.value.code == 2 and why in capsys.readouterr().err


def test_valid_endpoints_pass():
    valid = ["tcp/127.0.0.1:7447", "tls/[::1]:7447", "udp/robot-pc.lab:7447", "tcp/0.0.0.0:0"]
    valid += ["unixsock-stream//tmp/z.sock", "tcp/10.0.0.2:7447#iface=eth0"]
    for text in valid:
        assert parse("--connect", text).connect == [text]


def test_zenoh_errors_lose_their_rust_source_paths():
    import zenoh

    from common.session import zenoh_error

    with pytest.raises(zenoh.ZError) as exc:
        zenoh.KeyExpr("teleop/**/")
    assert ".rs:" in str(exc.value)
    text = zenoh_error(exc.value)
    assert ".rs" not in text and "/root/" not in text and "empty chunks" in text
    with pytest.raises(zenoh.ZError) as exc:
        zenoh.Config().insert_json5("connect/nonsense", "1")
    assert zenoh_error(exc.value) == "unknown key"


def test_clients_retry_a_lost_router_within_a_second():
    c = build_config(parse())
    assert get(c, "connect/retry")["period_max_ms"] <= 1000


def test_user_and_password_file_log_in(tmp_path):
    pw = tmp_path / "pw"
    pw.write_text("s3cret\nignored\n")
    c = build_config(parse("--user", "mapper", "--password-file", str(pw)))
    assert get(c, "transport/auth/usrpwd/user") == "mapper"
    assert get(c, "transport/auth/usrpwd/password") == "s3cret"
    with pytest.raises(SystemExit, match="come together"):
        build_config(parse("--user", "mapper"))
    with pytest.raises(SystemExit, match="cannot read --password-file"):
        build_config(parse("--user", "mapper", "--password-file", str(tmp_path / "none")))
    (tmp_path / "empty").write_text("")
    with pytest.raises(SystemExit, match="is empty"):
        build_config(parse("--user", "mapper", "--password-file", str(tmp_path / "empty")))
