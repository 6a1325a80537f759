"""Contracts shared by every service and tool: the key space, messages and codec, sessions and
the runtime with its bus (zenoh or in-memory), clocks, hand models and the subspace math,
method cards and their registry, calibration files, recordings and their file formats, and the
command-line style. Imports no service and no teleop module."""
