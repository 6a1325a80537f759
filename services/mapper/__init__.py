"""Mapper: psi in the teleoperation subspace -> joint targets of the loaded robot hand (core.py,
pure), the velocity limit, its node and service. Imports ``common`` only."""
