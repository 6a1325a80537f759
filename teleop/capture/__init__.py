"""Prompting a person at the rig: a training session with gesture cues and labels, or the short
recalibration of a band put on again (collect.py), and a glove calibration over the five poses
(calibrate.py, its checks in calibration_steps.py)."""
