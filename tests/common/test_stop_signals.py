"""A process that stops on SIGINT/SIGTERM stops once and ignores the signals that follow, so a
burst of them cannot re-enter its stop handler and hang it."""

import signal
import subprocess
import sys

CODE = """
import os, signal, threading, time
from common.stop_signals import stop_on_signals
stop = threading.Event()
stop_on_signals(stop.set)
print("ready", flush=True)
stop.wait(60)
for _ in range(50):
    os.kill(os.getpid(), signal.SIGTERM)
    os.kill(os.getpid(), signal.SIGINT)
print("stopped", signal.getsignal(signal.SIGTERM) is signal.SIG_IGN, flush=True)
"""


def test_the_first_signal_stops_and_later_ones_are_ignored():
    proc = subprocess.Popen([sys.executable, "-c", CODE], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    proc.send_signal(signal.SIGTERM)
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 0 and out.strip() == "stopped True"
