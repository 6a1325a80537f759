"""Default layout of the simulated grasp scene, shared by the operator and the robot bridge.

World frame: z up, metres. The object stands on the table top at ``OBJECT_XY_M``.
"""

TABLE_TOP_Z_M = 0.40
OBJECT_XY_M = (0.0, 0.0)
# Wrist heights above the table top for the scripted grasp with the SDH: fingertips clear the
# table by a few mm when the fingers point down at the grasp height.
APPROACH_HEIGHT_M = 0.40
GRASP_HEIGHT_M = 0.26
LIFT_HEIGHT_M = 0.42
# Palm facing down: a half turn about x, quaternion (x, y, z, w).
PALM_DOWN_XYZW = (1.0, 0.0, 0.0, 0.0)
