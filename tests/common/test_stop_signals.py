"""A process that stops on SIGINT/SIGTERM stops once and ignores the signals that follow, so a
burst of them cannot re-enter its stop handler and hang it; and it exits even when its bus
cannot close."""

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


STUCK_SERVICE = """
import sys, threading
from common.bus import MemoryBus, MemoryNetwork
from common.keys import KeySpace
from common.runtime import ServiceRuntime

class StuckBus(MemoryBus):
    def close(self):  # a session whose teardown waits on a router that is gone
        threading.Event().wait()

# a receiving thread that ends only with the session, as zenoh-python's do
threading.Thread(target=threading.Event().wait, name="receiver").start()
rt = ServiceRuntime("mapper", StuckBus(MemoryNetwork()), KeySpace())
rt.exit_code = 3
rt.stop()
rt.run()
print("saved what it had", flush=True)
sys.exit(rt.exit_code)
"""


def test_a_service_whose_bus_does_not_close_still_exits_after_its_main_thread_is_done():
    """The bus's own threads never end: Python would wait for them before exiting (and before
    any atexit hook) forever. The process finishes its main thread, then leaves with its code."""
    proc = subprocess.run([sys.executable, "-c", STUCK_SERVICE], capture_output=True,
                          text=True, timeout=60)  # fmt: skip
    assert proc.returncode == 3, proc.stderr
    assert proc.stdout == "saved what it had\n"
    assert "did not close within" in proc.stderr
