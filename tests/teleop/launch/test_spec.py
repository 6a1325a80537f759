"""Launch specs: the shipped ones load, services get their endpoints, bad specs say why."""

import pytest

from teleop.launch.spec import LaunchSpecError, load_spec, plan
from tests.conftest import ROOT

DEPLOY = ROOT / "deploy" / "launch"


@pytest.mark.parametrize("name", ["one_machine", "three_hosts", "two_rigs"])
def test_shipped_specs_load_and_start_routers_first(name):
    spec = load_spec(DEPLOY / f"{name}.toml")
    items = plan(spec)
    kinds = [s.service for _, s, _ in items]
    assert kinds[0] == "router" and kinds.count("router") == 1
    assert {"emg_source", "decoder", "mapper", "robot_bridge"} <= set(kinds)


def test_each_host_gets_its_endpoints_and_rig():
    spec = load_spec(DEPLOY / "three_hosts.toml")
    by_label = {f"{h}/{s.label}": args for h, s, args in plan(spec)}
    assert by_label["compute/router"] == ["router", "--listen", "tcp/0.0.0.0:7447"]
    wearable = by_label["wearable/emg_source"]
    assert wearable[:4] == ["run", "emg_source", "--connect", "tcp/10.77.1.2:7447"]
    assert by_label["robot/robot_bridge"][3] == "tcp/10.77.2.2:7447"
    assert [h for h, _, _ in plan(spec, "robot")] == ["robot"]
    rigs = load_spec(DEPLOY / "two_rigs.toml")
    left = [args for h, _, args in plan(rigs, "left")]
    assert all(a[a.index("--rig") + 1] == "left" for a in left)


def test_a_config_file_replaces_the_endpoints(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(
        'connect = ["tcp/192.0.2.1:7447"]\n[hosts.a]\nconfig = "client.json5"\n'
        '[[hosts.a.services]]\nservice = "mapper"\n'
    )
    (_, _, args), *_ = plan(load_spec(path))
    assert args[:4] == ["run", "mapper", "--config", "client.json5"] and "--connect" not in args


@pytest.mark.parametrize(
    "text, message",
    [
        ("hosts = {}", "names no hosts"),
        ("[hosts.a]\n[[hosts.a.services]]\nservice = 'decodr'", "hosts.a.services.0.service"),
        ("[hosts.a]\nfoo = 1", "hosts.a.foo: Extra inputs"),
        ("[hosts.a", "not valid TOML"),
        ("rig = 'a/b'\n[hosts.a]\n[[hosts.a.services]]\nservice = 'mapper'", "not a valid key"),
        (
            "[hosts.a]\n[[hosts.a.services]]\nservice = 'mapper'\n"
            "[[hosts.a.services]]\nservice = 'mapper'",
            "share a name",
        ),
    ],
)
def test_bad_specs_say_what_is_wrong(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(LaunchSpecError, match=message):
        load_spec(path)


def test_unknown_host_and_missing_file(tmp_path):
    with pytest.raises(LaunchSpecError, match="does not exist"):
        load_spec(tmp_path / "none.toml")
    with pytest.raises(LaunchSpecError, match="'nope' is not in the spec"):
        plan(load_spec(DEPLOY / "three_hosts.toml"), "nope")


@pytest.mark.parametrize("name,backend", [("sdh2_serial", "sdh2"), ("ros2_robot", "ros2")])
def test_real_robot_specs_load_and_their_bridge_args_parse(name, backend):
    from services.robot_bridge.service import build_parser

    spec = load_spec(DEPLOY / f"{name}.toml")
    services = {s.service: s for _, s, _ in plan(spec)}
    assert {"emg_source", "decoder", "mapper", "robot_bridge"} <= set(services)
    args = build_parser().parse_args(services["robot_bridge"].args)
    assert args.backend == backend
