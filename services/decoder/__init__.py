"""Decoder: EMG -> point psi in the teleoperation subspace (Method 1, the paper's hybrid)."""
