"""The study's 13 objects stand still on a table as built, and the selection flag parses."""

import numpy as np
import pybullet
import pytest
from pybullet_utils.bullet_client import BulletClient

from services.robot_bridge.sim.objects import OBJECTS, build, select, tilt_rad


def test_thirteen_objects_rest_where_and_how_they_were_built():
    assert len(OBJECTS) == 13 and sum(o.task == "stack" for o in OBJECTS) == 3
    p = BulletClient(connection_mode=pybullet.DIRECT)
    p.setGravity(0, 0, -9.81)
    p.setPhysicsEngineParameter(fixedTimeStep=1 / 500, numSolverIterations=50)
    plane = p.createCollisionShape(p.GEOM_BOX, halfExtents=[2, 2, 0.05])
    p.createMultiBody(0, plane, -1, [0, 0, -0.05])
    bodies = [build(p, o, [0.25 * i - 1.5, 0.0, o.rest_height_m]) for i, o in enumerate(OBJECTS)]
    for _ in range(1000):
        p.stepSimulation()
    for o, b in zip(OBJECTS, bodies, strict=True):
        pos, _ = p.getBasePositionAndOrientation(b)
        assert pos[2] == pytest.approx(o.rest_height_m, abs=0.003), o.name
        assert tilt_rad(p, b, o) < np.radians(5), o.name
        assert 0.005 < o.mass_kg < 0.5
    p.disconnect()


def test_select_by_count_and_name():
    assert [o.name for o in select("2")] == ["cup_large", "cup_medium"]
    assert [o.name for o in select("marble,valve")] == ["marble", "valve"]
    assert len(select("all")) == 13
    with pytest.raises(ValueError, match="unknown objects"):
        select("marble,teapot")
    with pytest.raises(ValueError, match="choose 1 to 13"):
        select("14")
