"""The paper's pick-and-place study with simulated novices (experiment.py): the plan of sessions
(plan.py), running them over zenoh or in process (runs.py, in_process_study.py), Table III and
its comparisons (table.py, report.py) and the chart per object (chart.py)."""
