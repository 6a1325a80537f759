"""Named filter settings of the EMG methods, for `teleop train --settings NAME`.

* ``paper``: the paper's 0.5 s envelope FIR (2 Hz) and 0.2 s median over the output: smooth,
  but an EMG step is half-way through them after ~340 ms.
* ``low-lag``: a 0.1 s FIR (5 Hz) and a 0.05 s median: ~100 ms, within a few percent of the
  paper setting's nRMSE (bench/decoder_lag.py measures both).
"""

from __future__ import annotations

DECODER_SETTINGS: dict[str, dict[str, float]] = {
    "paper": {"filter_window_s": 0.5, "filter_cutoff_hz": 2.0, "median_window_s": 0.2},
    "low-lag": {"filter_window_s": 0.1, "filter_cutoff_hz": 5.0, "median_window_s": 0.05},
}
