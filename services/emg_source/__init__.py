"""EMG source: EMG frames (and glove angles and the wrist pose) onto the bus, from one source
chosen by ``--source`` in service.py: the simulated operator (``simulated_operator/``), a Myo
over Bluetooth LE (``myo/``), a CyberGlove on a serial port (``cyberglove/``) or a recording
played back (``replay/``). Beside them, decoder_check.py reads the running decoder's heartbeat
to say whether it takes this stream. The rooms import ``common`` and never each other or
another service."""
