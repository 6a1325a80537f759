"""The CyberGlove on a serial port: its protocol (protocol.py, pure) and the source that polls
it and publishes glove frames (source.py, pyserial). Imports ``common`` only."""
