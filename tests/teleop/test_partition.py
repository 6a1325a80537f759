"""A network partition mid-grasp, across three hosts in network namespaces (wearable, compute,
robot) running deploy/launch/three_hosts.toml with glove control: the wearable's link to the
compute host is cut for 5 s once the fingers touch the object, then restored. During the cut
the robot holds (its status and `teleop ps` say so, and the decoder says its input stopped);
after it the grasp goes on: commands flow again and the object is lifted in the hand. (The
scripted operator does not watch the robot: after the cut the arm follows its latest pose at
once, and the object may later slip from a grip that had not finished closing; that is not
asserted.)"""

import json
import subprocess
import time
from pathlib import Path

import pytest

from tests.conftest import teleop, wait_for
from tests.netns import NetnsLab, netns_available
from tests.teleop.test_multi_host import ROUTER, Running

pytestmark = [pytest.mark.realtime, pytest.mark.slow]

SPEC = Path(__file__).resolve().parents[2] / "deploy" / "launch" / "three_hosts.toml"
CUT_S = 5.0


def glove_spec(tmp_path: Path) -> Path:
    """The three-host spec with glove control (no model to train) and its natural grasp."""
    text = SPEC.read_text()
    text = text.replace('["--method", "hybrid", "--model", "model.npz"]', '["--method", "glove"]')
    text = text.replace('"--scenario", "grasp"', '"--scenario", "natural_grasp"')
    assert "glove" in text and "natural_grasp" in text
    path = tmp_path / "three_hosts_glove.toml"
    path.write_text(text)
    return path


def states(spy: Running) -> list[dict]:
    return [json.loads(line) for line in list(spy.lines) if line.startswith("{")]


def notes(lab: NetnsLab) -> dict[str, dict]:
    res = subprocess.run(
        lab.argv("compute", teleop("ps", "--json", "--connect", ROUTER)),
        capture_output=True,
        text=True,
        timeout=60,
    )
    table = json.loads(res.stdout) if res.returncode == 0 else []
    return {r["service"]: r for r in table if r.get("pid")}


@pytest.mark.skipif(not netns_available(), reason="needs root, ip and unshare")
def test_a_5_s_partition_mid_grasp_holds_the_robot_and_the_grasp_goes_on(tmp_path):
    spec = glove_spec(tmp_path)
    launched: list[Running] = []
    with NetnsLab() as lab:
        try:
            for host in ("wearable", "compute", "robot"):
                lab.add(host)
            lab.link("wearable", "10.77.1.1/24", "compute", "10.77.1.2/24")
            lab.link("compute", "10.77.2.2/24", "robot", "10.77.2.1/24")
            spy = Running(
                lab.argv("compute", teleop("spy", "teleop/rig0/state", "--duration", "120",
                                           "--connect", ROUTER, "--connect-timeout", "60"))
            )  # fmt: skip
            launched.append(spy)
            for host in ("compute", "robot", "wearable"):
                launched.append(
                    Running(lab.argv(host, teleop("launch", str(spec), "--host", host)), tmp_path)
                )
            wearable = launched[3]

            def touching() -> bool:
                assert wearable.proc.poll() is None, "\n".join(
                    line for x in launched for line in x.lines[-10:]
                )
                return any(
                    (s.get("task") or {}).get("fingers_in_contact", 0) >= 2 for s in states(spy)
                )

            wait_for(touching, 120, "the fingers to touch the object")
            cut_at = len(states(spy))
            end = lab.link_end("wearable", 1)
            lab.ip("wearable", "link", "set", end, "down")
            t_cut = time.monotonic()
            during: dict[str, dict] = {}
            while time.monotonic() - t_cut < CUT_S:
                seen = notes(lab)
                if "holding" in str(seen.get("robot_bridge", {}).get("note")):
                    during = seen
            lab.ip("wearable", "link", "set", end, "up")
            held = states(spy)[cut_at:]
            assert during, "teleop ps never showed the robot holding during the cut"
            assert during["robot_bridge"]["note"] == "holding: no commands"
            assert str(during["decoder"]["note"]).startswith("no glove frames for")
            assert wearable.proc.wait(90) == 0, "\n".join(wearable.lines[-20:])
            spy.stop()
            after = states(spy)
            applied = [s["commands_applied"] for s in held]
            # commands in flight when the link went down may land at its start (more of them on
            # a slow machine, and the spy's lines lag); after that, none until it is back up
            middle = applied[len(applied) // 5 : len(applied) - len(applied) // 5]
            assert middle and len(set(middle)) == 1, f"commands came during the cut: {applied}"
            assert max(applied) - min(applied) <= 10, f"commands came during the cut: {applied}"
            assert after[-1]["commands_applied"] > max(applied), "no commands after the cut"
            restored = after[cut_at + len(held) :]
            assert any(s["task"]["lifted"] for s in restored), "not lifted after the cut"
            told = notes(lab)  # the counters keep what happened
            assert told["robot_bridge"]["counters"]["deadman_stops"] >= 1
            assert told["decoder"]["counters"]["input_stalls"] >= 1
            compute = launched[1]
            assert any("glove frames flow again" in line for line in compute.lines)
        finally:
            codes = [x.stop() for x in launched]
    assert codes[1:3] == [0, 0], [x.lines[-10:] for x in launched]
