"""The Schunk SDH2 backend: the firmware's ASCII and binary protocol with its CRC (protocol.py,
pure), the serial or TCP link (link.py), a client of the firmware's commands (client.py) and
the bridge's device on top (device.py). Imports ``common`` and the bridge's device contract and
stall rule."""
