"""Thalmic Myo armband over Bluetooth LE (no SDK, no dongle): protocol, stream, link."""
