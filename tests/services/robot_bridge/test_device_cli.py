"""The bridge's command line for real robots says what is wrong before it touches anything."""

import pytest

from services.robot_bridge.sdh2.link import parse_device
from services.robot_bridge.service import main


@pytest.mark.parametrize(
    "argv,message",
    [
        (["--backend", "sdh2"], "needs --device"),
        (["--backend", "sdh2", "--device", "usb://x"], "use serial://"),
        (["--backend", "sdh2", "--device", "tcp://:23"], "give the hand's address"),
        (["--backend", "sdh2", "--device", "serial:///dev/ttyUSB0", "--command-timeout", "0"],
         "--command-timeout must be positive"),
        (["--device", "tcp://192.168.1.42"], "--device is for --backend sdh2"),
        (["--backend", "ros2", "--device", "tcp://1.2.3.4"], "--device is for --backend sdh2"),
        (["--backend", "ros2", "--joint-map", "/nonexistent.json"], "does not exist"),
    ],
)  # fmt: skip
def test_bad_arguments_say_what_is_wrong(argv, message, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert message in str(exc.value)


def test_device_urls():
    assert parse_device("serial:///dev/ttyUSB0?baud=57600") == (
        "serial", "/dev/ttyUSB0", {"baud": "57600"}
    )  # fmt: skip
    assert parse_device("/dev/ttyS0")[:2] == ("serial", "/dev/ttyS0")
    assert parse_device("tcp://192.168.1.42")[1] == "192.168.1.42:23"
