"""The pybullet backend: the SDH on a gantry or on a 7-DOF arm with a Cartesian controller, its
node (node.py), the lockstep simulated clock, the pick-and-place rig with its 13 objects, the
paper's trial scoring and headless frames. Imports ``common`` and the bridge's stall rule; knows
nothing of zenoh (the node runs on any bus)."""
