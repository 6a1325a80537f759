"""Mapper: psi in the teleoperation subspace -> joint targets of the loaded robot hand."""
