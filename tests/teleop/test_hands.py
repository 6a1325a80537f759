import json
import subprocess

from tests.conftest import teleop


def test_hands_lists_models_with_sdh_ranges_in_radians():
    res = subprocess.run(teleop("hands", "--json"), capture_output=True, text=True, timeout=60)
    data = json.loads(res.stdout)
    assert data["units"] == "rad"
    sdh = next(h for h in data["hands"] if h["name"] == "schunk_sdh")
    assert sdh["dof"] == 7
    assert [round(v, 3) for v in sdh["ranges_rad"].values()] == [1.571, 3.023, 2.721]
    jaw = next(h for h in data["hands"] if h["name"] == "parallel_jaw")
    assert jaw["unused_axes"] == ["spread", "curl"]
    table = subprocess.run(teleop("hands"), capture_output=True, text=True, timeout=60).stdout
    assert "schunk_sdh" in table and "radians" in table.lower()
    bad = subprocess.run(teleop("hands", "nope"), capture_output=True, text=True, timeout=60)
    assert bad.returncode != 0 and "no hand model named" in bad.stderr
