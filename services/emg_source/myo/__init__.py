"""Thalmic Myo armband over Bluetooth LE (no SDK, no dongle): its protocol (protocol.py), the
ordered stream of its packets (stream.py), signal quality (quality.py), the BLE link through
bleak (link.py) and the source that publishes its frames (source.py). Imports ``common``
only."""
